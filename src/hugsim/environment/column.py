"""The water column a glider flies through: in-situ density, temperature and sea pressure
over depth, from a uniform density, a density profile, a temperature/salinity cast or a
file (CSV, a netCDF CTD cast or an OG1 glider file).

z is positive down (depth in m, >= 0); pressure is sea pressure in Pa (zero at the surface,
the atmosphere excluded; gsw works in dbar, 1 dbar = 1e4 Pa). Sea-water properties follow
TEOS-10 (IOC, SCOR and IAPSO 2010) through the gsw package.
"""

from __future__ import annotations

import csv
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import gsw
import numpy as np

from ..checks import finite_float, shown
from ..errors import MissingFileError, UserError
from ..limits import check_declared_input
from ..units import DBAR_PA, to_si
from .errors import EnvironmentConfigError

MAX_LEVELS = 100_000
MAX_DEPTH_M = 12_000.0  # the Challenger Deep is 10,935 m
_DBAR_PA = 1e4
# (low, high, what is allowed) of each property; the salinities are gsw's range of validity
_DENSITY = (900.0, 1100.0, "the plausible range of sea water (900 to 1100 kg/m^3)")
_TEMPERATURE = (-2.5, 40.0, "the range of sea water TEOS-10 covers (-2.5 to 40 C)")
_SALINITY = {"practical": ("practical_salinity", 0.0, 42.0, "TEOS-10's range (0 to 42)"),
             "absolute": ("absolute_salinity_gkg", 0.0, 42.0, "TEOS-10's range (0 to 42 g/kg)")}
_KEYS = ("density_kgm3", "temperature_C", "depth_m", "practical_salinity",
         "absolute_salinity_gkg", "latitude_deg", "longitude_deg", "file", "bin_m")
_FORMS = ("needs density_kgm3, or depth_m with density_kgm3 or with temperature_C and "
          "practical_salinity/absolute_salinity_gkg, or file")
# netCDF variables: the OG1 / OceanSITES name, then the CF standard_name
_NC = {"depth_m": ("DEPTH", "depth"),
       # sea (gauge) pressure: CF's name for it, or the looser one many casts carry
       "pressure": ("PRES", ("sea_water_pressure_due_to_sea_water", "sea_water_pressure")),
       "temperature_C": ("TEMP", "sea_water_temperature"),
       "practical_salinity": ("PSAL", "sea_water_practical_salinity"),
       "density_kgm3": ("DENSITY", "sea_water_density"),
       "latitude_deg": ("LATITUDE", "latitude"), "longitude_deg": ("LONGITUDE", "longitude")}


def _join(where: str, name: str) -> str:
    """A field's name in messages: ``water.depth_m``, or ``cast.csv: depth_m`` for a file."""
    return f"{where} {name}" if where.endswith(":") else f"{where}.{name}"


def finite_array(field: str, values) -> np.ndarray:
    """``values`` as a new 1-D float64 array of 1 to MAX_LEVELS finite numbers."""
    if not isinstance(values, np.ndarray) and hasattr(values, "__array__"):
        values = np.asarray(values)  # an xarray or pandas column
    if isinstance(values, np.ndarray):
        if values.ndim != 1:
            raise EnvironmentConfigError(f"{field} has shape {values.shape}; a 1-D array "
                                         "(one value per level) is needed")
        if values.dtype.kind not in "iuf":  # bools, strings, objects: checked one by one
            values = values.tolist()
    elif isinstance(values, (str, bytes)) or not isinstance(values, Sequence):
        raise EnvironmentConfigError(f"{field} = {shown(values)} must be a list of numbers, "
                                     "one per level")
    if not 1 <= len(values) <= MAX_LEVELS:
        raise EnvironmentConfigError(f"{field} has {len(values)} values; 1 to {MAX_LEVELS} "
                                     "levels are allowed")
    if isinstance(values, np.ndarray):
        out = values.astype(np.float64)
    else:  # finite_float refuses bools, strings and overflowing ints: they become NaN here
        out = np.array([finite_float(_item(v)) for v in values], dtype=np.float64)
    bad = np.flatnonzero(~np.isfinite(out))
    if bad.size:
        i = int(bad[0])
        raise EnvironmentConfigError(f"{field}[{i}] = {shown(_item(values[i]))} is not a "
                                     "finite number")
    return out


def _within(field: str, values: np.ndarray, low: float, high: float, allowed: str) -> None:
    bad = np.flatnonzero((values < low) | (values > high))
    if bad.size:
        i = int(bad[0])
        raise EnvironmentConfigError(f"{field}[{i}] = {shown(float(values[i]))} is outside "
                                     f"{allowed}")


def _depths(field: str, values) -> np.ndarray:
    z = finite_array(field, values)
    negative = np.flatnonzero(z < 0)
    if negative.size:
        i = int(negative[0])
        raise EnvironmentConfigError(f"{field}[{i}] = {shown(float(z[i]))} is negative; depths "
                                     "are metres below the surface (z down, >= 0)")
    deep = np.flatnonzero(z > MAX_DEPTH_M)
    if deep.size:
        i = int(deep[0])
        raise EnvironmentConfigError(f"{field}[{i}] = {shown(float(z[i]))} is deeper than any "
                                     f"ocean (at most {MAX_DEPTH_M:g} m)")
    return increasing(field, z, "depths")


def increasing(field: str, values: np.ndarray, what: str = "values") -> np.ndarray:
    """``values`` if they increase strictly (knots of a table), else an error naming the
    first one that does not."""
    steps = np.flatnonzero(np.diff(values) <= 0)
    if steps.size:
        i = int(steps[0]) + 1
        raise EnvironmentConfigError(
            f"{field}: {what} must increase strictly; {field}[{i}] = "
            f"{shown(float(values[i]))} follows {shown(float(values[i - 1]))}")
    return values


def _profile(field: str, values, z: np.ndarray, low: float, high: float,
             allowed: str) -> np.ndarray:
    """One property at the levels ``z``: as many values, each within [low, high]."""
    out = finite_array(field, values)
    if out.size != z.size:
        raise EnvironmentConfigError(f"{field} has {out.size} values but depth_m has {z.size}; "
                                     "one value per level is needed")
    _within(field, out, low, high, allowed)
    return out


def _item(value):
    return value.item() if isinstance(value, np.generic) else value  # a numpy scalar


def _number(field: str, value, low: float, high: float, allowed: str) -> float:
    number = finite_float(_item(value))
    if number is None or not low <= number <= high:
        raise EnvironmentConfigError(f"{field} = {shown(value)} must be {allowed}")
    return number


def _gravity(field: str, value) -> float:
    return _number(field, value, np.finfo(float).tiny, np.inf, "a positive number (m/s^2)")


def _position(where: str, latitude, longitude, needed: bool) -> tuple[float | None, ...]:
    if needed and (latitude is None or longitude is None):
        key = "latitude_deg" if latitude is None else "longitude_deg"
        raise EnvironmentConfigError(f"{_join(where, key)} is missing: TEOS-10 needs the "
                                     "position of the cast (latitude_deg and longitude_deg) "
                                     "for the pressure and the absolute salinity")
    return tuple(None if value is None else _number(
        _join(where, key), value, low, high, f"a number within [{low:g}, {high:g}] degrees")
        for key, value, low, high in (("latitude_deg", latitude, -90.0, 90.0),
                                      ("longitude_deg", longitude, -180.0, 360.0)))


@dataclass(frozen=True, eq=False)  # arrays: no field-wise == or hash
class WaterColumn:
    """In-situ properties of the water over depth, at the levels where they were given.

    Attributes
    ----------
    depth_m : numpy.ndarray
        Depths of the levels [m], z down, >= 0, strictly increasing.
    density_kgm3 : numpy.ndarray
        In-situ density rho [kg/m^3].
    temperature_C : numpy.ndarray
        In-situ temperature t [C] (for a hull's thermal expansion).
    pressure_Pa : numpy.ndarray
        Sea pressure [Pa]: gauge, zero at the surface, the atmosphere excluded.
    source : str
        One line saying where the column came from (for result files).
    gravity_ms2 : float
        Gravity [m/s^2] with which :meth:`at` continues the pressure beyond the levels.

    The arrays are copies and read-only, so the frozen object is immutable.
    """

    depth_m: np.ndarray
    density_kgm3: np.ndarray
    temperature_C: np.ndarray
    pressure_Pa: np.ndarray
    source: str
    gravity_ms2: float = 9.81

    def __post_init__(self) -> None:
        levels = {"depth_m": _depths("water.depth_m", self.depth_m)}
        z = levels["depth_m"]
        for name, (low, high, allowed) in (("density_kgm3", _DENSITY),
                                           ("temperature_C", _TEMPERATURE),
                                           ("pressure_Pa", (-np.inf, np.inf, ""))):
            levels[name] = _profile(f"water.{name}", getattr(self, name), z, low, high, allowed)
        drops = np.flatnonzero(np.diff(levels["pressure_Pa"]) < 0)
        if drops.size:
            i, p = int(drops[0]) + 1, levels["pressure_Pa"]
            raise EnvironmentConfigError(f"water.pressure_Pa[{i}] = {shown(float(p[i]))} is "
                                         f"below {shown(float(p[i - 1]))} one level up; "
                                         "pressure cannot decrease with depth")
        if not isinstance(self.source, str):
            raise EnvironmentConfigError(f"water.source = {shown(self.source)} must be a string")
        for name, values in levels.items():
            values.flags.writeable = False
            object.__setattr__(self, name, values)
        object.__setattr__(self, "gravity_ms2", _gravity("water.gravity_ms2", self.gravity_ms2))

    @property
    def n_levels(self) -> int:
        """The number of levels."""
        return int(self.depth_m.size)

    def at(self, depth_m) -> tuple[np.ndarray | float, ...]:
        """Density [kg/m^3], temperature [C] and sea pressure [Pa] at ``depth_m`` [m].

        The Python reference of the compiled kernel: linear interpolation in depth between
        levels; above the first level and below the last, density and temperature hold
        their end values and the pressure continues hydrostatically,
        ``p = p_end + rho_end g (z - z_end)``. A scalar depth gives floats, an array arrays.
        """
        z = np.asarray(depth_m, dtype=np.float64)
        zs, rho, p, g = self.depth_m, self.density_kgm3, self.pressure_Pa, self.gravity_ms2
        density = np.interp(z, zs, rho)
        temperature = np.interp(z, zs, self.temperature_C)
        pressure = np.where(z < zs[0], p[0] + rho[0] * g * (z - zs[0]),
                            np.where(z > zs[-1], p[-1] + rho[-1] * g * (z - zs[-1]),
                                     np.interp(z, zs, p)))
        if z.ndim == 0:
            return float(density), float(temperature), float(pressure)
        return density, temperature, pressure

    @classmethod
    def uniform(cls, density_kgm3: float, temperature_C: float = 10.0, *,
                gravity_ms2: float = 9.81) -> WaterColumn:
        """One level at the surface; :meth:`at` gives ``p = rho g z`` below it."""
        return cls._uniform("water", density_kgm3, temperature_C, gravity_ms2, "")

    @classmethod
    def from_ts(cls, depth_m, temperature_C, salinity, *, salinity_kind: str = "practical",
                latitude_deg: float | None = None, longitude_deg: float | None = None,
                source: str = "") -> WaterColumn:
        """A cast of in-situ temperature [C] and salinity over depth [m], by TEOS-10.

        ``salinity_kind`` is ``"practical"`` (SP) or ``"absolute"`` (SA, g/kg); the position
        is required. Sea pressure is ``gsw.p_from_z(-z, lat)``, TEOS-10's depth to pressure
        in the standard ocean (SA 35.16504 g/kg, CT 0 C): lighter water's own weight is
        less (0.2 % at 200 m in a summer North Sea cast, more in brackish water). Then
        ``SA = gsw.SA_from_SP(SP, p, lon, lat)``, ``CT = gsw.CT_from_t(SA, t, p)`` and
        ``rho = gsw.rho(SA, CT, p)``; :meth:`at` extrapolates with ``gsw.grav(lat, 0)``.
        """
        return cls._ts("water", depth_m, temperature_C, salinity, salinity_kind,
                       latitude_deg, longitude_deg, source, "")

    @classmethod
    def from_density(cls, depth_m, density_kgm3, temperature_C=None, *,
                     latitude_deg: float | None = None, gravity_ms2: float = 9.81,
                     source: str = "") -> WaterColumn:
        """In-situ density [kg/m^3] over depth [m]; pressure by hydrostatics.

        ``p(z)`` integrates ``rho g dz``: the first level's density above it, trapezoids
        between levels (exact for a density linear in depth), with ``g = gsw.grav(lat, 0)``
        when a latitude is given, else ``gravity_ms2``. Without ``temperature_C`` every
        level is 10 C: only the hull's thermal expansion reads it.
        """
        return cls._density("water", depth_m, density_kgm3, temperature_C, latitude_deg,
                            gravity_ms2, source, "")

    @classmethod
    def from_table(cls, table: Mapping, where: str = "water",
                   base_dir: Path | None = None) -> WaterColumn:
        """A column from a TOML table: a uniform ``density_kgm3``; ``depth_m`` with
        ``density_kgm3`` (and ``temperature_C``, ``latitude_deg``) or with ``temperature_C``
        and ``practical_salinity`` or ``absolute_salinity_gkg`` (and ``latitude_deg``,
        ``longitude_deg``); or a ``file`` (.csv, or .nc read by :func:`_read_netcdf`),
        relative to ``base_dir``. ``where`` starts every message."""
        if not isinstance(table, Mapping):
            raise EnvironmentConfigError(f"{where} = {shown(table)} must be a table")
        keys = set(table)
        unknown = sorted(keys - set(_KEYS), key=str)
        if unknown:
            raise EnvironmentConfigError(f"{where}: unknown key {shown(unknown[0])}; allowed: "
                                         f"{', '.join(_KEYS)}")
        if "file" in keys:
            return cls._from_file(table, where, base_dir)
        salinity = [k for k in ("practical_salinity", "absolute_salinity_gkg") if k in keys]
        if len(salinity) > 1:
            raise EnvironmentConfigError(f"{where}: give practical_salinity or "
                                         "absolute_salinity_gkg, not both")
        if "depth_m" not in keys and "density_kgm3" in keys \
                and not isinstance(table["density_kgm3"], list | tuple):
            form, allowed = "uniform column", {"density_kgm3", "temperature_C"}
        elif {"depth_m", "density_kgm3"} <= keys:
            form, allowed = "density profile", {"depth_m", "density_kgm3", "temperature_C",
                                                "latitude_deg"}
        elif {"depth_m", "temperature_C"} <= keys and salinity:
            form, allowed = "T/S profile", {"depth_m", "temperature_C", *salinity,
                                            "latitude_deg", "longitude_deg"}
        else:
            raise EnvironmentConfigError(f"{where}: {_FORMS}; got "
                                         f"{', '.join(sorted(keys, key=str)) or 'no keys'}")
        extra = sorted(keys - allowed)
        if extra:
            raise EnvironmentConfigError(f"{where}: {extra[0]} does not belong to a {form} "
                                         f"(its keys: {', '.join(sorted(allowed))})")
        if form == "uniform column":
            return cls._uniform(where, table["density_kgm3"], table.get("temperature_C", 10.0),
                                9.81, f"{where}: ")
        return cls._columns(table, where, table.get("latitude_deg"),
                            table.get("longitude_deg"), f"{where}: ")

    # The builders behind the public constructors: ``where`` names the fields in messages,
    # ``label`` starts the generated source line.

    @classmethod
    def _uniform(cls, where, density, temperature, gravity, label) -> WaterColumn:
        rho = _number(_join(where, "density_kgm3"), density, *_DENSITY[:2],
                      f"a number within {_DENSITY[2]}")
        t = _number(_join(where, "temperature_C"), temperature, *_TEMPERATURE[:2],
                    f"a number within {_TEMPERATURE[2]}")
        g = _gravity(_join(where, "gravity_ms2"), gravity)
        return cls(np.zeros(1), np.array([rho]), np.array([t]), np.zeros(1),
                   f"{label}uniform water, {rho:g} kg/m^3, {t:g} C", g)

    @classmethod
    def _ts(cls, where, depth, temperature, salinity, kind, latitude, longitude, source,
            label) -> WaterColumn:
        if kind not in _SALINITY:
            raise EnvironmentConfigError(f"{_join(where, 'salinity_kind')} = {shown(kind)} "
                                         "must be 'practical' or 'absolute'")
        key, *limits = _SALINITY[kind]
        z = _depths(_join(where, "depth_m"), depth)
        t = _profile(_join(where, "temperature_C"), temperature, z, *_TEMPERATURE)
        s = _profile(_join(where, key), salinity, z, *limits)
        lat, lon = _position(where, latitude, longitude, needed=True)
        p = gsw.p_from_z(-z, lat)  # dbar
        sa = gsw.SA_from_SP(s, p, lon, lat) if kind == "practical" else s
        rho = gsw.rho(sa, gsw.CT_from_t(sa, t, p), p)
        if not np.all(np.isfinite(rho)):
            raise EnvironmentConfigError(f"{where}: TEOS-10 gives no density for this cast at "
                                         f"latitude {lat:g}, longitude {lon:g}")
        return cls(z, rho, t, p * _DBAR_PA, source or
                   f"{label}T/S ({kind} salinity) profile, {z.size} levels, {z[0]:g} to "
                   f"{z[-1]:g} m, TEOS-10 (gsw) at {lat:g} N {lon:g} E", float(gsw.grav(lat, 0)))

    @classmethod
    def _density(cls, where, depth, density, temperature, latitude, gravity, source,
                 label) -> WaterColumn:
        z = _depths(_join(where, "depth_m"), depth)
        rho = _profile(_join(where, "density_kgm3"), density, z, *_DENSITY)
        t = (np.full(z.size, 10.0) if temperature is None
             else _profile(_join(where, "temperature_C"), temperature, z, *_TEMPERATURE))
        lat, _ = _position(where, latitude, None, needed=False)
        g = float(gsw.grav(lat, 0)) if lat is not None else _gravity(
            _join(where, "gravity_ms2"), gravity)
        layers = np.concatenate(([rho[0] * z[0]], 0.5 * (rho[1:] + rho[:-1]) * np.diff(z)))
        return cls(z, rho, t, g * np.cumsum(layers), source or
                   f"{label}density profile, {z.size} levels, {z[0]:g} to {z[-1]:g} m, "
                   f"hydrostatic pressure with g = {g:.6g} m/s^2", g)

    @classmethod
    def _columns(cls, columns, where, latitude, longitude, label) -> WaterColumn:
        """A density or T/S profile from named columns (an inline table or a file's)."""
        if "density_kgm3" in columns:
            return cls._density(where, columns["depth_m"], columns["density_kgm3"],
                                columns.get("temperature_C"), latitude, 9.81, "", label)
        kind = "practical" if "practical_salinity" in columns else "absolute"
        return cls._ts(where, columns["depth_m"], columns["temperature_C"],
                       columns[_SALINITY[kind][0]], kind, latitude, longitude, "", label)

    @classmethod
    def _from_file(cls, table, where, base_dir) -> WaterColumn:
        extra = sorted(set(table) - {"file", "latitude_deg", "longitude_deg", "bin_m"})
        if extra:
            raise EnvironmentConfigError(f"{where}: {extra[0]} cannot be given with file (the "
                                         "profile comes from the file); with file: "
                                         "latitude_deg, longitude_deg, bin_m")
        name = table["file"]
        if not isinstance(name, str) or not name:
            raise EnvironmentConfigError(f"{where}.file = {shown(name)} must be a file path")
        path = Path(name) if base_dir is None else Path(base_dir) / name
        if not path.is_file():
            raise MissingFileError(f"{where}.file: water column file not found: {path}")
        bin_m = _number(f"{where}.bin_m", table.get("bin_m", 1.0), 1e-6, 1e4,
                        "a bin size from 1e-06 to 10000 m")
        lat, lon = _position(where, table.get("latitude_deg"), table.get("longitude_deg"),
                             needed=False)
        if path.suffix.lower() == ".csv":
            if "bin_m" in table:
                raise EnvironmentConfigError(f"{where}.bin_m: binning applies to netCDF files "
                                             "only; a CSV file's depths must increase strictly")
            columns, label = _read_csv(path), f"{path}: "
        elif path.suffix.lower() in (".nc", ".nc4", ".cdf"):
            columns, lat, lon, label = _read_netcdf(path, where, lat, lon, bin_m)
        else:
            raise EnvironmentConfigError(f"{where}.file = {shown(name)}: unknown kind of file "
                                         f"{shown(path.suffix)}; allowed: .csv, .nc, .nc4, .cdf")
        if "density_kgm3" not in columns:  # a T/S file: the table or the file gives the place
            _position(where, lat, lon, needed=True)
        return cls._columns(columns, f"{path}:", lat, lon, label)


def _read_csv(path: Path) -> dict[str, list[float]]:
    """The columns of a CSV file with a header row (lines starting with # are comments)."""
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise EnvironmentConfigError(f"{path}: cannot be read as UTF-8 text: {exc}") from None
    rows = [(n, next(csv.reader([line]))) for n, line in enumerate(lines, 1)
            if line.strip() and not line.lstrip().startswith("#")]
    header = [name.strip() for name in rows[0][1]] if rows else []
    found = set(header)
    if "depth_m" not in found or not ("density_kgm3" in found or "temperature_C" in found and (
            "practical_salinity" in found or "absolute_salinity_gkg" in found)):
        raise EnvironmentConfigError(f"{path}: needs the columns depth_m and density_kgm3, or "
                                     "depth_m, temperature_C and practical_salinity or "
                                     "absolute_salinity_gkg; columns found: "
                                     f"{', '.join(header) or 'none'}")
    if len(found) < len(header):
        raise EnvironmentConfigError(f"{path}: a column name repeats in {', '.join(header)}")
    if len(found & {"density_kgm3", "practical_salinity", "absolute_salinity_gkg"}) > 1:
        raise EnvironmentConfigError(f"{path}: give one of the columns density_kgm3, "
                                     "practical_salinity and absolute_salinity_gkg, not several")
    used = found & {"depth_m", "temperature_C", "practical_salinity", "absolute_salinity_gkg",
                    "density_kgm3"}  # other columns (a time, a station) may hold anything
    columns: dict[str, list[float]] = {name: [] for name in used}
    for n, row in rows[1:]:
        if len(row) != len(header):
            raise EnvironmentConfigError(f"{path}: line {n} has {len(row)} fields, the header "
                                         f"{len(header)}")
        for name, cell in zip(header, row, strict=True):
            if name not in used:
                continue
            try:
                columns[name].append(float(cell))
            except ValueError:
                raise EnvironmentConfigError(f"{path}: line {n}, column {name}: {shown(cell)} "
                                             "is not a number") from None
    return columns


# the SI unit of each quantity read from a netCDF cast, and the units assumed where the
# file gives none
_SI = {"depth_m": "m", "pressure": "Pa", "temperature_C": "degC", "practical_salinity": "1",
       "density_kgm3": "kg m-3"}
_USUAL = {"m": "m", "Pa": "dbar", "degC": "degC", "1": "1", "kg m-3": "kg m-3"}


def _in_si(values, var, si_units: str, path: Path, per: float = 1.0) -> np.ndarray:
    units = str(var.attrs.get("units", _USUAL[si_units])).strip()
    return to_si(values, units, si_units, f"{path}: {var.name}", EnvironmentConfigError,
                 per=per)


def _read_netcdf(path: Path, where: str, lat, lon, bin_m: float):
    """A netCDF CTD cast or OG1 glider file as columns, the position and a source label.

    Variables by OG1 name or CF standard_name: depth from DEPTH (or PRES [dbar] by
    ``gsw.z_from_p``), TEMP with PSAL (practical salinity), else DENSITY (with TEMP if
    present). Samples with a NaN, or above the surface (a pressure sensor's offset), are
    dropped; unsorted or repeated depths (a glider dive) are sorted and averaged into bins
    of ``bin_m``. The position is the mean of LATITUDE/LONGITUDE unless the table gives it.
    """
    import xarray as xr  # only files need it: keeps importing the column light

    with path.open("rb") as f:  # netCDF-3 (classic) files start b"CDF"; h5netcdf reads 4
        engine = "scipy" if f.read(3) == b"CDF" else "h5netcdf"
    try:
        with xr.open_dataset(path, engine=engine, decode_times=False) as ds:
            check_declared_input(ds, path)
            ds = ds.load()
    except UserError:
        raise
    except Exception as exc:  # h5py, scipy and xarray raise many kinds for a bad file
        raise EnvironmentConfigError(f"{path}: not a readable netCDF file: {exc}") from None
    found = {key: ds[name] if name in ds.variables else next(
        (ds[k] for k in ds.variables if ds[k].attrs.get("standard_name") in
         ((standard,) if isinstance(standard, str) else standard)), None)
        for key, (name, standard) in _NC.items()}
    names = ", ".join(map(str, ds.variables)) or "none"
    place = [None if found[k] is None or not np.isfinite(found[k].values).any()
             else float(np.nanmean(found[k].values)) for k in ("latitude_deg", "longitude_deg")]
    lat, lon = place[0] if lat is None else lat, place[1] if lon is None else lon
    ts = found["temperature_C"] is not None and found["practical_salinity"] is not None
    if not ts and found["density_kgm3"] is None:
        raise EnvironmentConfigError(f"{path}: no TEMP and PSAL (sea_water_temperature, "
                                     "sea_water_practical_salinity) nor DENSITY; variables "
                                     f"found: {names}")
    depth = found["depth_m"] if found["depth_m"] is not None else found["pressure"]
    if depth is None:
        raise EnvironmentConfigError(f"{path}: no DEPTH or PRES (standard_name depth or "
                                     f"sea_water_pressure); variables found: {names}")
    keys = ["temperature_C", "practical_salinity"] if ts else ["density_kgm3"] + (
        ["temperature_C"] if found["temperature_C"] is not None else [])
    arrays = xr.broadcast(depth, *(found[k] for k in keys))  # a cast may be (TIME, DEPTH)
    try:
        z, *values = (a.transpose(*arrays[0].dims).values.ravel().astype(np.float64)
                      for a in arrays)
    except (TypeError, ValueError) as exc:
        raise EnvironmentConfigError(f"{path}: {', '.join(str(a.name) for a in arrays)} "
                                     f"must be numbers: {exc}") from None
    # every variable in its file's units, converted by the one table of hugsim.units (a
    # missing units attribute: the variable's usual one)
    from_pressure = found["depth_m"] is None  # PRES: sea pressure, for gsw in dbar
    z = _in_si(z, depth, "Pa", path, DBAR_PA) if from_pressure else _in_si(z, depth, "m", path)
    values = [_in_si(v, found[k], _SI[k], path) for v, k in zip(values, keys, strict=True)]
    if from_pressure:
        if lat is None:
            raise EnvironmentConfigError(f"{path}: depth from PRES needs a latitude "
                                         f"({where}.latitude_deg or LATITUDE in the file)")
        z = -gsw.z_from_p(z, lat)
    elif depth.attrs.get("positive") == "up":
        z = -z
    keep = np.isfinite(z) & (z >= 0) & np.all(np.isfinite(values), axis=0)
    if not keep.any():
        raise EnvironmentConfigError(f"{path}: no sample has finite depth >= 0 and values")
    z, values = z[keep], [v[keep] for v in values]
    label = f"{path}: "
    if np.any(np.diff(z) <= 0):
        order = np.argsort(z, kind="stable")
        _, start, counts = np.unique(np.floor(z[order] / bin_m), return_index=True,
                                     return_counts=True)
        label = f"{path} ({z.size} samples averaged into {bin_m:g} m bins): "
        # a disjoint, ordered bin's mean depth lies inside it: the depths increase strictly
        means = np.add.reduceat(np.vstack([z, *values])[:, order], start, axis=1) / counts
        z, values = means[0], list(means[1:])
    return dict(zip(["depth_m", *keys], [z, *values], strict=True)), lat, lon, label


__all__ = ["MAX_DEPTH_M", "MAX_LEVELS", "WaterColumn", "finite_array", "increasing"]
