"""The sea a run happens in: a water column (TEOS-10 through gsw), currents over depth and
time, and the place and time the run starts.

* :class:`WaterColumn`: in-situ density, temperature and sea pressure over depth, from
  temperature and salinity profiles (gsw), a density profile, or a uniform value.
* :class:`CurrentTable`: the current (north, east, down) over time and depth.
* :class:`Environment`: the two together, as a :class:`~hugsim.GliderModel` takes them
  (``GliderModel(vehicle, environment=...)``); packed once into the kernels' tables.
* :class:`Place`: the start time (UTC) and position that place a run's NED track and
  clock on the Earth (absolute time, latitude and longitude in the results).
* :func:`load_environment`: an environment file, a built-in name or an ``[environment]``
  table of a scenario or mission.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..checks import shown
from ..core.environment import pack_water
from ..files import builtin_names, read_toml, resolve_builtin
from .column import WaterColumn
from .current import MAX_CURRENT_MS, CurrentTable
from .errors import EnvironmentConfigError
from .place import Place

ENVIRONMENT_KEYS = ("name", "description", "water", "current")


@dataclass(frozen=True)
class Environment:
    """A water column and a current table; either may be None (the vehicle's uniform
    water, the model's constant current)."""

    water: WaterColumn | None = None
    current: CurrentTable | None = None
    name: str = ""
    description: str = ""

    def pack(self) -> np.ndarray:
        """The kernels' packed water (:func:`hugsim.core.environment.pack_water`), packed
        once per environment: every model in it shares the array (an ensemble makes a
        model per run), and nothing writes it."""
        packed = self.__dict__.get("_packed")
        if packed is None:
            w, c = self.water, self.current
            column = (w.depth_m, w.density_kgm3, w.temperature_C, w.pressure_Pa) if w else \
                ((),) * 4
            table = (c.times_s, c.depth_m, c.velocity_ms) if c else ((), (), None)
            packed = pack_water(*column, *table)
            object.__setattr__(self, "_packed", packed)  # a cache, not a field
        return packed

    def summary(self) -> str:
        """One line for result files: the environment's name, or what it holds."""
        if self.name:
            return self.name
        parts = [f"water: {self.water.source}" if self.water else "water: the vehicle's",
                 f"current: {self.current.source}" if self.current else "current: constant"]
        return "; ".join(parts)


UNIFORM = Environment()


def load_environment(spec, where: str = "environment", base_dir: Path | None = None
                     ) -> Environment:
    """An environment from a table (``water`` and ``current`` sub-tables), a file path or
    the name of a built-in environment (:func:`builtin_environments`)."""
    if isinstance(spec, Environment):
        return spec
    if isinstance(spec, str | Path):
        path = resolve_builtin(spec if base_dir is None or Path(spec).is_absolute()
                               or not (Path(base_dir) / spec).exists()
                               else Path(base_dir) / spec,
                               "data/environments", "environment", EnvironmentConfigError)
        data = read_toml(path, EnvironmentConfigError)
        return _from_table(data, str(path), path.parent)
    if not isinstance(spec, Mapping):
        raise EnvironmentConfigError(f"{where} = {shown(spec)} must be a table, a file or "
                                     f"a built-in name ({', '.join(builtin_environments())})")
    return _from_table(spec, where, base_dir)


def _from_table(data: Mapping, where: str, base_dir: Path | None) -> Environment:
    unknown = sorted(set(data) - set(ENVIRONMENT_KEYS))
    if unknown:
        raise EnvironmentConfigError(f"{where}: unknown field(s) {', '.join(unknown)} "
                                     f"(allowed: {', '.join(ENVIRONMENT_KEYS)})")
    for key in ("name", "description"):
        if not isinstance(data.get(key, ""), str):
            raise EnvironmentConfigError(f"{where}: {key} = {shown(data[key])} must be a "
                                         "string")
    water = WaterColumn.from_table(data["water"], f"{where}: water", base_dir) \
        if "water" in data else None
    current = CurrentTable.from_table(data["current"], f"{where}: current", base_dir) \
        if "current" in data else None
    return Environment(water, current, data.get("name", ""), data.get("description", ""))


def builtin_environments() -> list[str]:
    """Names of the environments shipped with hugsim (``src/hugsim/data/environments``)."""
    return builtin_names("data/environments")


__all__ = ["MAX_CURRENT_MS", "UNIFORM", "CurrentTable", "Environment",
           "EnvironmentConfigError", "Place", "WaterColumn", "builtin_environments",
           "load_environment"]
