"""Ensembles: many runs of one model with varied vehicle parameters.

* :func:`vary_vehicle` changes vehicle parameters named by dotted paths as in vehicle
  files (``"damping.X_uu"``, ``"rigid_body.inertia_kgm2.Iyy"``, ``"thruster.position_m[0]"``);
  :func:`parameter_paths` lists them and :func:`nominal_value` reads one.
* :func:`grid` (Cartesian product) and :func:`sample` (seeded random draws) build the
  per-run parameter dictionaries.
* :func:`simulate_many` solves one :class:`~hugsim.Problem` for them all on one of four
  executors and returns an ``xarray.Dataset`` on dimension ``run``: ``"serial"`` (a
  loop over :func:`hugsim.solve`), ``"processes"`` (joblib/loky over chunks of runs),
  ``"dask"`` (a ``dask.distributed`` cluster) and ``"compiled"`` (one parallel numba
  kernel, :func:`hugsim.core.batch.integrate_many`). With a compiled solver
  (:class:`~hugsim.solvers.Dopri5`, the default, or :class:`~hugsim.solvers.RK4`) all
  four integrate with the same compiled driver and compute the same metrics, so they give
  the same numbers; results never depend on the number of workers or threads. Each varied
  parameter is a coordinate on ``run`` named by :func:`parameter_variable`
  (``ds[parameter_variable("damping.X_uu")]``, i.e. ``ds["damping_X_uu"]``); the final
  states are ``final_x``, ``final_theta``, ...; stored trajectories are one variable per
  state on (``run``, ``time``), named as in a run's file (``ds["z"]``); :func:`stacked_states`
  gives either as one array with a ``state`` dimension.
* :func:`sweep_from_config` and :func:`run_sweep_cli` run a sweep described in TOML.

Invalid runs. A parameter set that breaks the physical-consistency rules of
:func:`hugsim.params.validate_vehicle` (a negative mass, an anti-damping coefficient, an
indefinite mass matrix), that the chosen model cannot represent, or under which an input
leaves the actuator limits, is not integrated: its run gets status ``"invalid"`` and the
reason as its message, and the ensemble goes on. Only findings on fields that the nominal
vehicle does not already break count, so an ensemble around a knowingly inconsistent
vehicle (``latifah2023-printed``) still runs; ``allow_unphysical=True`` skips the
physical checks altogether. Values whose arithmetic fails (a zero mass, a 1e308 length)
make that run invalid too, with the exception's type and message as its reason. A
structural mistake (an unknown parameter path, a value that is not a finite number, bad
options) raises :class:`~hugsim.errors.UserError` before any run.

Nothing is lost. A run whose solve raises is recorded as ``"failed"`` with the error's
type and message. A worker process that dies (killed, out of memory) takes only its
chunk with it, and that chunk is run again; a run that kills its worker every time is
found and recorded as ``"failed"``. Ctrl-C raises :class:`EnsembleInterrupted`, which
carries the Dataset of the runs finished so far (attribute ``complete = 0``).
"""

from .common import (
    DISTRIBUTIONS,
    EXECUTORS,
    REASONS,
    RUN_STATUSES,
    TRAJECTORY_WARN_BYTES,
    EnsembleInterrupted,
    EnsembleSizeWarning,
    SweepConfigError,
)
from .paths import (
    ParameterPath,
    nominal_value,
    parameter_paths,
    resolve_path,
    scale_vehicle,
    vary_vehicle,
)
from .runner import simulate_many
from .runs import parameter_variable, stacked_states, trajectory_nbytes, trajectory_size_message
from .sampling import grid, sample
from .sweep import run_sweep_cli, sweep_from_config

__all__ = [
    "DISTRIBUTIONS",
    "EXECUTORS",
    "EnsembleInterrupted",
    "EnsembleSizeWarning",
    "ParameterPath",
    "REASONS",
    "RUN_STATUSES",
    "SweepConfigError",
    "TRAJECTORY_WARN_BYTES",
    "grid",
    "nominal_value",
    "parameter_paths",
    "parameter_variable",
    "resolve_path",
    "run_sweep_cli",
    "sample",
    "scale_vehicle",
    "simulate_many",
    "stacked_states",
    "sweep_from_config",
    "trajectory_nbytes",
    "trajectory_size_message",
    "vary_vehicle",
]
