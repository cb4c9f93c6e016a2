"""simulate_many: many runs of one model, gathered in one xarray Dataset."""

from __future__ import annotations

import dataclasses
import json
import math
import sys
import time
import warnings
from collections.abc import Mapping, Sequence

import numpy as np

from ..errors import UserError
from ..inputs import Inputs
from ..limits import check
from ..params import validate_vehicle
from ..problem import Problem
from ..solve import kernel_stops
from ..solvers import RK4, Dopri5, Scipy
from .common import (
    AUTO_PROGRESS_RUNS,
    EXECUTORS,
    TRAJECTORY_WARN_BYTES,
    EnsembleInterrupted,
    EnsembleSizeWarning,
    logger,
)
from .executors import (
    cpu_count,
    progress_bar,
    run_compiled,
    run_dask,
    run_processes,
    run_serial,
)
from .paths import number, resolve_path
from .runs import Collector, Job, dataset, trajectory_nbytes, trajectory_size_message

# ---------------------------------------------------------------------------------------
# simulate_many
# ---------------------------------------------------------------------------------------

def _whole(name: str, value) -> None:
    if value is not None and (isinstance(value, bool) or not isinstance(value, int)
                              or value < 1):
        raise UserError(f"{name} = {value!r} must be a whole number >= 1 or None")


def simulate_many(
    problem: Problem,
    runs: Sequence[Mapping[str, float]],
    *,
    solver: Dopri5 | RK4 | Scipy = Dopri5(),
    executor: str = "processes",
    n_jobs: int | None = None,
    client=None,
    x0=None,
    trajectories: bool = False,
    progress: bool | None = None,
    allow_unphysical: bool = False,
    chunk_size: int | None = None,
):
    """Solve one problem many times, once per parameter set, and collect per-run metrics.

    Parameters
    ----------
    problem
        The nominal run (:class:`~hugsim.Problem`): its model's vehicle, kind, actuator
        dynamics, free surface and current, its inputs, duration, initial state, output
        grid, events (only :func:`~hugsim.depth_reached` and :func:`~hugsim.surfaced`)
        and guard. Each run applies its changes to the vehicle with :func:`vary_vehicle`.
    runs
        One ``{path: value}`` per run (see :func:`grid`, :func:`sample`); ``{}`` is the
        nominal vehicle.
    solver
        :class:`~hugsim.solvers.Dopri5` (default) or :class:`~hugsim.solvers.RK4` on
        every executor; :class:`~hugsim.solvers.Scipy` on all but ``"compiled"``.
    executor
        ``"processes"`` (default: joblib's loky processes over chunks of runs),
        ``"serial"`` (a loop over :func:`hugsim.solve` in this process), ``"dask"``
        (chunks mapped over a ``dask.distributed`` cluster) or ``"compiled"`` (one
        parallel numba kernel in this process).
    n_jobs
        Worker processes (``"processes"``; default every usable CPU) or numba threads
        (``"compiled"``; default ``numba.get_num_threads()``). The results are the same
        for any value.
    client
        For ``"dask"``: a ``distributed.Client``, or a scheduler address such as
        ``"tcp://10.0.0.1:8786"`` (a client is then opened and closed here).
    x0
        Per-run initial states, an (n_runs, n_states) array in the model's state order;
        default every run starts from ``problem.x0``.
    trajectories
        Also store every run's states on the output grid as ``trajectory(run, time,
        state)``: ``n_runs * n_times * n_states * 8`` bytes (12 states 6-DOF, 6
        longitudinal; 10 000 runs of 1000 s at dt 1 s, 6-DOF: 0.96 GB). The size is
        logged before the run, and an :class:`EnsembleSizeWarning` is issued above
        ~1 GB (:data:`TRAJECTORY_WARN_BYTES`); see :func:`trajectory_nbytes`.
    progress
        Show a tqdm progress bar on stderr; None (default) shows one for 200 runs or
        more when stderr is a terminal.
    allow_unphysical
        Integrate every parameter set without the physical-consistency check (see the
        module docstring; input limits and the model's own requirements still apply).
    chunk_size
        Runs per task for ``"processes"`` and ``"dask"`` (default about a quarter of
        the runs per worker, at most 500).

    Returns
    -------
    xarray.Dataset
        Dimension ``run`` (and ``state``; ``time`` with ``trajectories=True``).
        Coordinates: ``run``, each varied parameter by its canonical path (the value used,
        nominal where a run does not set it), ``state``. Variables: ``status``
        (``"completed"``, ``"event"``, ``"diverged"``, ``"stopped"``, ``"invalid"``,
        ``"failed"``), ``reason`` (one of
        :data:`REASONS`, from each run's :class:`~hugsim.outcome.Outcome`), ``message``,
        ``t_final`` [s], ``final_state``, the metrics ``max_surge_speed``,
        ``time_of_max_surge_speed``, ``max_speed``, ``min_pitch``, ``max_pitch`` [rad],
        ``min_depth``, ``max_depth``, ``horizontal_distance`` (path length),
        ``x_displacement`` [m, s], the counts ``nfev``, ``nsteps``, ``nrejected``,
        ``n_samples``, and optionally ``trajectory``. A diverged run keeps the metrics of
        its samples up to the divergence; an invalid or failed one has NaN. Attributes name
        the vehicle, model, duration, grid, tolerances, guard and executor, count the
        runs per status (``status_counts_json``), say whether every run finished
        (``complete``, ``n_finished``) and list the worker processes that died
        (``worker_deaths_json``; their chunks were run again).

    Raises
    ------
    UserError
        Before any run, for an unknown parameter path, a non-numeric value, a bad option.
        The values of one run never raise: such a run is recorded as ``"invalid"`` with
        the reason, and the others go on. A run whose solve raises, or whose worker
        process dies (see :func:`~hugsim.ensemble.executors.run_processes`), is
        recorded as ``"failed"`` with the error's type and message.
    EnsembleInterrupted
        Ctrl-C (a KeyboardInterrupt): its ``dataset`` holds the runs that finished, the
        others with reason ``"interrupted"``, and the attribute ``complete = 0``.
    """
    import xarray  # noqa: F401  (fail early if missing)

    if not isinstance(problem, Problem):
        raise UserError(f"problem must be a hugsim.Problem, got {problem!r}")
    if executor not in EXECUTORS:
        raise UserError(f"executor = {executor!r} is not one of {', '.join(EXECUTORS)}")
    if not isinstance(solver, (Dopri5, RK4, Scipy)):
        raise UserError(f"solver = {solver!r} is not a hugsim solver (Dopri5, RK4, Scipy)")
    if executor == "compiled" and isinstance(solver, Scipy):
        raise UserError("executor = 'compiled' runs the compiled solvers (Dopri5, RK4) only")
    if not isinstance(problem.inputs, Inputs) and not isinstance(solver, Scipy):
        raise UserError("an ensemble with the compiled solvers needs Inputs schedules")
    kernel_stops(problem)  # only the built-in events
    _whole("n_jobs", n_jobs)
    _whole("chunk_size", chunk_size)
    if executor == "dask" and client is None:
        raise UserError("executor = 'dask' needs client= (a distributed.Client, or a "
                        "scheduler address such as 'tcp://host:8786')")
    if isinstance(runs, Mapping) or not isinstance(runs, Sequence) or len(runs) == 0:
        raise UserError("runs must be a non-empty list of {path: value} dictionaries")
    model = problem.model
    vehicle = model.vehicle
    canonical_runs = []
    for k, changes in enumerate(runs):
        if not isinstance(changes, Mapping):
            raise UserError(f"runs[{k}] = {changes!r} must be a {{path: value}} dictionary")
        out = {}
        for path, value in changes.items():
            p = resolve_path(path, vehicle)
            if p.canonical in out:
                raise UserError(f"runs[{k}] sets {p.canonical} twice")
            out[p.canonical] = number(value, f"runs[{k}][{path!r}]")
        canonical_runs.append(out)
    n_runs, n_states = len(canonical_runs), model.n_states
    y0 = np.tile(np.array(problem.x0), (n_runs, 1)) if x0 is None else np.array(x0, dtype=float)
    if y0.shape != (n_runs, n_states) or not np.all(np.isfinite(y0)):
        raise UserError(f"x0 must be None or an array of shape ({n_runs}, {n_states}) of finite "
                        f"numbers ({', '.join(model.state_names)}), got shape {np.shape(x0)}")
    y0 = np.ascontiguousarray(y0)
    duration_s, dt_s = problem.duration_s, problem.dt_s
    grid_t = problem.grid
    check("HUGSIM_MAX_RUNS", n_runs, "the runs of the ensemble")
    if trajectories:
        text = trajectory_size_message(n_runs, duration_s, dt_s, model.kind, model.actuators)
        check("HUGSIM_MAX_ENSEMBLE_BYTES",
              trajectory_nbytes(n_runs, duration_s, dt_s, model.kind, model.actuators),
              f"{text}: in bytes")
        logger.info(text)
        if trajectory_nbytes(n_runs, duration_s, dt_s, model.kind,
                             model.actuators) > TRAJECTORY_WARN_BYTES:
            warnings.warn(f"{text} (the processes and dask executors briefly need about "
                          "twice that); pass trajectories=False to keep only the metrics",
                          EnsembleSizeWarning, stacklevel=2)
    job = Job(problem, solver, bool(trajectories), bool(allow_unphysical),
              frozenset(f.field for f in validate_vehicle(vehicle)))
    show = bool(progress) if progress is not None else (
        n_runs >= AUTO_PROGRESS_RUNS and sys.stderr.isatty())
    col = Collector(n_runs, n_states, grid_t.size, trajectories)
    workers = n_jobs
    if executor == "processes" and n_jobs is None:
        workers = cpu_count()
    elif executor == "compiled" and n_jobs is None:
        import numba

        workers = numba.get_num_threads()
    start = time.perf_counter()
    interrupted = False
    with progress_bar(show, n_runs, executor) as bar:
        try:
            if executor == "serial":
                run_serial(job, canonical_runs, y0, col, bar)
            elif executor == "processes":
                run_processes(job, canonical_runs, y0, col, bar, workers, chunk_size)
            elif executor == "dask":
                run_dask(job, canonical_runs, y0, col, bar, client, chunk_size)
            else:
                run_compiled(job, canonical_runs, y0, col, bar, n_jobs, show)
        except KeyboardInterrupt:
            interrupted = True
    wall = time.perf_counter() - start
    _, event_names = kernel_stops(problem)
    options = solver.options()
    attrs = {
        "duration_s": duration_s, "dt_s": dt_s, "executor": executor,
        "n_jobs": int(workers or 0), "rtol": float(options["rtol"] or math.nan),
        "atol": float(options["atol"] or math.nan), "max_step_s": float(options["max_step"]),
        "max_speed_ms": float(problem.guard.max_speed_ms),
        "max_rate_rads": float(problem.guard.max_rate_rads),
        "events": ", ".join(event_names.values()) or "none",
        "allow_unphysical": int(bool(allow_unphysical)),
        "actuator_dynamics": int(model.actuators), "free_surface": int(model.free_surface),
        "current_ms": json.dumps(list(model.current_ms)),
        "inputs_json": json.dumps({name: dataclasses.asdict(s)
                                   for name, s in problem.inputs.schedules.items()}
                                  if isinstance(problem.inputs, Inputs) else {}),
        "wall_time_s": wall,
        "integrator": INTEGRATORS[type(solver).__name__].format(method=options["method"]),
    }
    ds = dataset(col, vehicle=vehicle, kind=model.kind, runs=canonical_runs,
                 state_names=model.state_names, state_units=model.state_units,
                 grid_t=grid_t, attrs=attrs)
    if interrupted:
        raise EnsembleInterrupted(ds)
    return ds


INTEGRATORS = {"Dopri5": "Dormand-Prince 5(4), hugsim compiled (scipy RK45 steps)",
               "RK4": "classical Runge-Kutta 4, fixed step, hugsim compiled",
               "Scipy": "scipy.integrate {method} stepping the compiled right-hand side"}
