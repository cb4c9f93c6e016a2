"""simulate_many: many runs of one model, gathered in one xarray Dataset."""

from __future__ import annotations

import dataclasses
import json
import math
import sys
import time
import warnings
from collections.abc import Callable, Mapping, Sequence

import numpy as np

from ..inputs import Inputs
from ..model import MODEL_KINDS, GliderModel
from ..params import validate_vehicle
from ..params.vehicle import Vehicle
from ..simulate import DivergenceGuard, depth_reached, surfaced
from .backends import _cpu_count, _progress, _run_compiled, _run_dask, _run_processes, _run_serial
from .common import (
    _DEFAULT_GUARD,
    AUTO_PROGRESS_RUNS,
    BACKENDS,
    TRAJECTORY_WARN_BYTES,
    EnsembleSizeWarning,
    logger,
)
from .paths import _number, resolve_path
from .runs import (
    _Collector,
    _dataset,
    _Job,
    _output_grid,
    trajectory_nbytes,
    trajectory_size_message,
)

# ---------------------------------------------------------------------------------------
# simulate_many
# ---------------------------------------------------------------------------------------

def _check_options(**values) -> None:
    for name, value in values.items():
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0:
            raise ValueError(f"{name} = {value!r} must be a number > 0")


def _event_specs(events) -> tuple:
    specs = []
    for ev in events:
        spec = getattr(ev, "hugsim_event", None)
        if spec is None:
            raise ValueError(f"events: {ev!r} is not supported in an ensemble; use "
                             "hugsim.depth_reached(depth_m) and hugsim.surfaced()")
        specs.append((spec[0], None if spec[1] is None else float(spec[1])))
    if sum(what == "depth" for what, _ in specs) > 1:
        raise ValueError("events: at most one depth_reached event")
    return tuple(specs)


def simulate_many(
    vehicle: Vehicle,
    kind: str,
    inputs: Inputs | None,
    duration_s: float,
    runs: Sequence[Mapping[str, float]],
    *,
    x0=None,
    dt_s: float = 1.0,
    backend: str = "processes",
    n_jobs: int | None = None,
    client=None,
    rtol: float = 1e-6,
    atol: float = 1e-9,
    max_step: float = math.inf,
    guard: DivergenceGuard = _DEFAULT_GUARD,
    events: Sequence[Callable] = (),
    trajectories: bool = False,
    progress: bool | None = None,
    allow_unphysical: bool = False,
    chunk_size: int | None = None,
    actuators: bool = False,
    free_surface: bool = False,
    current_ms=(0.0, 0.0, 0.0),
):
    """Run one model many times, once per parameter set, and collect per-run metrics.

    Parameters
    ----------
    vehicle
        The nominal vehicle; each run applies its changes with :func:`vary_vehicle`.
    kind
        ``"6dof"`` or ``"longitudinal"``.
    inputs
        :class:`~hugsim.inputs.Inputs` schedules (SI units), the same for every run, or
        None for all inputs zero.
    duration_s
        Length of each run [s].
    runs
        One ``{path: value}`` per run (see :func:`grid`, :func:`sample`); ``{}`` is the
        nominal vehicle.
    x0
        Initial state: None (at rest at the origin), one state for all runs, or an
        (n_runs, n_states) array, in the model's state order (SI, radians).
    dt_s
        Output-grid spacing [s]; the metrics are taken over the grid samples.
    backend
        ``"processes"`` (default: joblib's loky processes over chunks of runs),
        ``"serial"`` (a loop over ``hugsim.simulate(..., backend="compiled")``),
        ``"dask"`` (chunks mapped over a ``dask.distributed`` cluster) or
        ``"compiled"`` (one parallel numba kernel in this process).
    n_jobs
        Worker processes (``"processes"``; default every usable CPU) or numba threads
        (``"compiled"``; default ``numba.get_num_threads()``). The results are the same
        for any value.
    client
        For ``"dask"``: a ``distributed.Client``, or a scheduler address such as
        ``"tcp://10.0.0.1:8786"`` (a client is then opened and closed here).
    rtol, atol, max_step, guard, events
        As for :func:`hugsim.simulate` (events: only :func:`~hugsim.depth_reached` and
        :func:`~hugsim.surfaced`).
    trajectories
        Also store every run's states on the output grid as ``trajectory(run, time,
        state)``: ``n_runs * n_times * n_states * 8`` bytes (12 states 6-DOF, 6
        longitudinal; 10 000 runs of 1000 s at dt 1 s, 6-DOF: 0.96 GB). The size is
        logged before the run, and an :class:`EnsembleSizeWarning` is issued above
        ~1 GB (:data:`TRAJECTORY_WARN_BYTES`); see :func:`trajectory_nbytes`.
    progress
        Show a tqdm progress bar on stderr; None (default) shows one for 200 runs or
        more when stderr is a terminal.
    actuators, free_surface
        Fly every run with actuator dynamics and/or the free surface
        (:class:`~hugsim.GliderModel`); x0 then includes the actuators' positions (zero,
        at rest, when x0 is None).
    current_ms
        A constant ocean current (north, east, down) [m/s] for every run
        (:class:`~hugsim.GliderModel`).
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
        (``"completed"``, ``"event"``, ``"diverged"``, ``"invalid"``), ``reason`` (one of
        :data:`REASONS`), ``message``, ``t_final`` [s], ``final_state``, the metrics
        ``max_surge_speed``, ``time_of_max_surge_speed``, ``max_speed``, ``min_pitch``,
        ``max_pitch`` [rad], ``min_depth``, ``max_depth``, ``horizontal_distance`` (path
        length), ``x_displacement`` [m, s], the counts ``nfev``, ``nsteps``,
        ``nrejected``, ``n_samples``, and optionally ``trajectory``. A diverged run keeps
        the metrics of its samples up to the divergence; an invalid one has NaN. Attributes
        name the vehicle, model, duration, grid, tolerances, guard and backend.

    Raises
    ------
    ValueError
        Before any run, for an unknown parameter path, a non-numeric value, a bad option.
    """
    import xarray  # noqa: F401  (fail early if missing)

    if kind not in MODEL_KINDS:
        raise ValueError(f"kind = {kind!r} is not one of {', '.join(MODEL_KINDS)}")
    if backend not in BACKENDS:
        raise ValueError(f"backend = {backend!r} is not one of {', '.join(BACKENDS)}")
    inputs = Inputs() if inputs is None else inputs
    if not isinstance(inputs, Inputs):
        raise TypeError(f"inputs must be hugsim.Inputs schedules (the same for every run), "
                        f"got {inputs!r}")
    _check_options(duration_s=duration_s, dt_s=dt_s, rtol=rtol, atol=atol, max_step=max_step)
    if n_jobs is not None and (isinstance(n_jobs, bool) or not isinstance(n_jobs, int)
                               or n_jobs < 1):
        raise ValueError(f"n_jobs = {n_jobs!r} must be a whole number >= 1 or None")
    if chunk_size is not None and (isinstance(chunk_size, bool) or not isinstance(chunk_size, int)
                                   or chunk_size < 1):
        raise ValueError(f"chunk_size = {chunk_size!r} must be a whole number >= 1 or None")
    if backend == "dask" and client is None:
        raise ValueError("backend = 'dask' needs client= (a distributed.Client, or a scheduler "
                         "address such as 'tcp://host:8786')")
    if isinstance(runs, Mapping) or not isinstance(runs, Sequence) or len(runs) == 0:
        raise ValueError("runs must be a non-empty list of {path: value} dictionaries")
    event_specs = _event_specs(events)
    canonical_runs = []
    for k, changes in enumerate(runs):
        if not isinstance(changes, Mapping):
            raise ValueError(f"runs[{k}] = {changes!r} must be a {{path: value}} dictionary")
        out = {}
        for path, value in changes.items():
            p = resolve_path(path, vehicle)
            if p.canonical in out:
                raise ValueError(f"runs[{k}] sets {p.canonical} twice")
            out[p.canonical] = _number(value, f"runs[{k}][{path!r}]")
        canonical_runs.append(out)
    n_runs = len(canonical_runs)
    # raises if the model cannot take the vehicle
    state_model = GliderModel(vehicle, kind, actuators=actuators, free_surface=free_surface,
                              current_ms=current_ms)
    n_states = state_model.n_states
    y0 = np.zeros((n_runs, n_states)) if x0 is None else np.array(x0, dtype=float)
    if y0.shape == (n_states,):
        y0 = np.tile(y0, (n_runs, 1))
    if y0.shape != (n_runs, n_states) or not np.all(np.isfinite(y0)):
        raise ValueError(f"x0 must be None, {n_states} finite numbers "
                         f"({', '.join(state_model.state_names)}) or an array of shape "
                         f"({n_runs}, {n_states}), got shape {np.shape(x0)}")
    y0 = np.ascontiguousarray(y0)
    grid_t = _output_grid(duration_s, dt_s)
    if trajectories:
        text = trajectory_size_message(n_runs, duration_s, dt_s, kind, actuators)
        logger.info(text)
        if trajectory_nbytes(n_runs, duration_s, dt_s, kind, actuators) > TRAJECTORY_WARN_BYTES:
            warnings.warn(f"{text} (the processes and dask backends briefly need about twice "
                          "that); pass trajectories=False to keep only the metrics",
                          EnsembleSizeWarning, stacklevel=2)
    job = _Job(vehicle=vehicle, kind=kind, actuators=bool(actuators),
               free_surface=bool(free_surface), current_ms=state_model.current_ms,
               inputs=inputs, duration_s=float(duration_s),
               dt_s=float(dt_s), rtol=float(rtol), atol=float(atol), max_step=float(max_step),
               guard=guard, events=event_specs, store=bool(trajectories),
               allow_unphysical=bool(allow_unphysical),
               base_fields=frozenset(f.field for f in validate_vehicle(vehicle)))
    show = bool(progress) if progress is not None else (
        n_runs >= AUTO_PROGRESS_RUNS and sys.stderr.isatty())
    col = _Collector(n_runs, n_states, grid_t.size, trajectories)
    workers = n_jobs
    if backend == "processes" and n_jobs is None:
        workers = _cpu_count()
    elif backend == "compiled" and n_jobs is None:
        import numba

        workers = numba.get_num_threads()
    start = time.perf_counter()
    with _progress(show, n_runs, backend) as bar:
        if backend == "serial":
            _run_serial(job, canonical_runs, y0, col, bar)
        elif backend == "processes":
            _run_processes(job, canonical_runs, y0, col, bar, workers, chunk_size)
        elif backend == "dask":
            _run_dask(job, canonical_runs, y0, col, bar, client, chunk_size)
        else:
            _run_compiled(job, canonical_runs, y0, col, bar, n_jobs, show,
                          state_model.state_names)
    wall = time.perf_counter() - start
    event_names = {(depth_reached(v) if w == "depth" else surfaced()).__name__: w
                   for w, v in event_specs}
    attrs = {
        "duration_s": float(duration_s), "dt_s": float(dt_s), "backend": backend,
        "n_jobs": int(workers or 0), "rtol": float(rtol), "atol": float(atol),
        "max_step_s": float(max_step), "max_speed_ms": float(guard.max_speed_ms),
        "max_rate_rads": float(guard.max_rate_rads),
        "events": ", ".join(event_names) or "none",
        "allow_unphysical": int(bool(allow_unphysical)),
        "actuator_dynamics": int(bool(actuators)), "free_surface": int(bool(free_surface)),
        "current_ms": json.dumps(list(state_model.current_ms)),
        "inputs_json": json.dumps({name: dataclasses.asdict(s)
                                   for name, s in inputs.schedules.items()}),
        "wall_time_s": wall,
        "integrator": "Dormand-Prince 5(4), hugsim compiled (scipy RK45 steps)",
    }
    return _dataset(col, vehicle=vehicle, kind=kind, runs=canonical_runs,
                    state_names=state_model.state_names, state_units=state_model.state_units,
                    grid_t=grid_t, event_names=event_names, attrs=attrs)
