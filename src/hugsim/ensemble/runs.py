"""One run and its record; the Dataset that gathers the records."""

from __future__ import annotations

import dataclasses
import json
import math
import typing
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._version import __version__
from ..core import batch as _batch
from ..core.layout import N_ACTUATORS
from ..inputs import InputLimitError, Inputs
from ..model import STATE_LONG_NAMES, GliderModel
from ..params import validate_vehicle
from ..params.vehicle import Vehicle
from ..results import _CF_UNITS, jsonable
from ..simulate import DivergenceGuard, depth_reached, simulate, surfaced
from .common import REASONS, RUN_STATUSES
from .paths import nominal_value, resolve_path, vary_vehicle

# The global attribute hugsim_output of an ensemble Dataset: it tells a later sweep that
# the file at its output path is hugsim's to replace (hugsim.ensemble.is_ensemble_file).
ENSEMBLE_OUTPUT = "ensemble"

# ---------------------------------------------------------------------------------------
# trajectory size
# ---------------------------------------------------------------------------------------

def _output_grid(duration_s: float, dt_s: float) -> np.ndarray:
    """The output grid of :func:`hugsim.simulate`."""
    t_end = float(duration_s)
    g = np.arange(0.0, t_end + 0.5 * dt_s, dt_s)
    return g[g <= t_end * (1 + 1e-12)]


def n_model_states(kind: str, actuators: bool = False) -> int:
    """States of a model: 12 for ``"6dof"``, 6 for ``"longitudinal"``, plus the five
    actuators with actuator dynamics."""
    return (12 if kind == "6dof" else 6) + (N_ACTUATORS if actuators else 0)


def trajectory_nbytes(n_runs: int, duration_s: float, dt_s: float, kind: str,
                      actuators: bool = False) -> int:
    """Bytes of the ``trajectory`` array that ``trajectories=True`` stores.

    ``n_runs * n_times * n_states * 8`` with ``n_times = len(arange(0, duration, dt))
    + 1`` and :func:`n_model_states` states; the processes and dask backends briefly hold
    about twice this while they collect the results.
    """
    return int(n_runs) * _output_grid(duration_s, dt_s).size \
        * n_model_states(kind, actuators) * 8


def _size_text(nbytes: float) -> str:
    for unit, scale in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if nbytes >= scale:
            return f"{nbytes / scale:.3g} {unit}"
    return f"{int(nbytes)} B"


def trajectory_size_message(n_runs: int, duration_s: float, dt_s: float, kind: str,
                            actuators: bool = False) -> str:
    """What :func:`simulate_many` reports before storing trajectories."""
    n_times = _output_grid(duration_s, dt_s).size
    n_states = n_model_states(kind, actuators)
    nbytes = trajectory_nbytes(n_runs, duration_s, dt_s, kind, actuators)
    return (f"trajectories=True stores {n_runs} runs x {n_times} times x {n_states} states of "
            f"float64 = {_size_text(nbytes)}")


# ---------------------------------------------------------------------------------------
# one run (serial, processes and dask backends)
# ---------------------------------------------------------------------------------------

def _rebuild(cls, data):
    """A dataclass instance from the nested dictionaries of ``Vehicle.to_dict()``."""
    hints = typing.get_type_hints(cls)
    kwargs = {}
    for f in dataclasses.fields(cls):
        value, hint = data[f.name], hints[f.name]
        if dataclasses.is_dataclass(hint):
            value = _rebuild(hint, value)
        elif isinstance(value, list):
            value = tuple(value)
        kwargs[f.name] = value
    return cls(**kwargs)


@dataclass
class _Job:
    """Everything a worker needs besides the runs (picklable by plain pickle)."""

    vehicle: Vehicle
    kind: str
    actuators: bool
    free_surface: bool
    current_ms: tuple
    inputs: Inputs
    duration_s: float
    dt_s: float
    rtol: float
    atol: float
    max_step: float
    guard: DivergenceGuard
    events: tuple  # (what, value) of depth_reached / surfaced
    store: bool
    allow_unphysical: bool
    base_fields: frozenset

    def __getstate__(self):
        state = dict(self.__dict__)
        state["vehicle"] = self.vehicle.to_dict()  # mappingproxy does not pickle
        return state

    def __setstate__(self, state):
        state = dict(state)
        state["vehicle"] = _rebuild(Vehicle, state["vehicle"])
        self.__dict__.update(state)

    def event_functions(self) -> list[Callable]:
        return [depth_reached(v) if what == "depth" else surfaced() for what, v in self.events]


def _prepare(job: _Job, changes: Mapping[str, float]) -> tuple[GliderModel | None, str]:
    """The run's model, or None and why the parameter set is invalid."""
    vehicle = vary_vehicle(job.vehicle, changes)
    if not job.allow_unphysical:
        try:
            findings = validate_vehicle(
                vehicle, sections={path.split(".")[0] for path in changes})
        except ValueError as exc:  # numpy.linalg.LinAlgError for overflowing values
            return None, f"invalid: the checks of the vehicle failed: {exc}"
        new = [f for f in findings if f.field not in job.base_fields]
        if new:
            return None, "invalid: " + "; ".join(str(f) for f in new)
    try:
        model = GliderModel(vehicle, job.kind, actuators=job.actuators,
                            free_surface=job.free_surface, current_ms=job.current_ms)
    except ValueError as exc:
        return None, f"invalid: {exc}"
    try:
        job.inputs.check_limits(model)
    except InputLimitError as exc:
        return None, f"invalid: {exc}"
    return model, ""


def _invalid_record(job: _Job, n_states: int, n_grid: int, message: str) -> dict:
    return dict(status="invalid", message=message, t_final=math.nan,
                final_state=np.full(n_states, math.nan),
                metrics=np.full(_batch.N_METRICS, math.nan), nfev=0, nsteps=0, nrejected=0,
                n_samples=0,
                trajectory=np.full((n_grid, n_states), math.nan) if job.store else None)


def _record_from_result(res, job: _Job, n_grid: int) -> dict:
    """Metrics of a SimResult, by the definitions of ``SimResult.summary()``."""
    s = res.summary()
    has = len(res.t) > 0
    theta, x = res.state("theta"), res.state("x")

    def num(value):
        return math.nan if value is None else float(value)

    metrics = np.full(_batch.N_METRICS, math.nan)
    if has:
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
        trajectory = np.full((n_grid, res.model.n_states), math.nan)
        trajectory[:len(res.t)] = res.states
    return dict(status=res.status, message=res.message, t_final=float(res.t_final),
                final_state=np.asarray(res.x_final, dtype=float), metrics=metrics,
                nfev=int(res.solver["nfev"]), nsteps=int(res.solver["n_steps"]),
                nrejected=int(res.solver.get("n_rejected", 0)), n_samples=len(res.t),
                trajectory=trajectory)


def _run_one(job: _Job, changes: Mapping[str, float], x0: np.ndarray) -> dict:
    n_grid = _output_grid(job.duration_s, job.dt_s).size
    model, why = _prepare(job, changes)
    if model is None:
        return _invalid_record(job, x0.size, n_grid, why)
    res = simulate(model, job.inputs, job.duration_s, x0, dt_s=job.dt_s,
                   events=job.event_functions(), rtol=job.rtol, atol=job.atol,
                   max_step=job.max_step, guard=job.guard, backend="compiled")
    return _record_from_result(res, job, n_grid)


def _run_chunk(job: _Job, chunk: list) -> list:
    """Run ``[(index, changes, x0), ...]``; returns ``[(index, record), ...]``."""
    return [(r, _run_one(job, changes, x0)) for r, changes, x0 in chunk]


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


class _Collector:
    """Per-run arrays that every backend fills, then turned into the Dataset."""

    def __init__(self, n_runs, n_states, n_grid, store):
        self.status = np.empty(n_runs, dtype=object)
        self.message = np.empty(n_runs, dtype=object)
        self.t_final = np.full(n_runs, math.nan)
        self.final_state = np.full((n_runs, n_states), math.nan)
        self.metrics = np.full((n_runs, _batch.N_METRICS), math.nan)
        self.nfev = np.zeros(n_runs, dtype=np.int64)
        self.nsteps = np.zeros(n_runs, dtype=np.int64)
        self.nrejected = np.zeros(n_runs, dtype=np.int64)
        self.n_samples = np.zeros(n_runs, dtype=np.int64)
        self.trajectory = np.full((n_runs, n_grid, n_states), math.nan) if store else None

    def put(self, r: int, rec: dict) -> None:
        self.status[r], self.message[r] = rec["status"], rec["message"]
        self.t_final[r] = rec["t_final"]
        self.final_state[r] = rec["final_state"]
        self.metrics[r] = rec["metrics"]
        self.nfev[r], self.nsteps[r] = rec["nfev"], rec["nsteps"]
        self.nrejected[r], self.n_samples[r] = rec["nrejected"], rec["n_samples"]
        if self.trajectory is not None:
            self.trajectory[r] = rec["trajectory"]


def _reason(status: str, message: str, event_names: Mapping[str, str]) -> str:
    """The short reason code of a run (one of :data:`REASONS`) from its status and message."""
    if status == "completed":
        return "none"
    if status == "invalid":
        return "invalid"
    if status == "event":
        for name, what in event_names.items():
            if f"event '{name}'" in message:
                return what
        return "depth" if "depth" in message else "surface"
    for text, code in (("non-finite state", "nonfinite"), ("Euler-angle singularity", "euler"),
                       ("speed V_B", "speed"), ("angular rate", "rate"),
                       ("step size fell below", "step"),
                       ("non-finite derivative or singular mass matrix", "rhs"),
                       ("solver failed", "solver")):
        if text in message:
            return code
    return "rhs"


_UNIT_SUFFIXES = (("_kgm3", "kg m-3"), ("_ms2", "m s-2"), ("_kgm2", "kg m2"), ("_m3", "m3"),
                  ("_kg", "kg"), ("_m", "m"), ("_N", "N"), ("_L", "L"), ("_deg", "degree"))


def _parameter_units(path: str) -> str | None:
    p = resolve_path(path)
    if p.section == "rigid_body.inertia_kgm2":
        return "kg m2"
    if p.section == "added_mass":
        force = p.field[0] in "XYZ"
        linear = p.field[2] in "uvw"
        return {(True, True): "kg", (False, False): "kg m2"}.get((force, linear), "kg m")
    for suffix, units in _UNIT_SUFFIXES:
        if p.field.endswith(suffix):
            return units
    return None


def _dataset(col: _Collector, *, vehicle, kind, runs, state_names, state_units, grid_t,
             event_names, attrs):
    import xarray as xr

    n_runs = len(runs)
    coords: dict[str, Any] = {
        "run": ("run", np.arange(n_runs), {"long_name": "run index"}),
        "state": ("state", np.array(state_names, dtype=object),
                  {"long_name": "model state", "units_of_each": ", ".join(
                      f"{n} [{_CF_UNITS.get(u, u)}]"
                      for n, u in zip(state_names, state_units, strict=True))}),
    }
    varied = list(dict.fromkeys(path for changes in runs for path in changes))
    for path in varied:
        nominal = nominal_value(vehicle, path)
        values = np.array([changes.get(path, math.nan if nominal is None else nominal)
                           for changes in runs], dtype=float)
        a = {"long_name": f"vehicle parameter {path}", "hugsim_kind": "parameter",
             "nominal": math.nan if nominal is None else nominal}
        units = _parameter_units(path)
        if units:
            a["units"] = units
        coords[path] = ("run", values, a)
    reasons = np.array([_reason(s, m, event_names) for s, m in zip(col.status, col.message,
                                                                    strict=True)], dtype=object)
    data: dict[str, Any] = {
        "status": ("run", col.status.astype(object), {
            "long_name": "run status", "flag_values": " ".join(RUN_STATUSES)}),
        "reason": ("run", reasons, {"long_name": "why the run stopped",
                                    "flag_values": " ".join(REASONS)}),
        "message": ("run", col.message.astype(object), {"long_name": "what happened"}),
        "t_final": ("run", col.t_final, {"units": "s", "long_name": "time where the "
                                         "integration stopped (last valid state)"}),
        "final_state": (("run", "state"), col.final_state,
                        {"long_name": "state where the integration stopped (SI units, rad; "
                                      "see state:units_of_each)"}),
    }
    for name, slot, units, long_name in _METRICS:
        data[name] = ("run", col.metrics[:, slot], {"units": units, "long_name": long_name})
    for name, values, long_name in (
            ("nfev", col.nfev, "right-hand-side evaluations"),
            ("nsteps", col.nsteps, "accepted integration steps"),
            ("nrejected", col.nrejected, "rejected integration steps"),
            ("n_samples", col.n_samples, "output samples written (grid points up to the stop)")):
        data[name] = ("run", values, {"units": "1", "long_name": long_name})
    if col.trajectory is not None:
        coords["time"] = ("time", grid_t, {"units": "s", "standard_name": "time", "axis": "T",
                                           "long_name": "time since the start of the run"})
        data["trajectory"] = (("run", "time", "state"), col.trajectory, {
            "long_name": "states on the output grid (NaN after the run stopped)",
            "state_long_names": ", ".join(STATE_LONG_NAMES[n] for n in state_names)})
    ds = xr.Dataset(data, coords=coords)
    counts = {s: int(np.sum(col.status == s)) for s in RUN_STATUSES}
    ds.attrs = {
        "title": f"hugsim ensemble of {n_runs} runs of {vehicle.name}",
        "hugsim_output": ENSEMBLE_OUTPUT,
        "source": f"hugsim {__version__}",
        "vehicle": vehicle.name,
        "model": kind,
        "n_runs": n_runs,
        "varied_parameters": ", ".join(varied),
        "status_counts_json": json.dumps(counts),
        "vehicle_parameters_json": json.dumps(jsonable(vehicle.to_dict())),
        **attrs,
    }
    return ds
