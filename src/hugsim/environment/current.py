"""Currents that vary with depth and time: a table of (time, depth) -> (north, east, down).

The compiled right-hand side interpolates it bilinearly (:mod:`hugsim.core.environment`)
and adds the forces of the current's change along the vehicle's path (``docs/model.md``,
"Currents over depth and time"). :meth:`CurrentTable.at` is the same interpolation in
Python, for checks and plots.
"""

from __future__ import annotations

import csv
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..checks import finite_float, shown
from ..errors import MissingFileError
from .column import finite_array, increasing
from .errors import EnvironmentConfigError

# The strongest ocean currents (the Gulf Stream, tidal races) run at about 2.5-5 m/s.
MAX_CURRENT_MS = 10.0
COMPONENTS = ("north_ms", "east_ms", "down_ms")
_TABLE_KEYS = {"depth_m", "times_s", "file", *COMPONENTS}


def _knots(where: str, name: str, values, what: str) -> np.ndarray:
    """A strictly increasing 1-D array of finite numbers (the water column's checks)."""
    field = f"{where}.{name}"
    return increasing(field, finite_array(field, values), what)


@dataclass(frozen=True)
class CurrentTable:
    """An ocean current over time and depth (NED, m/s).

    ``velocity_ms[i, j]`` is the (north, east, down) current at ``times_s[i]`` [s from the
    start of the run] and ``depth_m[j]`` [m]; linear in time and depth between knots,
    holding its end values beyond them. One time knot: a steady current; one depth knot:
    the same at every depth.
    """

    times_s: np.ndarray
    depth_m: np.ndarray
    velocity_ms: np.ndarray
    source: str = "inline table"

    def __post_init__(self):
        where = "current"
        times = _knots(where, "times_s", np.asarray(self.times_s, dtype=float).ravel(),
                       "times")
        depth = _knots(where, "depth_m", np.asarray(self.depth_m, dtype=float).ravel(),
                       "depths")
        if depth[0] < 0.0:
            raise EnvironmentConfigError(f"current.depth_m[0] = {depth[0]:g} must be >= 0 "
                                         "(depth, positive down)")
        vel = np.array(self.velocity_ms, dtype=float)
        if vel.shape != (times.size, depth.size, 3):
            raise EnvironmentConfigError(
                f"current: velocity_ms has shape {vel.shape}; {times.size} times x "
                f"{depth.size} depths x 3 components needs {(times.size, depth.size, 3)}")
        if not np.all(np.isfinite(vel)):
            raise EnvironmentConfigError("current: every current value must be finite")
        fastest = float(np.max(np.abs(vel)))
        if fastest > MAX_CURRENT_MS:
            raise EnvironmentConfigError(
                f"current: a component of {fastest:g} m/s is beyond any ocean current (at "
                f"most {MAX_CURRENT_MS:g} m/s); currents are in m/s")
        for name, arr in (("times_s", times), ("depth_m", depth), ("velocity_ms", vel)):
            arr.flags.writeable = False
            object.__setattr__(self, name, arr)

    @classmethod
    def steady(cls, depth_m, north_ms, east_ms=None, down_ms=None) -> CurrentTable:
        """A current that varies with depth only."""
        depth = np.asarray(depth_m, dtype=float)
        comps = [np.broadcast_to(np.asarray(0.0 if c is None else c, dtype=float), depth.shape)
                 for c in (north_ms, east_ms, down_ms)]
        return cls(np.zeros(1), depth, np.stack(comps, axis=-1)[None, :, :])

    @classmethod
    def from_table(cls, table: Mapping, where: str = "current",
                   base_dir: Path | None = None) -> CurrentTable:
        """A current from a TOML table: ``depth_m``, optional ``times_s``, and
        ``north_ms``/``east_ms``/``down_ms`` (each a list over depth, or a list over time
        of lists over depth; a missing component is zero); or ``file``, a CSV file with
        columns ``depth_m``, ``north_ms``, ``east_ms`` and optional ``down_ms`` and
        ``time_s``, one row per (time, depth) of a full grid."""
        if not isinstance(table, Mapping):
            raise EnvironmentConfigError(f"{where} = {shown(table)} must be a table")
        unknown = sorted(set(table) - _TABLE_KEYS)
        if unknown:
            raise EnvironmentConfigError(f"{where}: unknown field(s) {', '.join(unknown)} "
                                         f"(allowed: {', '.join(sorted(_TABLE_KEYS))})")
        if "file" in table:
            if set(table) != {"file"}:
                raise EnvironmentConfigError(f"{where}: file = ... takes no other fields")
            return cls._from_csv(table["file"], where, base_dir)
        if "depth_m" not in table or not any(c in table for c in COMPONENTS):
            raise EnvironmentConfigError(f"{where}: needs depth_m and at least one of "
                                         f"{', '.join(COMPONENTS)}, or file")
        depth = _knots(where, "depth_m", table["depth_m"], "depths")
        times = _knots(where, "times_s", table["times_s"], "times") if "times_s" in table \
            else np.zeros(1)
        vel = np.zeros((times.size, depth.size, 3))
        for c, name in enumerate(COMPONENTS):
            if name in table:
                vel[:, :, c] = _grid(where, name, table[name], times.size, "times_s" in table,
                                     depth.size)
        return cls(times, depth, vel, source="inline table")

    @classmethod
    def _from_csv(cls, file, where: str, base_dir: Path | None) -> CurrentTable:
        if not isinstance(file, str):
            raise EnvironmentConfigError(f"{where}.file = {shown(file)} must be a string")
        path = Path(file) if base_dir is None else Path(base_dir) / file
        if not path.is_file():
            raise MissingFileError(f"{where}.file: {path} does not exist")
        try:
            with open(path, newline="", encoding="utf-8") as fh:
                rows = list(csv.DictReader(fh))
        except (OSError, UnicodeDecodeError, csv.Error) as exc:
            raise EnvironmentConfigError(f"{path}: cannot be read as CSV: {exc}") from None
        columns = list(rows[0]) if rows else []
        missing = [c for c in ("depth_m", "north_ms", "east_ms") if c not in columns]
        if missing:
            raise EnvironmentConfigError(f"{path}: missing column(s) {', '.join(missing)} "
                                         f"(found: {', '.join(columns) or 'none'})")

        def column(name):
            out = []
            for k, row in enumerate(rows):
                try:
                    out.append(float(row[name]))
                except (TypeError, ValueError):
                    raise EnvironmentConfigError(f"{path}: row {k + 2}, column {name}: "
                                                 f"{shown(row[name])} is not a number") from None
            return np.array(out)

        depth_all = column("depth_m")
        time_all = column("time_s") if "time_s" in columns else np.zeros(len(rows))
        times, depth = np.unique(time_all), np.unique(depth_all)
        if times.size * depth.size != len(rows):
            raise EnvironmentConfigError(
                f"{path}: {len(rows)} rows do not form a full grid of {times.size} times x "
                f"{depth.size} depths (one row per time and depth)")
        i, j = np.searchsorted(times, time_all), np.searchsorted(depth, depth_all)
        vel = np.full((times.size, depth.size, 3), np.nan)
        for c, name in enumerate(COMPONENTS):
            vel[i, j, c] = column(name) if name in columns else 0.0
        if np.isnan(vel).any():
            raise EnvironmentConfigError(f"{path}: a (time, depth) appears twice")
        return cls(times, depth, vel, source=str(path))

    def at(self, t_s, depth_m) -> np.ndarray:
        """The current (north, east, down) [m/s] at time t and depth z (scalars)."""
        z = min(max(float(depth_m), self.depth_m[0]), self.depth_m[-1])
        t = min(max(float(t_s), self.times_s[0]), self.times_s[-1])
        by_depth = np.array([[np.interp(z, self.depth_m, self.velocity_ms[i, :, c])
                              for c in range(3)] for i in range(self.times_s.size)])
        return np.array([np.interp(t, self.times_s, by_depth[:, c]) for c in range(3)])

    @property
    def east_free(self) -> bool:
        """Whether the current has no east component (the longitudinal model's plane)."""
        return not np.any(self.velocity_ms[:, :, 1])


def _grid(where: str, name: str, values, n_times: int, timed: bool, n_depth: int):
    """A component as (n_times, n_depth): a list over depth, or with times_s a list over
    time of lists over depth."""
    rows = values if timed else [values]
    if not isinstance(rows, list) or len(rows) != n_times:
        raise EnvironmentConfigError(
            f"{where}.{name} = {shown(values)} must be a list of {n_times} lists (one per "
            "time in times_s) of one value per depth" if timed else
            f"{where}.{name} = {shown(values)} must be a list of one value per depth")
    out = np.empty((n_times, n_depth))
    for i, row in enumerate(rows):
        label = f"{where}.{name}[{i}]" if timed else f"{where}.{name}"
        if not isinstance(row, list) or len(row) != n_depth:
            per_time = " (with times_s: one such list per time)" if timed else ""
            raise EnvironmentConfigError(f"{label} = {shown(row)} must be a list of one "
                                         f"value per depth in depth_m ({n_depth}){per_time}")
        for j, v in enumerate(row):
            f = finite_float(v)
            if f is None:
                raise EnvironmentConfigError(f"{label}[{j}] = {shown(v)} must be a finite "
                                             "number")
            out[i, j] = f
    return out


__all__ = ["COMPONENTS", "MAX_CURRENT_MS", "CurrentTable"]
