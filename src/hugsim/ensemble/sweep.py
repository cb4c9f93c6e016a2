"""Sweep files: an ensemble described in TOML, and the CLI entry point."""

from __future__ import annotations

import contextlib
import dataclasses
import json
from pathlib import Path

import numpy as np

from ..checks import shown, typed
from ..errors import MissingFileError
from ..files import read_toml
from ..model import MODEL_KINDS
from ..outputs import result_file
from .common import EXECUTORS, EnsembleInterrupted, SweepConfigError
from .runner import simulate_many
from .runs import parameter_variable
from .sampling import grid, sample

# ---------------------------------------------------------------------------------------
# sweep configuration files
# ---------------------------------------------------------------------------------------

_SWEEP_KEYS = {
    "scenario": "str", "vehicle": "str", "model": "str", "duration_s": "num", "runs": "int",
    "seed": "int", "executor": "str", "n_jobs": "int", "scheduler": "str",
    "allow_unphysical": "bool", "chunk_size": "int",
}
_OUTPUT_KEYS = {"dt_s": "num", "trajectories": "bool"}
_CONFIG_SECTIONS = ("sweep", "grid", "random", "inputs", "output")


def _resolve_file(name: str, base: Path) -> str:
    """A name relative to the config file's folder if such a file exists there."""
    candidate = base / name
    if (name.endswith(".toml") and not Path(name).is_absolute() and candidate.is_file()):
        return str(candidate)
    return name


def sweep_from_config(path: str | Path):
    """Run the sweep that a TOML file describes and return its Dataset.

    The file::

        [sweep]
        scenario = "paper-thruster"   # built-in or scenario file: vehicle, model, duration,
                                      # inputs, initial state, solver options, stops
        # vehicle = "hug-consistent"  # instead of, or overriding, the scenario's
        # model = "6dof"
        # duration_s = 300.0
        runs = 100                    # random samples (needs [random])
        seed = 1
        executor = "processes"        # serial, processes, dask, compiled
        n_jobs = 4
        # scheduler = "tcp://10.0.0.1:8786"   # dask (implies executor = "dask")
        # allow_unphysical = false

        [grid]                        # Cartesian product
        "thruster.max_thrust_N" = [3.0, 4.0, 5.555]

        [random]                      # sample() distributions
        "damping.X_uu" = {kind = "relative_uniform", nominal_fraction = 0.2}
        "added_mass.Z_wdot" = {kind = "normal", mean = -12.92, std = 1.0}

        [inputs]                      # optional: replaces the scenario's inputs (same keys)
        thrust = 1.0

        [output]
        dt_s = 1.0                    # default: the scenario's output.dt_s, else 1 s
        trajectories = false

    With both [grid] and [random] every grid point is combined with each of the ``runs``
    samples (grid outer, samples inner; sample k is the same at every grid point). With
    neither, one nominal run (or ``runs`` identical ones) is made.

    Parameters
    ----------
    path
        The TOML file; relative vehicle and scenario file names are looked up beside it
        first.

    Returns
    -------
    xarray.Dataset
        As :func:`simulate_many`, with attributes ``sweep_config``, ``scenario`` and
        ``seed``.

    Raises
    ------
    SweepConfigError
        Naming the section and key of an unusable entry.
    """
    from ..params import load_vehicle
    from ..scenario import Scenario, load_scenario

    path = Path(path)
    if not path.is_file():
        raise MissingFileError(f"sweep config not found: {path}")
    data = read_toml(path, SweepConfigError)
    where = str(path)
    for key, value in data.items():
        if key not in _CONFIG_SECTIONS:
            raise SweepConfigError(f"{where}: unknown section [{key}] (allowed: "
                                   f"{', '.join(_CONFIG_SECTIONS)})")
        if not isinstance(value, dict):
            raise SweepConfigError(f"{where}: [{key}] must be a table")
    sweep = data.get("sweep")
    if sweep is None:
        raise SweepConfigError(f"{where}: missing section [sweep]")
    for key, value in sweep.items():
        if key == "backend":
            raise SweepConfigError(f"{where}: sweep.backend is now sweep.executor (one of "
                                   f"{', '.join(EXECUTORS)})")
        if key not in _SWEEP_KEYS:
            raise SweepConfigError(f"{where}: unknown field sweep.{key} (allowed: "
                                   f"{', '.join(_SWEEP_KEYS)})")
        typed(where, f"sweep.{key}", value, _SWEEP_KEYS[key], SweepConfigError)
    output = data.get("output", {})
    for key, value in output.items():
        if key not in _OUTPUT_KEYS:
            raise SweepConfigError(f"{where}: unknown field output.{key} (allowed: "
                                   f"{', '.join(_OUTPUT_KEYS)})")
        typed(where, f"output.{key}", value, _OUTPUT_KEYS[key], SweepConfigError)
    base = path.parent
    scenario = None
    if "scenario" in sweep:
        try:
            scenario = load_scenario(_resolve_file(sweep["scenario"], base))
        except (ValueError, FileNotFoundError) as exc:
            raise SweepConfigError(f"{where}: sweep.scenario: {exc}") from None
    vehicle_name = sweep.get("vehicle", scenario.vehicle if scenario else None)
    if vehicle_name is None:
        raise SweepConfigError(f"{where}: [sweep] needs scenario or vehicle")
    allow = sweep.get("allow_unphysical", False)
    try:
        vehicle = load_vehicle(_resolve_file(vehicle_name, base), allow_unphysical=allow)
    except (ValueError, FileNotFoundError) as exc:
        raise SweepConfigError(f"{where}: sweep.vehicle: {exc}") from None
    kind = sweep.get("model", scenario.kind if scenario else "longitudinal")
    if kind not in MODEL_KINDS:
        raise SweepConfigError(f"{where}: sweep.model = {kind!r} is not one of "
                               f"{', '.join(MODEL_KINDS)}")
    duration = sweep.get("duration_s", scenario.duration_s if scenario else None)
    if duration is None or not duration > 0:
        raise SweepConfigError(f"{where}: sweep.duration_s = {duration!r} must be a number > 0 "
                               "(or come from the scenario)")
    executor = sweep.get("executor", "dask" if "scheduler" in sweep else "processes")
    if executor not in EXECUTORS:
        raise SweepConfigError(f"{where}: sweep.executor = {executor!r} is not one of "
                               f"{', '.join(EXECUTORS)}")
    if "scheduler" in sweep and executor != "dask":
        raise SweepConfigError(f"{where}: sweep.scheduler is used only with executor = "
                               f"'dask' (got executor = {executor!r})")
    if executor == "dask" and "scheduler" not in sweep:
        raise SweepConfigError(f"{where}: executor = 'dask' needs sweep.scheduler, the "
                               "address of a dask.distributed scheduler such as "
                               "'tcp://host:8786'")
    if scenario is not None and scenario.solver.method != "RK45":
        raise SweepConfigError(f"{where}: scenario {scenario.name!r} asks for solver.method "
                               f"= {scenario.solver.method!r}; ensembles integrate with "
                               "RK45 (Dormand-Prince 5(4)) only")
    # the sweep's run: its scenario (or a nameless one) with the sweep's overrides
    base_scenario = scenario or Scenario(name="sweep", vehicle=vehicle.name, source=where)
    dt_s = output.get("dt_s", scenario.output.dt_s if scenario else 1.0)
    run = dataclasses.replace(
        base_scenario, kind=kind, duration_s=duration,
        inputs=data.get("inputs", scenario.inputs if scenario else {}),
        output=dataclasses.replace(base_scenario.output, dt_s=dt_s))
    try:
        problem = run.problem(vehicle)
        solver = run.solver_for(problem, "compiled")
    except ValueError as exc:
        raise SweepConfigError(str(exc) if where in str(exc) else f"{where}: {exc}") from None
    grid_table = data.get("grid", {})
    random_table = data.get("random", {})
    both = sorted(set(grid_table) & set(random_table))
    if both:
        raise SweepConfigError(f"{where}: {', '.join(both)} appear in both [grid] and [random]")
    n = sweep.get("runs")
    if n is not None and n < 1:
        raise SweepConfigError(f"{where}: sweep.runs = {n} must be >= 1")
    if random_table and n is None:
        raise SweepConfigError(f"{where}: [random] needs sweep.runs, the number of samples")
    seed = sweep.get("seed")
    if seed is not None and not 0 <= seed < 2**63:
        # Stored as a 64-bit netCDF attribute so the file says how to redraw its runs.
        raise SweepConfigError(f"{where}: sweep.seed = {shown(seed)} must be a whole number "
                               "from 0 to 2**63 - 1")
    try:
        if grid_table and not random_table and n is not None:
            raise SweepConfigError(f"{where}: sweep.runs applies to [random]; with only "
                                   "[grid] the number of runs is the grid's size")
        points = grid(grid_table)
        if random_table:
            samples = sample(random_table, n, seed, vehicle=vehicle)
        else:
            samples = [{}] * (n or 1) if not grid_table else [{}]
        runs = [dict(g, **s) for g in points for s in samples]
        ds = simulate_many(problem, runs, solver=solver, executor=executor,
                           n_jobs=sweep.get("n_jobs"), client=sweep.get("scheduler"),
                           trajectories=output.get("trajectories", False),
                           allow_unphysical=allow, chunk_size=sweep.get("chunk_size"))
    except SweepConfigError:
        raise
    except ValueError as exc:
        raise SweepConfigError(f"{where}: {exc}") from None
    except EnsembleInterrupted as exc:
        exc.dataset.attrs.update(_config_attrs(path, scenario, seed))
        raise
    ds.attrs.update(_config_attrs(path, scenario, seed))
    return ds


def _config_attrs(path, scenario, seed) -> dict:
    return dict(sweep_config=Path(path).name, scenario=scenario.name if scenario else "none",
                seed="none" if seed is None else int(seed))


def _summary_text(ds, output_path) -> str:
    counts = json.loads(ds.attrs["status_counts_json"])
    lines = [f"sweep {ds.attrs.get('sweep_config', '')}: {ds.sizes['run']} runs of "
             f"{ds.attrs['vehicle']} ({ds.attrs['model']}, {ds.attrs['duration_s']:g} s) on "
             f"executor {ds.attrs['executor']} in {ds.attrs['wall_time_s']:.3g} s",
             "status: " + ", ".join(f"{k} {v}" for k, v in counts.items() if v)]
    for path in filter(None, ds.attrs["varied_parameters"].split(", ")):
        values = ds[parameter_variable(path)].values
        lines.append(f"varied {path}: {np.nanmin(values):.6g} .. {np.nanmax(values):.6g}")
    # the metrics of the runs that ended as asked: a diverged or stopped run's metrics
    # cover only its samples up to the stop
    whole = np.isin(ds["status"].values, ("completed", "event"))
    for name in ("max_surge_speed", "max_depth", "horizontal_distance"):
        values = ds[name].values[whole]
        values = values[np.isfinite(values)]
        if values.size:
            lines.append(f"{name} [{ds[name].attrs['units']}] of the {values.size} completed "
                         f"runs: min {values.min():.6g}, median {np.median(values):.6g}, "
                         f"max {values.max():.6g}")
    failures = [m for m, s in zip(ds["message"].values, ds["status"].values, strict=True)
                if s in ("invalid", "failed")]
    if failures:
        lines.append(f"first of {len(failures)} invalid or failed: {failures[0]}")
    deaths = json.loads(ds.attrs.get("worker_deaths_json", "[]"))
    if deaths:
        lines.append(f"worker processes died {len(deaths)} time(s) ({'; '.join(deaths)}); "
                     "the runs they held were run again")
    lines.append(f"wrote {output_path}")
    return "\n".join(lines)


#: The kinds of file a sweep writes (:func:`hugsim.outputs.result_file`).
ENSEMBLE_FILE = "ensemble netCDF file"
SWEEP_FIGURE = "sweep figure"


def run_sweep_cli(config_path: str | Path, output_path: str | Path, *,
                  figure_format: str | None = "png", dpi: float | None = None,
                  force: bool = False) -> str:
    """Run :func:`sweep_from_config`, write the Dataset to netCDF-4 (h5netcdf) and its
    figure, summarise.

    Parameters
    ----------
    config_path
        The sweep TOML file.
    output_path
        The netCDF file to write (its folder is created). It is checked and locked before
        the runs start; an existing file is replaced only if hugsim wrote it as a sweep's
        file and nobody changed it since (or with ``force``), and the new file appears
        whole or not at all (:func:`hugsim.outputs.result_file`).
    figure_format, dpi
        The figure (:func:`hugsim.plotting.save_sweep_figure`) is written beside the
        netCDF file as ``NAME.<figure_format>`` (png, pdf or svg; None: no figure), at
        ``dpi``; an existing file there is replaced on the same terms.

    Returns
    -------
    str
        A few lines: runs per status, the ranges of the varied parameters and of the
        main metrics, and the file written.
    """
    output_path = Path(output_path)
    figure = None if figure_format is None else output_path.with_suffix(f".{figure_format}")
    try:  # both files are checked before the runs; each appears whole or not at all
        with result_file(output_path, kind=ENSEMBLE_FILE, force=force) as staged, \
                _figure_file(figure, force) as staged_figure:
            ds = sweep_from_config(config_path)
            ds.to_netcdf(staged, engine="h5netcdf")
            if figure is not None:
                from ..plotting import DEFAULT_DPI, save_sweep_figure
                save_sweep_figure(ds, staged_figure, figure_format, dpi or DEFAULT_DPI)
    except EnsembleInterrupted as exc:  # keep what finished, beside the output
        partial = incomplete_path(output_path)
        with result_file(partial, kind=ENSEMBLE_FILE, force=force) as staged:
            exc.dataset.to_netcdf(staged, engine="h5netcdf")
        exc.written = partial
        raise
    text = _summary_text(ds, output_path)
    if figure is not None:
        text += f"\nwrote {figure}"
    return text


def _figure_file(figure: Path | None, force: bool):
    """The staging context of the sweep's figure (none without a figure)."""
    if figure is None:
        return contextlib.nullcontext()
    return result_file(figure, kind=SWEEP_FIGURE, force=force)


def incomplete_path(output_path: Path) -> Path:
    """Where an interrupted sweep writes the runs it finished: ``NAME.incomplete.nc``
    beside ``NAME.nc``, so that a complete earlier result at ``NAME.nc`` is kept."""
    return output_path.with_name(f"{output_path.stem}.incomplete{output_path.suffix}")


__all__ = ["ENSEMBLE_FILE", "SWEEP_FIGURE", "run_sweep_cli", "sweep_from_config"]
