"""One run and its record; the Dataset that gathers the records."""

from __future__ import annotations

import dataclasses
import json
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._version import __version__
from ..core import batch as _batch
from ..core.layout import N_ACTUATORS
from ..discovery import discovery_attrs, variable_discovery
from ..errors import failure_text
from ..limits import output_samples
from ..model import STATE_LONG_NAMES
from ..outcome import Outcome, StopReason
from ..params import validate_vehicle
from ..params.schema import section_named
from ..problem import Problem
from ..results import CF_UNITS, cf_time_attrs, history_line, jsonable, portable
from ..solve import solve
from ..solvers import RK4, Dopri5, Scipy
from .common import REASONS, RUN_STATUSES
from .paths import nominal_value, resolve_path, vary_vehicle

# The global attribute hugsim_output of an ensemble Dataset: what the file is, for its
# readers (whether a sweep may replace it is decided by hugsim.outputs' record).
ENSEMBLE_OUTPUT = "ensemble"

# ---------------------------------------------------------------------------------------
# trajectory size
# ---------------------------------------------------------------------------------------

def n_model_states(kind: str, actuators: bool = False) -> int:
    """States of a model: 12 for ``"6dof"``, 6 for ``"longitudinal"``, plus the five
    actuators with actuator dynamics."""
    return (12 if kind == "6dof" else 6) + (N_ACTUATORS if actuators else 0)


def trajectory_nbytes(n_runs: int, duration_s: float, dt_s: float, kind: str,
                      actuators: bool = False) -> int:
    """Bytes of the ``trajectory`` array that ``trajectories=True`` stores.

    ``n_runs * n_times * n_states * 8`` with ``n_times = len(arange(0, duration, dt))
    + 1`` and :func:`n_model_states` states; the processes and dask executors briefly hold
    about twice this while they collect the results.
    """
    return int(n_runs * output_samples(duration_s, dt_s) * n_model_states(kind, actuators) * 8)


def _size_text(nbytes: float) -> str:
    for unit, scale in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if nbytes >= scale:
            return f"{nbytes / scale:.3g} {unit}"
    return f"{int(nbytes)} B"


def trajectory_size_message(n_runs: int, duration_s: float, dt_s: float, kind: str,
                            actuators: bool = False) -> str:
    """What :func:`simulate_many` reports before storing trajectories."""
    n_times = int(output_samples(duration_s, dt_s))
    n_states = n_model_states(kind, actuators)
    nbytes = trajectory_nbytes(n_runs, duration_s, dt_s, kind, actuators)
    return (f"trajectories=True stores {n_runs} runs x {n_times} times x {n_states} states of "
            f"float64 = {_size_text(nbytes)}")


# ---------------------------------------------------------------------------------------
# one run (serial, processes and dask executors)
# ---------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Job:
    """Everything a worker needs besides the runs (picklable by plain pickle): the
    nominal problem, the solver, whether to keep trajectories, and the physical checks."""

    problem: Problem
    solver: Dopri5 | RK4 | Scipy
    store: bool
    allow_unphysical: bool
    base_fields: frozenset

    @property
    def n_grid(self) -> int:
        return self.problem.grid.size


def prepare(job: Job, changes: Mapping[str, float], x0: np.ndarray) -> Problem | Outcome:
    """The run's problem, or the :class:`~hugsim.outcome.Outcome` of an invalid parameter
    set: one that breaks a physical rule the nominal vehicle keeps, that the model cannot
    take, under which an input leaves its limits, or whose arithmetic fails. Never
    raises for the values of one run."""
    try:
        vehicle = vary_vehicle(job.problem.model.vehicle, changes)
        if not job.allow_unphysical:
            findings = validate_vehicle(
                vehicle, sections={path.split(".")[0] for path in changes})
            new = [f for f in findings if f.field not in job.base_fields]
            if new:
                return Outcome.invalid("; ".join(str(f) for f in new))
        model = job.problem.model.with_vehicle(vehicle)
        return dataclasses.replace(job.problem, model=model, x0=x0)
    except Exception as exc:  # noqa: BLE001 - one run's values must not end the ensemble
        return Outcome.invalid(failure_text(exc))


@dataclass
class Record:
    """One run's entry in the Dataset."""

    outcome: Outcome
    t_final: float
    final_state: np.ndarray
    metrics: np.ndarray
    nfev: int = 0
    nsteps: int = 0
    nrejected: int = 0
    n_samples: int = 0
    trajectory: np.ndarray | None = None

    @classmethod
    def empty(cls, job: Job, n_states: int, outcome: Outcome) -> Record:
        """The record of a run that produced no states (invalid, failed)."""
        return cls(outcome, math.nan, np.full(n_states, math.nan),
                   np.full(_batch.N_METRICS, math.nan),
                   trajectory=np.full((job.n_grid, n_states), math.nan) if job.store else None)


def _record_from_result(res, job: Job) -> Record:
    """Metrics of a SimResult, by the definitions of ``SimResult.summary()``."""
    s = res.summary()
    theta, x = res.state("theta"), res.state("x")

    def num(value):
        return math.nan if value is None else float(value)

    metrics = np.full(_batch.N_METRICS, math.nan)
    if len(res.t):
        metrics[_batch.M_MAX_SURGE] = num(s["max_surge_speed_ms"])
        metrics[_batch.M_T_MAX_SURGE] = num(s["time_of_max_surge_speed_s"])
        metrics[_batch.M_MAX_SPEED] = num(s["max_speed_ms"])
        metrics[_batch.M_MIN_PITCH] = float(np.min(theta))
        metrics[_batch.M_MAX_PITCH] = float(np.max(theta))
        metrics[_batch.M_MIN_DEPTH], metrics[_batch.M_MAX_DEPTH] = map(num, s["depth_range_m"])
        metrics[_batch.M_PATH] = num(s["horizontal_distance_m"])
        metrics[_batch.M_DX] = float(x[-1] - x[0])
    trajectory = None
    if job.store:
        trajectory = np.full((job.n_grid, res.model.n_states), math.nan)
        trajectory[:len(res.t)] = res.states
    return Record(res.outcome, float(res.t_final), np.asarray(res.x_final, dtype=float),
                  metrics, int(res.solver["nfev"]), int(res.solver["n_steps"]),
                  int(res.solver.get("n_rejected", 0)), len(res.t), trajectory)


def run_one(job: Job, changes: Mapping[str, float], x0: np.ndarray) -> Record:
    """One run of the ensemble (serial, processes and dask executors). Never raises for
    one run's sake: an error in its solve is recorded as the run's failure."""
    problem = prepare(job, changes, x0)
    if isinstance(problem, Outcome):
        return Record.empty(job, x0.size, problem)
    try:
        return _record_from_result(solve(problem, job.solver), job)
    except Exception as exc:  # noqa: BLE001 - one run's failure must not end the ensemble
        return Record.empty(job, x0.size, Outcome.failed(failure_text(exc)))


def run_chunk(job: Job, chunk: list) -> list:
    """Run ``[(index, changes, x0), ...]``; returns ``[(index, record), ...]``."""
    return [(r, run_one(job, changes, x0)) for r, changes, x0 in chunk]


# ---------------------------------------------------------------------------------------
# results
# ---------------------------------------------------------------------------------------

_METRICS = (
    # (variable, metric slot, units, long name)
    ("max_surge_speed", _batch.M_MAX_SURGE, "m s-1",
     "largest surge velocity u on the output grid"),
    ("time_of_max_surge_speed", _batch.M_T_MAX_SURGE, "s",
     "output time of the first sample with the largest surge velocity"),
    ("max_speed", _batch.M_MAX_SPEED, "m s-1",
     "largest speed through the water V_B = sqrt(u^2 + v^2 + w^2) on the output grid"),
    ("min_pitch", _batch.M_MIN_PITCH, "rad", "smallest pitch angle theta on the output grid"),
    ("max_pitch", _batch.M_MAX_PITCH, "rad", "largest pitch angle theta on the output grid"),
    ("min_depth", _batch.M_MIN_DEPTH, "m", "smallest depth z (positive down) on the output grid"),
    ("max_depth", _batch.M_MAX_DEPTH, "m", "largest depth z (positive down) on the output grid"),
    ("horizontal_distance", _batch.M_PATH, "m",
     "horizontal path length: sum of hypot(dx, dy) between output samples"),
    ("x_displacement", _batch.M_DX, "m", "north position x at the last output sample minus "
                                         "at the first"),
)


class Collector:
    """Per-run arrays that every executor fills, then turned into the Dataset."""

    def __init__(self, n_runs, n_states, n_grid, store):
        self.outcome = np.empty(n_runs, dtype=object)
        self.t_final = np.full(n_runs, math.nan)
        self.final_state = np.full((n_runs, n_states), math.nan)
        self.metrics = np.full((n_runs, _batch.N_METRICS), math.nan)
        self.nfev = np.zeros(n_runs, dtype=np.int64)
        self.nsteps = np.zeros(n_runs, dtype=np.int64)
        self.nrejected = np.zeros(n_runs, dtype=np.int64)
        self.n_samples = np.zeros(n_runs, dtype=np.int64)
        self.trajectory = np.full((n_runs, n_grid, n_states), math.nan) if store else None
        self.worker_deaths: list[str] = []  # what the processes executor saw die

    def put(self, r: int, rec: Record) -> None:
        self.outcome[r] = rec.outcome
        self.t_final[r] = rec.t_final
        self.final_state[r] = rec.final_state
        self.metrics[r] = rec.metrics
        self.nfev[r], self.nsteps[r] = rec.nfev, rec.nsteps
        self.nrejected[r], self.n_samples[r] = rec.nrejected, rec.n_samples
        if self.trajectory is not None and rec.trajectory is not None:
            self.trajectory[r] = rec.trajectory


def _parameter_units(path: str) -> str | None:
    """A parameter's units: as declared for the vehicle file (UDUNITS spelling), or for
    the mapping terms by their kind."""
    p = resolve_path(path)
    if p.section == "added_mass":
        force = p.field[0] in "XYZ"
        linear = p.field[2] in "uvw"
        return {(True, True): "kg", (False, False): "kg m2"}.get((force, linear), "kg m")
    if p.section == "damping":
        return None  # each term has units of its own (force per velocity, per velocity^2)
    unit = next(f.unit for f in section_named(p.section).fields if f.key == p.field)
    return CF_UNITS.get(unit, unit)


def parameter_variable(path: str) -> str:
    """The ensemble Dataset's name of the varied vehicle parameter ``path``
    (``damping.X_uu`` -> ``damping_X_uu``, ``rigid_body.cg_m[2]`` -> ``rigid_body_cg_m_2``):
    CF 2.3 names are letters, digits and underscores. The variable's attribute
    ``hugsim_parameter`` holds the path."""
    return re.sub(r"[^A-Za-z0-9_]+", "_", path).strip("_")


def stacked_states(ds, *, final: bool = False):
    """An ensemble Dataset's states as one ``xarray.DataArray`` with a last dimension
    ``state`` (in the model's order, the attribute ``states``): the stored trajectories
    (``run``, ``time``, ``state``), or with ``final=True`` the states where each run
    stopped (``run``, ``state``)."""
    names = ds.attrs["states"].split()
    variables = [f"final_{n}" for n in names] if final else names
    missing = [v for v in variables if v not in ds]
    if missing:
        raise ValueError(f"the ensemble holds no {', '.join(missing)}"
                         + ("" if final else " (run it with trajectories=True)"))
    table = ds[variables].to_dataarray("state").assign_coords(state=names)
    return table.transpose("run", ..., "state")


def dataset(col: Collector, *, vehicle, kind, runs, state_names, state_units, grid_t,
            attrs):
    import xarray as xr

    n_runs = len(runs)
    coords: dict[str, Any] = {
        "run": ("run", np.arange(n_runs), {"long_name": "run index", "units": "1",
                                           "coverage_content_type": "coordinate"}),
    }
    varied = list(dict.fromkeys(path for changes in runs for path in changes))
    for path in varied:
        nominal = nominal_value(vehicle, path)
        values = np.array([changes.get(path, math.nan if nominal is None else nominal)
                           for changes in runs], dtype=float)
        a = {"long_name": f"vehicle parameter {path}", "hugsim_kind": "parameter",
             "hugsim_parameter": path, "coverage_content_type": "referenceInformation",
             "nominal": math.nan if nominal is None else nominal}
        units = _parameter_units(path)
        if units:
            a["units"] = units
        coords[parameter_variable(path)] = ("run", values, a)
    if len(coords) != len(varied) + 1:
        raise ValueError(f"varied parameters {varied} give clashing variable names")
    outcomes = [o if o is not None else Outcome.not_run() for o in col.outcome]
    finished = np.array([o.reason is not StopReason.INTERRUPTED for o in outcomes])
    status = np.array([o.status for o in outcomes], dtype=object)
    label = {"coverage_content_type": "auxiliaryInformation"}
    data: dict[str, Any] = {
        "status": ("run", status, {
            "long_name": "run status", "flag_values": " ".join(RUN_STATUSES), **label}),
        "reason": ("run", np.array([o.reason.value for o in outcomes], dtype=object),
                   {"long_name": "why the run stopped", "flag_values": " ".join(REASONS),
                    **label}),
        "message": ("run", np.array([o.message for o in outcomes], dtype=object),
                    {"long_name": "what happened", **label}),
        "t_final": ("run", col.t_final, {"units": "s", "long_name": "time where the "
                                         "integration stopped (last valid state)", **label}),
    }
    units = [CF_UNITS.get(u, u) for u in state_units]
    for k, (name, unit) in enumerate(zip(state_names, units, strict=True)):
        data[f"final_{name}"] = ("run", col.final_state[:, k], {
            "units": unit, "long_name": f"{STATE_LONG_NAMES[name]}, where the integration "
            "stopped", "hugsim_kind": "final_state", **variable_discovery(name)})
    for name, slot, unit, long_name in _METRICS:
        # no standard name: an extreme over a run would need a CF cell method on a time
        # that the variable does not have
        data[name] = ("run", col.metrics[:, slot], {"units": unit, "long_name": long_name,
                                                    "coverage_content_type": "modelResult"})
    for name, values, long_name in (
            ("nfev", col.nfev, "right-hand-side evaluations"),
            ("nsteps", col.nsteps, "accepted integration steps"),
            ("nrejected", col.nrejected, "rejected integration steps"),
            ("n_samples", col.n_samples, "output samples written (grid points up to the stop)")):
        data[name] = ("run", values, {"units": "1", "long_name": long_name, **label})
    if col.trajectory is not None:
        coords["time"] = ("time", grid_t, {**cf_time_attrs(None),
                                           "coverage_content_type": "coordinate"})
        for k, (name, unit) in enumerate(zip(state_names, units, strict=True)):
            data[name] = (("run", "time"), col.trajectory[:, :, k], {
                "units": unit, "long_name": f"{STATE_LONG_NAMES[name]} (NaN after the run "
                "stopped)", "hugsim_kind": "state", **variable_discovery(name)})
    ds = xr.Dataset(data, coords=coords)
    for name in ds.coords:  # CF 2.5.1: a coordinate has no fill value
        ds[name].encoding["_FillValue"] = None
    counts = {s: int(np.sum(status == s)) for s in RUN_STATUSES}
    ds.attrs = {
        **discovery_attrs(
            title=f"hugsim ensemble of {n_runs} runs of {vehicle.name}",
            summary=(f"An ensemble of {n_runs} simulated flights of the vehicle "
                     f"{vehicle.name} ({kind} model after Latifah et al. 2023, hugsim), "
                     f"varying {', '.join(varied) or 'nothing of the vehicle'}: per-run "
                     "status, final state and metrics"
                     + (", and the states on a time grid" if col.trajectory is not None
                        else "") + ". Model output, not measured data."),
            t=grid_t, content=(col.t_final, col.final_state, col.metrics)),
        "history": history_line("simulated"),
        "hugsim_output": ENSEMBLE_OUTPUT,
        "source": f"hugsim {__version__}",
        "vehicle": vehicle.name,
        "model": kind,
        "n_runs": n_runs,
        "varied_parameters": ", ".join(varied),
        "states": " ".join(state_names),
        "status_counts_json": json.dumps(counts),
        # 0 when Ctrl-C stopped the ensemble (EnsembleInterrupted): the runs it halted or
        # never started have reason "interrupted"
        "complete": int(finished.all()),
        "n_finished": int(finished.sum()),
        "worker_deaths_json": json.dumps(col.worker_deaths),
        "vehicle_parameters_json": json.dumps(portable(jsonable(vehicle.to_dict()))),
        **attrs,
    }
    return ds
