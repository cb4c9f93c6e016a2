"""Calibration: fit bounded vehicle parameters so that runs match targets.

Targets are scalar metrics of a scenario run (:data:`METRICS`: the maximum surge speed,
the surge speed at a time, the time to reach a speed, a state at a time, the mean of a
state over a window, the oscillation period of a state) or a measured time series (a CSV
of ``t`` and states; weighted least squares on the trajectory). Each residual is
(simulated - target) / sigma, so the fit is weighted least squares; the free parameters
are vehicle-parameter paths (as in :mod:`hugsim.ensemble`) with physical bounds.

``scipy.optimize.least_squares`` (trust-region reflective, bounded) solves it; for
multi-modal problems ``method = "differential_evolution"`` searches globally first and
least squares polishes. The report gives the fitted values, the residuals, standard
errors and correlations from the Jacobian (covariance (J^T J)^-1 of the sigma-weighted
residuals) and the parameters at a bound; :meth:`CalibrationResult.write_preset` writes a
vehicle file with a provenance header.
"""

from __future__ import annotations

import csv
import dataclasses
import datetime as _dt
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.optimize import differential_evolution, least_squares

from ._version import __version__
from .checks import shown, typed
from .ensemble import nominal_value, resolve_path, vary_vehicle
from .errors import UserError, failure_text
from .files import builtin_names, read_toml, resolve_builtin
from .model import STATE_NAMES_6DOF
from .outputs import result_file, write_file
from .params import Vehicle, load_vehicle, validate_vehicle
from .params.write import vehicle_to_toml
from .scenario import Scenario, load_scenario, run_scenario

METHODS = ("least_squares", "differential_evolution")
DIVERGED_PENALTY = 1e3  # residual of a target whose run diverges

_CALIBRATION_DIR = "data/calibration"


class CalibrationError(UserError):
    """A calibration set-up that cannot be used; the message names the field."""


@dataclass(frozen=True)
class FreeParameter:
    """A vehicle parameter to fit, by path (e.g. ``"rigid_body.cg_m[2]"``), with bounds."""

    path: str
    lower: float
    upper: float
    initial: float | None = None
    reason: str = ""


def _state(result, name):
    if name not in STATE_NAMES_6DOF:
        raise CalibrationError(f"unknown state {name!r} (states: {', '.join(STATE_NAMES_6DOF)})")
    return result.state(name)


def _at(result, name, t):
    return float(np.interp(t, result.t, _state(result, name)))


def _time_to_speed(result, speed):
    u = result.state("u")
    above = np.flatnonzero(u >= speed)
    if above.size == 0:
        return float(result.t[-1]) * 10  # never: far away, so the fit moves toward it
    k = above[0]
    if k == 0:
        return 0.0
    return float(np.interp(speed, [u[k - 1], u[k]], [result.t[k - 1], result.t[k]]))


def _window(result, name, t0, t1):
    mask = (result.t >= t0) & (result.t <= t1)
    if not mask.any():
        raise CalibrationError(f"window [{t0}, {t1}] s has no output sample")
    return result.t[mask], _state(result, name)[mask]


def _period(result, name, t0, t1):
    t, x = _window(result, name, t0, t1)
    # a vertical loop turns the pitch through 2 pi: its period is that of sin(theta)
    looping = name in ("theta", "phi", "psi") and np.ptp(x) > 2 * math.pi
    x = np.sin(x) if looping else x - x.mean()
    up = np.flatnonzero((x[:-1] < 0) & (x[1:] >= 0))
    if up.size < 2:
        return float(t1 - t0) * 10  # no oscillation in the window
    crossings = t[up] - x[up] * (t[up + 1] - t[up]) / (x[up + 1] - x[up])
    return float(np.mean(np.diff(crossings)))


# metric -> (function of (result, options) -> value in SI units, required options)
METRICS = {
    "max_surge_speed": (lambda r, o: float(np.max(r.state("u"))), ()),
    "surge_speed_at": (lambda r, o: _at(r, "u", o["time_s"]), ("time_s",)),
    "time_to_speed": (lambda r, o: _time_to_speed(r, o["speed_ms"]), ("speed_ms",)),
    "state_at": (lambda r, o: _at(r, o["state"], o["time_s"]), ("state", "time_s")),
    "mean_state": (lambda r, o: float(np.mean(_window(r, o["state"], *o["window_s"])[1])),
                   ("state", "window_s")),
    "oscillation_period": (lambda r, o: _period(r, o["state"], *o["window_s"]),
                           ("state", "window_s")),
}


@dataclass
class Target:
    """One target: a metric of a scenario run, or a time series (``series`` = CSV path)."""

    scenario: Scenario
    metric: str | None = None
    value: float = 0.0
    sigma: float = 1.0
    options: dict = field(default_factory=dict)
    series: dict | None = None  # {"t": array, "states": {name: (values, sigma)}}
    claim: str = ""

    def __post_init__(self):
        """Check the target when it is made: unknown metric, options or state, sigma."""
        if self.series is not None:
            for name, (_, s) in self.series["states"].items():
                if not s > 0:
                    raise CalibrationError(f"target {self.label}: sigma of {name} = {s} "
                                           "must be > 0")
            ts = self.series["t"]
            if ts.min() < 0 or ts.max() > self.scenario.duration_s:
                raise CalibrationError(f"target {self.label}: the series spans {ts.min():g} "
                                       f".. {ts.max():g} s, beyond the run's 0 .. "
                                       f"{self.scenario.duration_s:g} s")
            return
        if self.metric not in METRICS:
            raise CalibrationError(f"target {self.label}: unknown metric {self.metric!r} "
                                   f"(metrics: {', '.join(METRICS)})")
        needed = METRICS[self.metric][1]
        missing = [k for k in needed if k not in self.options]
        extra = sorted(set(self.options) - set(needed))
        if missing:
            raise CalibrationError(f"target {self.label}: metric {self.metric} needs "
                                   f"{', '.join(missing)}")
        if extra:
            raise CalibrationError(f"target {self.label}: metric {self.metric} takes "
                                   f"{', '.join(needed) or 'no options'}, not "
                                   f"{', '.join(extra)}")
        state = self.options.get("state")
        if state is not None and state not in STATE_NAMES_6DOF:
            raise CalibrationError(f"target {self.label}: unknown state {state!r} (states: "
                                   f"{', '.join(STATE_NAMES_6DOF)})")
        if not self.sigma > 0:
            raise CalibrationError(f"target {self.label}: sigma = {self.sigma} must be > 0")

    @property
    def label(self) -> str:
        what = self.metric or "time series"
        extra = ", ".join(f"{k}={v}" for k, v in self.options.items())
        return f"{self.scenario.name}: {what}" + (f" ({extra})" if extra else "")

    def residuals(self, result) -> np.ndarray:
        if self.series is not None:
            out = []
            for name, (values, sigma) in self.series["states"].items():
                sim = np.interp(self.series["t"], result.t, _state(result, name))
                out.append((sim - values) / sigma)
            return np.concatenate(out)
        return np.array([(self.simulated(result) - self.value) / self.sigma])

    def simulated(self, result) -> float:
        return METRICS[self.metric][0](result, self.options)


def _scenario_run(vehicle: Vehicle, scenario: Scenario, rtol: float, atol: float):
    """The scenario as ``hugsim run`` runs it (its events, method and guard), with the
    calibration's tolerances."""
    solver = dataclasses.replace(scenario.solver, rtol=rtol, atol=atol)
    return run_scenario(dataclasses.replace(scenario, solver=solver), vehicle=vehicle)


@dataclass
class CalibrationResult:
    """The fit: values, residuals, standard errors, correlations, bounds hit."""

    name: str
    base: Vehicle
    free: list[FreeParameter]
    targets: list[Target]
    values: np.ndarray
    initial: np.ndarray
    residuals: np.ndarray
    jacobian: np.ndarray
    success: bool
    message: str
    n_runs: int
    method: str
    config_path: str = ""
    description: str = ""
    rtol: float = 1e-9
    atol: float = 1e-12
    # evaluations that could not be run (an invalid vehicle within the bounds, an error),
    # each "{values}: reason"; the fit saw DIVERGED_PENALTY residuals there
    failures: list[str] = field(default_factory=list)

    @property
    def names(self) -> list[str]:
        return [p.path for p in self.free]

    @property
    def cost(self) -> float:
        """Sum of squared sigma-weighted residuals (chi^2)."""
        return float(np.sum(self.residuals**2))

    def covariance(self) -> np.ndarray:
        """(J^T J)^-1 of the sigma-weighted residuals; inf where J is rank-deficient."""
        jtj = self.jacobian.T @ self.jacobian
        try:
            return np.linalg.inv(jtj) if np.linalg.matrix_rank(jtj) == jtj.shape[0] else \
                np.full_like(jtj, np.inf)
        except np.linalg.LinAlgError:
            return np.full_like(jtj, np.inf)

    @property
    def standard_errors(self) -> np.ndarray:
        return np.sqrt(np.abs(np.diag(self.covariance())))

    def correlation(self) -> np.ndarray:
        cov = self.covariance()
        s = np.sqrt(np.abs(np.diag(cov)))
        with np.errstate(invalid="ignore", divide="ignore"):
            return cov / np.outer(s, s)

    @property
    def active_bounds(self) -> list[str]:
        """Free parameters that ended at (within 1e-6 of the range of) a bound."""
        out = []
        for p, v in zip(self.free, self.values, strict=True):
            tol = 1e-6 * (p.upper - p.lower)
            if v - p.lower <= tol or p.upper - v <= tol:
                out.append(p.path)
        return out

    def vehicle(self) -> Vehicle:
        changes = dict(zip(self.names, self.values.tolist(), strict=True))
        return dataclasses.replace(vary_vehicle(self.base, changes), name=self.name,
                                   description=self.description or self.base.description)

    def target_table(self) -> list[tuple[str, float, float, float]]:
        """(label, target, simulated, weighted residual) per metric target."""
        vehicle = self.vehicle()
        rows, runs = [], {}
        for t in self.targets:
            key = id(t.scenario)
            if key not in runs:
                runs[key] = _scenario_run(vehicle, t.scenario, self.rtol, self.atol)
            res = t.residuals(runs[key])
            sim = t.simulated(runs[key]) if t.metric else float("nan")
            rows.append((t.label, t.value if t.metric else float("nan"), sim,
                         float(np.sqrt(np.mean(res**2)))))
        return rows

    def report(self) -> str:
        lines = [f"calibration {self.name!r} of {self.base.name!r} ({self.method}): "
                 f"{'converged' if self.success else 'NOT converged'} ({self.message}); "
                 f"{self.n_runs} runs; chi^2 = {self.cost:.6g}"]
        se, corr = self.standard_errors, self.correlation()
        lines.append("  free parameter                 initial        fitted     std error"
                     "        bounds")
        for i, p in enumerate(self.free):
            flag = "  AT BOUND" if p.path in self.active_bounds else ""
            lines.append(f"  {p.path:<28} {self.initial[i]:>11.6g} {self.values[i]:>13.7g} "
                         f"{se[i]:>13.4g}   [{p.lower:g}, {p.upper:g}]{flag}")
        if len(self.free) > 1:
            lines.append("  correlation: " + "; ".join(
                f"{self.names[i]}~{self.names[j]} {corr[i, j]:+.3f}"
                for i in range(len(self.free)) for j in range(i + 1, len(self.free))))
        lines.append("  target                                             target"
                     "     simulated  residual/sigma")
        for label, target, sim, r in self.target_table():
            lines.append(f"  {label:<48} {target:>10.6g} {sim:>13.6g} {r:>15.4g}")
        if self.failures:
            lines.append(f"  {len(self.failures)} evaluation(s) could not be run and were "
                         f"penalised; the first: {self.failures[0]}")
        return "\n".join(lines)

    def write_preset(self, path: str | Path, *, force: bool = False) -> Path:
        """Write the calibrated vehicle with a provenance header (targets, free
        parameters, residuals, date, hugsim version) and a ``[provenance]`` table.

        An existing file at ``path`` is replaced only if ``hugsim calibrate`` wrote it and
        nobody changed it since (or with ``force``); the file appears whole or not at all
        (:func:`hugsim.outputs.result_file`).
        """
        return write_file(path, self.preset_text(path), kind=CALIBRATED_PRESET, force=force)

    def preset_text(self, path: str | Path) -> str:
        """The text of the calibrated vehicle file that :meth:`write_preset` writes at
        ``path`` (named in its "Regenerate" line)."""
        vehicle = self.vehicle()
        findings = validate_vehicle(vehicle)
        if findings:
            raise CalibrationError("the calibrated vehicle breaks physical rules: "
                                   + "; ".join(str(f) for f in findings))
        se = self.standard_errors
        header = [
            f"{self.name}: {self.base.name} calibrated by hugsim {__version__} "
            f"({self.method}) on {_dt.date.today().isoformat()}.",
            f"Regenerate: hugsim calibrate {self.config_path or 'CONFIG'} -o {path}",
            f"chi^2 = {self.cost:.6g} over {self.residuals.size} weighted residuals; "
            f"{'converged' if self.success else 'NOT converged'}.",
            "Free parameters (CALIBRATED: fitted value +- standard error, bounds, reason):",
        ]
        notes = {}
        for p, v, s in zip(self.free, self.values, se, strict=True):
            header.append(f"  {p.path} = {v:.7g} +- {s:.3g} in [{p.lower:g}, {p.upper:g}]: "
                          f"{p.reason}")
            before = nominal_value(self.base, p.path)
            notes[_note_key(p.path)] = ("CALIBRATED" + (f" from {before:.6g}" if before is not None
                                                       else "") + " (see header)")
        header.append("Targets (target, simulated):")
        for (label, target, sim, r), t in zip(self.target_table(), self.targets, strict=True):
            values = f"{target:.6g} -> {sim:.6g}" if t.metric else \
                f"{len(t.series['t'])} samples, rms residual/sigma {r:.4g}"
            header.append(f"  {label}: {values}" + (f"  [{t.claim}]" if t.claim else ""))
        header.append(f"Every other value is {self.base.name}'s (see its file for the "
                      "departures from the paper).")
        provenance = {"written_by": PROVENANCE_WRITER, "hugsim_version": __version__,
                      "date": _dt.date.today().isoformat(), "base_vehicle": self.base.name}
        return vehicle_to_toml(vehicle, header="\n".join(header), notes=notes,
                               provenance=provenance)


PROVENANCE_WRITER = "hugsim calibrate"
CALIBRATED_PRESET = "calibrated vehicle file"
_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]{0,99}")


def check_preset_name(name, where: str) -> str:
    """A calibrated vehicle's name, which is also its default file name
    (``results/NAME.toml``): a plain name, never a path."""
    if not (isinstance(name, str) and _NAME.fullmatch(name) and ".." not in name):
        raise CalibrationError(
            f"{where} = {name!r} is not a plain name: it names the output file "
            "results/NAME.toml, so it must be 1 to 100 letters, digits, '.', '_' or '-', "
            "start with a letter or digit and hold no '/' or '..' (to write elsewhere, "
            "give -o PATH)")
    return name


def _note_key(path: str) -> str:
    """The vehicle-file line (section.key) that holds a parameter path."""
    p = resolve_path(path)
    return f"{p.section}.{p.field}"


def calibrate(base: Vehicle, free: Sequence[FreeParameter], targets: Sequence[Target], *,
              method: str = "least_squares", seed: int = 0, rtol: float = 1e-9,
              atol: float = 1e-12, name: str = "calibrated", description: str = "",
              max_nfev: int = 200) -> CalibrationResult:
    """Fit the free parameters to the targets (see the module docstring)."""
    if method not in METHODS:
        raise CalibrationError(f"method = {method!r} is not one of {', '.join(METHODS)}")
    if not free:
        raise CalibrationError("no free parameters")
    if not targets:
        raise CalibrationError("no targets")
    lo, hi, x0 = [], [], []
    for p in free:
        resolve_path(p.path, base)  # raises naming an unknown path
        if not (math.isfinite(p.lower) and math.isfinite(p.upper) and p.lower < p.upper):
            raise CalibrationError(f"free parameter {p.path}: bounds [{p.lower}, {p.upper}] "
                                   "must be finite with lower < upper")
        start = nominal_value(base, p.path) if p.initial is None else p.initial
        if start is None:
            raise CalibrationError(f"free parameter {p.path} is not set in {base.name!r}: give "
                                   "its initial value")
        if not p.lower <= start <= p.upper:
            raise CalibrationError(f"free parameter {p.path}: initial value {start} is outside "
                                   f"its bounds [{p.lower}, {p.upper}]")
        lo.append(p.lower), hi.append(p.upper), x0.append(start)
    lo, hi, x0 = np.array(lo), np.array(hi), np.array(x0)
    counter = [0]

    failures = []
    sections = {p.path.split(".")[0] for p in free}
    known = {f.field for f in validate_vehicle(base)}  # a knowingly inconsistent base

    def residuals(x):
        changes = dict(zip([p.path for p in free], x.tolist(), strict=True))
        runs, out = {}, []
        try:
            vehicle = vary_vehicle(base, changes)
            new = [str(f) for f in validate_vehicle(vehicle, sections=sections)
                   if f.field not in known]
            if new:  # an unphysical vehicle within the bounds: not a fit
                raise UserError("invalid: " + "; ".join(new))
        except Exception as exc:  # noqa: BLE001 - one evaluation must not end the fit
            failures.append(f"{changes}: {failure_text(exc)}")
            vehicle = None
        for t in targets:
            key = id(t.scenario)
            if key not in runs and vehicle is not None:
                counter[0] += 1
                try:
                    runs[key] = _scenario_run(vehicle, t.scenario, rtol, atol)
                except Exception as exc:  # noqa: BLE001 - an invalid vehicle, a failed run
                    failures.append(f"{changes}: {failure_text(exc)}")
                    runs[key] = None
            r = runs.get(key)
            if r is not None and r.ok:
                out.append(t.residuals(r))
            else:  # a large constant residual of the target's size: steer the fit away
                size = 1 if t.series is None else \
                    len(t.series["t"]) * len(t.series["states"])
                out.append(np.full(size, DIVERGED_PENALTY))
        return np.concatenate(out)

    scale = hi - lo
    start = x0
    if method == "differential_evolution":
        de = differential_evolution(lambda x: float(np.sum(residuals(x) ** 2)),
                                    list(zip(lo, hi, strict=True)), seed=seed, polish=False,
                                    maxiter=30, popsize=8, tol=1e-8)
        start = de.x
    sol = least_squares(residuals, start, bounds=(lo, hi), x_scale=scale, diff_step=1e-6,
                        xtol=1e-12, ftol=1e-12, gtol=1e-12, max_nfev=max_nfev)
    return CalibrationResult(name, base, list(free), list(targets), sol.x, np.array(x0),
                             sol.fun, sol.jac, bool(sol.success), sol.message, counter[0],
                             method, description=description, rtol=rtol, atol=atol,
                             failures=failures)


def _check(where: str, key: str, value, kind: str):
    return typed(where, key, value, kind, CalibrationError)


_HEAD_KEYS = {"name": "str", "description": "str", "vehicle": "str", "method": "str",
              "seed": "int", "rtol": "num", "atol": "num", "max_nfev": "int"}


def load_config(path: str | Path):
    """(base vehicle, free parameters, targets, options) from a calibration TOML file or
    the name of a built-in one (:func:`calibration_names`)."""
    path = resolve_builtin(path, _CALIBRATION_DIR, "calibration", CalibrationError)
    data = read_toml(path, CalibrationError)
    for key in data:
        if key not in ("calibration", "free", "target"):
            raise CalibrationError(f"{path}: unknown section [{key}] (allowed: calibration, "
                                   "free, target)")
    head = _check(str(path), "[calibration]", data.get("calibration", {}), "table")
    for key, value in head.items():
        if key not in _HEAD_KEYS:
            raise CalibrationError(f"{path}: unknown field calibration.{key} (allowed: "
                                   f"{', '.join(sorted(_HEAD_KEYS))})")
        _check(str(path), f"calibration.{key}", value, _HEAD_KEYS[key])
    for key in ("rtol", "atol", "max_nfev"):
        if key in head and not head[key] > 0:
            raise CalibrationError(f"{path}: calibration.{key} = {head[key]} must be > 0")
    base = load_vehicle(_beside(head.get("vehicle", "hug-consistent"), path))
    free = []
    for fpath, spec in _check(str(path), "[free]", data.get("free", {}), "table").items():
        where = f"{path}: free.{fpath!r}"
        _check(str(path), f"free.{fpath!r}", spec, "table")
        unknown = set(spec) - {"lower", "upper", "initial", "reason"}
        if unknown or "lower" not in spec or "upper" not in spec:
            raise CalibrationError(f"{where} needs lower and upper (and may have initial, "
                                   f"reason); got {sorted(spec)}")
        values = {k: _check(where, k, spec[k], "str" if k == "reason" else "num")
                  for k in spec}
        free.append(FreeParameter(fpath, values["lower"], values["upper"],
                                  values.get("initial"), values.get("reason", "")))
    target_list = data.get("target", [])
    if not isinstance(target_list, list) or not all(isinstance(t, dict) for t in target_list):
        raise CalibrationError(f"{path}: target must be [[target]] tables, got "
                               f"{shown(target_list)}")
    scenarios: dict[str, Scenario] = {}
    targets = []
    for i, spec in enumerate(target_list):
        where = f"{path}: target {i + 1}"
        spec = dict(spec)
        if "scenario" not in spec:
            raise CalibrationError(f"{where}: needs scenario, the scenario file or preset "
                                   "it is measured on")
        name = _check(where, "scenario", spec.pop("scenario"), "str")
        scenario = scenarios.setdefault(name, load_scenario(_beside(name, path)))
        claim = _check(where, "claim", spec.pop("claim", ""), "str")
        if "series" in spec:
            series = _check(where, "series", spec["series"], "str")
            targets.append(Target(scenario, series=_read_series(_beside(series, path), spec,
                                                                where), claim=claim))
            continue
        metric = spec.pop("metric", None)
        deg = "value_deg" in spec
        value = spec.pop("value_deg" if deg else "value", None)
        sigma = spec.pop("sigma_deg" if "sigma_deg" in spec else "sigma", None)
        if metric is None or value is None or sigma is None:
            raise CalibrationError(f"{where}: needs metric, value (or value_deg) and sigma")
        _check(where, "metric", metric, "str")
        value = _check(where, "value", value, "num")
        sigma = _check(where, "sigma", sigma, "num")
        if not sigma > 0:
            raise CalibrationError(f"{where}: sigma = {sigma} must be > 0")
        if deg:
            value, sigma = math.radians(value), math.radians(sigma)
        for key, option in spec.items():  # the metric's options: a state, a window, numbers
            if key == "window_s":
                if not (isinstance(option, list) and len(option) == 2):
                    raise CalibrationError(f"{where}: window_s = {shown(option)} must be "
                                           "[start, end] in s")
                spec[key] = [_check(where, "window_s", t, "num") for t in option]
            else:
                _check(where, key, option, "str" if key == "state" else "num")
        targets.append(Target(scenario, metric, value, sigma, spec, claim=claim))
    options = {k: head[k] for k in ("method", "seed", "rtol", "atol", "max_nfev") if k in head}
    if "name" in head:
        options["name"] = check_preset_name(head["name"], f"{path}: calibration.name")
    else:
        options["name"] = check_preset_name(
            f"{base.name}-calibrated", f"{path}: the default calibration.name (the base "
            f"vehicle's name {base.name!r} + '-calibrated'); set calibration.name")
    options["description"] = head.get("description", "")
    return base, free, targets, options


def _beside(name: str, config: Path) -> str:
    candidate = config.parent / name
    return str(candidate) if name.endswith((".toml", ".csv")) and candidate.exists() else name


def _read_series(path: str, spec: Mapping, where: str) -> dict:
    states = spec.get("states")
    sigma = spec.get("sigma")
    if not states or sigma is None:
        raise CalibrationError(f"{where}: a series target needs states = [...] and sigma")
    if not isinstance(states, list) or not all(isinstance(n, str) for n in states):
        raise CalibrationError(f"{where}: states = {shown(states)} must be a list of names")
    if isinstance(sigma, Mapping):
        for name, s in sigma.items():
            _check(where, f"sigma.{name}", s, "num")
    else:
        _check(where, "sigma", sigma, "num")
    try:
        with open(path, newline="") as fh:
            rows = list(csv.DictReader(fh))
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise CalibrationError(f"{where}: cannot read the series {path}: {exc}") from None
    if not rows:
        raise CalibrationError(f"{where}: {path} has no rows")
    time_key = "t" if "t" in rows[0] else "time [s]"
    try:
        t = np.array([float(r[time_key]) for r in rows])
    except (KeyError, TypeError, ValueError) as exc:
        raise CalibrationError(f"{where}: {path}: no time column 't' or 'time [s]' with a "
                               f"number in every row ({exc})") from None
    out = {}
    for name in states:
        if name not in STATE_NAMES_6DOF:
            raise CalibrationError(f"{where}: unknown state {name!r} (states: "
                                   f"{', '.join(STATE_NAMES_6DOF)})")
        column = next((k for k in rows[0] if k == name or k.startswith(f"{name} [")), None)
        if column is None:
            raise CalibrationError(f"{where}: {path} has no column for state {name!r}")
        s = sigma.get(name) if isinstance(sigma, Mapping) else sigma
        if s is None:
            raise CalibrationError(f"{where}: sigma has no value for state {name!r}")
        try:
            values = np.array([float(r[column]) for r in rows])
        except (TypeError, ValueError) as exc:
            raise CalibrationError(f"{where}: {path}: column {column!r}: {exc}") from None
        out[name] = (values, float(s))
    return {"t": t, "states": out}


def calibration_names() -> list[str]:
    """Names of the built-in calibration files (the presets' provenance)."""
    return builtin_names(_CALIBRATION_DIR)


def calibrate_from_config(path: str | Path) -> CalibrationResult:
    """Run the calibration that a TOML file describes (see docs/reproduction.md)."""
    base, free, targets, options = load_config(path)
    result = calibrate(base, free, targets, **options)
    result.config_path = str(path)
    return result


def calibrate_to_file(path: str | Path, output: str | Path | None = None, *,
                      force: bool = False) -> tuple[CalibrationResult, Path]:
    """Run the calibration of a TOML file and write the calibrated vehicle file.

    ``output`` defaults to ``results/NAME.toml`` (NAME: the config's calibration.name). The
    destination is checked and locked before the fit starts: an existing file is replaced
    only if ``hugsim calibrate`` wrote it and nobody changed it since (or with ``force``),
    and it appears whole or not at all (:func:`hugsim.outputs.result_file`).
    """
    base, free, targets, options = load_config(path)
    output = Path(output) if output is not None else Path("results") / f"{options['name']}.toml"
    with result_file(output, kind=CALIBRATED_PRESET, force=force) as staged:
        result = calibrate(base, free, targets, **options)
        result.config_path = str(path)
        staged.write_text(result.preset_text(output))
    return result, output
