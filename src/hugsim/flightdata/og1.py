"""OceanGliders OG1.0 netCDF files into the flight-data Dataset.

An OG1.0 file is a CF trajectory on the dimension ``N_MEASUREMENTS``. Its mandatory
along-track coordinates ``TIME`` (seconds since 1970-01-01T00:00:00Z), ``LATITUDE``,
``LONGITUDE`` and ``DEPTH`` are required here too; every other variable of the table
(:data:`~hugsim.flightdata.variables.VARIABLES`: ``PRES`` [dbar], ``PITCH``/``ROLL``/
``HEADING`` [degree], ``TEMP``, ``CNDC``, ``PSAL``, ``PHASE``, ``PROFILE_NUMBER``, the GPS
fixes ``LATITUDE_GPS``/``LONGITUDE_GPS``/``TIME_GPS`` and hugsim's extensions
``PUMPED_VOLUME``, ``BATTERY_POSITION``, ``FIN``) is read when present, its units converted
to SI by the table (unknown units are an error naming the variable).

* Values flagged 4 (bad) or 9 (missing) in a ``<NAME>_QC`` variable are left out (NaN):
  those codes mean so in the OG1.0, IOOS QARTOD and Argo flag schemes alike.
* Records without a time are dropped, and so are the rows of a GPS fix alone (a
  ``TIME_GPS`` and neither ``DEPTH`` nor ``PRES``: the fix is read, the row is not a
  measurement); the rest are ordered by time and made strictly increasing as for Slocum
  files (:func:`~hugsim.flightdata.checks.increasing`).
* Without ``PRES`` the pressure follows from ``DEPTH`` (gsw.p_from_z); salinity is
  ``PSAL``, or from ``CNDC``, ``TEMP`` and pressure; density is computed as for Slocum
  files (TEOS-10); the depth rate is computed from the depth; ``PHASE`` and
  ``PROFILE_NUMBER`` are read when present (a missing profile number takes the one before
  it), else labelled by :mod:`~hugsim.flightdata.segments`.
"""

from __future__ import annotations

import hashlib
import re
from pathlib import Path

import numpy as np
import xarray as xr

from ..errors import UserError
from ..limits import check_declared_input
from ..units import to_si
from .checks import check_ranges, increasing
from .errors import FlightDataError
from .segments import DEPTH_RATE_WINDOW_S, depth_rate, label_segments
from .variables import (
    BY_NAME,
    DEFAULT_LATITUDE_DEG,
    DEFAULT_LONGITUDE_DEG,
    GPS_VARIABLES,
    PHASE_MEANINGS,
    flight_dataset,
    in_situ_density,
    practical_salinity,
    pressure_from_depth,
    reader_description,
)

DIMENSION = "N_MEASUREMENTS"
MANDATORY = ("TIME", "LATITUDE", "LONGITUDE", "DEPTH")
BAD_FLAGS = (4, 9)  # bad / missing in the OG1.0, QARTOD and Argo schemes
_EPOCH = re.compile(r"^seconds since 1970-01-01([T ]00:00:00(\.0+)?(Z| ?UTC| ?\+00:?00)?)?$")
_FLAGS = ("segment", "profile_number")


def read_og1(path: str | Path) -> xr.Dataset:
    """An OG1.0 glider file as the flight-data Dataset.

    Parameters
    ----------
    path : str or Path
        The netCDF file.

    Returns
    -------
    xarray.Dataset
        ``time`` (UTC) and the table's variables the file holds, in SI units and radians,
        checked against their physical ranges (see the module's description).

    Raises
    ------
    FlightDataError
        A file that does not exist or is not netCDF, no ``N_MEASUREMENTS`` dimension, a
        missing mandatory variable, unknown units, a bad PHASE code, or a value outside
        its physical range.
    """
    path = Path(path)
    if not path.is_file():
        raise FlightDataError(f"OG1 file {path} does not exist (or is not a file)")
    try:
        with xr.open_dataset(path, decode_times=False) as raw:
            check_declared_input(raw, path)
            raw = raw.load()
    except UserError:
        raise
    except Exception as exc:  # the netCDF engines raise OSError, ValueError, KeyError ...
        raise FlightDataError(f"{path.name}: not a readable netCDF file "
                              f"({type(exc).__name__}: {exc})") from None
    name = path.name
    if DIMENSION not in raw.dims:
        raise FlightDataError(f"{name}: no {DIMENSION} dimension (it has "
                              f"{', '.join(map(str, raw.dims)) or 'none'}); OG1.0 files "
                              f"hold their measurements along {DIMENSION}")
    for og1 in MANDATORY:
        if og1 not in raw.variables:
            raise FlightDataError(f"{name}: the mandatory OG1 variable {og1} is missing "
                                  f"(OG1.0 requires {', '.join(MANDATORY)})")
    seconds = _seconds(raw, "TIME", name)
    # a row that holds a GPS fix and no depth or pressure is the fix alone, not a
    # measurement (OG1 puts the fixes along N_MEASUREMENTS)
    measured = np.isfinite(_measured(raw, "DEPTH", "m", name))
    if "PRES" in raw.variables:
        measured |= np.isfinite(_measured(raw, "PRES", "Pa", name))
    fix_only = ~measured & (np.isfinite(_seconds(raw, "TIME_GPS", name))
                            if "TIME_GPS" in raw.variables else False)
    seconds = np.where(fix_only, np.nan, seconds)
    order = np.argsort(np.where(np.isfinite(seconds), seconds, np.inf), kind="stable")
    order = order[np.isfinite(seconds[order])]
    keep = order[increasing(seconds[order])]
    if keep.size == 0:
        raise FlightDataError(f"{name}: no measurement has a TIME (all are fill values)")
    columns = {}
    for var in BY_NAME.values():
        if var.og1_name in raw.variables and var.name not in GPS_VARIABLES + _FLAGS \
                and var.name != "density":
            columns[var.name] = _measured(raw, var.og1_name, var.units, name)[keep]
    if "heading" in columns:
        columns["heading"] = np.mod(columns["heading"], 2 * np.pi)
    gps = _gps(raw, name)
    latitude, longitude = _position(columns)
    time_s = seconds[keep]
    if "pressure" not in columns:
        columns["pressure"] = pressure_from_depth(columns["depth"], latitude)
    if "salinity" not in columns and {"conductivity", "temperature"} <= set(columns):
        columns["salinity"] = practical_salinity(columns["conductivity"],
                                                 columns["temperature"],
                                                 columns["pressure"])
    if {"salinity", "temperature"} <= set(columns):
        columns["density"] = in_situ_density(columns["salinity"], columns["temperature"],
                                             columns["pressure"], latitude, longitude)
    elif "DENSITY" in raw.variables:
        columns["density"] = _measured(raw, "DENSITY", "kg m-3", name)[keep]
    columns["depth_rate"] = depth_rate(time_s, columns["depth"])
    segment, profile = label_segments(time_s, columns["depth"], columns["depth_rate"])
    columns["segment"] = _phase(raw, name)[keep] if "PHASE" in raw.variables else segment
    columns["profile_number"] = (_profiles(raw, name)[keep]
                                 if "PROFILE_NUMBER" in raw.variables else profile)
    attrs = {"source_files": f"{name} sha256={hashlib.sha256(path.read_bytes()).hexdigest()}",
             "glider": _glider(raw), "reader": reader_description("read_og1"),
             "time_base": (f"the file's TIME; {int(seconds.size - keep.size)} records "
                           "without a time or not later than the ones before them dropped")}
    ds = flight_dataset(time_s, columns, gps, attrs)
    ds["depth_rate"].attrs["comment"] = (
        "slope of a least-squares line through the depths within "
        f"{DEPTH_RATE_WINDOW_S / 2:g} s of each sample")
    return check_ranges(ds)


def _variable(raw: xr.Dataset, og1: str, name: str) -> xr.DataArray:
    """A 1-D variable along N_MEASUREMENTS."""
    var = raw[og1]
    if var.dims != (DIMENSION,):
        raise FlightDataError(f"{name}: {og1} has dimensions {var.dims}; OG1.0 puts it "
                              f"along ({DIMENSION},)")
    return var


def _seconds(raw: xr.Dataset, og1: str, name: str) -> np.ndarray:
    """A time variable as float seconds since 1970 (NaN where missing)."""
    var = _variable(raw, og1, name)
    units = str(var.attrs.get("units", ""))
    if not _EPOCH.match(units.strip()):
        raise FlightDataError(f"{name}: {og1} has units {units!r}; OG1.0 requires "
                              "'seconds since 1970-01-01T00:00:00Z'")
    return np.asarray(var.values, dtype=float)


def _measured(raw: xr.Dataset, og1: str, si_units: str, name: str) -> np.ndarray:
    """``og1`` in SI units, NaN where its QC flag says bad or missing."""
    var = _variable(raw, og1, name)
    if "units" not in var.attrs:
        raise FlightDataError(f"{name}: {og1} has no units attribute; hugsim needs one "
                              f"convertible to {si_units}")
    values = to_si(var.values, str(var.attrs["units"]).strip(), si_units, f"{name}: {og1}",
                   FlightDataError)
    qc = f"{og1}_QC"
    if qc in raw.variables:
        flags = np.asarray(_variable(raw, qc, name).values, dtype=float)
        values = np.where(np.isin(flags, BAD_FLAGS), np.nan, values)
    return values


def _phase(raw: xr.Dataset, name: str) -> np.ndarray:
    """PHASE as int8 codes; its fill (0, unknown) stays unknown."""
    values = np.asarray(_variable(raw, "PHASE", name).values, dtype=float)
    values = np.where(np.isfinite(values), values, 0.0)
    bad = (values != np.round(values)) | (values < 0) | (values >= len(PHASE_MEANINGS))
    if bad.any():
        raise FlightDataError(f"{name}: PHASE holds {values[bad][0]:g}; the OG1 phase "
                              "vocabulary has the codes 0 to 7 ("
                              + ", ".join(f"{i} {m}" for i, m in enumerate(PHASE_MEANINGS))
                              + ")")
    return values.astype(np.int8)


def _profiles(raw: xr.Dataset, name: str) -> np.ndarray:
    """PROFILE_NUMBER as int32; a missing one takes the largest number before it."""
    values = np.asarray(_variable(raw, "PROFILE_NUMBER", name).values, dtype=float)
    bad = np.isfinite(values) & ((values < 0) | (values != np.round(values)))
    if bad.any():
        raise FlightDataError(f"{name}: PROFILE_NUMBER holds {values[bad][0]:g}; profile "
                              "numbers are whole numbers from 0")
    filled = np.maximum.accumulate(np.where(np.isfinite(values), values, 0.0))
    return np.where(np.isfinite(values), values, filled).astype(np.int32)


def _gps(raw: xr.Dataset, name: str) -> dict[str, np.ndarray] | None:
    """The GPS fixes (rows with both LATITUDE_GPS and LONGITUDE_GPS), or None."""
    if not {"LATITUDE_GPS", "LONGITUDE_GPS"} <= set(raw.variables):
        return None
    lat = _measured(raw, "LATITUDE_GPS", "degree_north", name)
    lon = _measured(raw, "LONGITUDE_GPS", "degree_east", name)
    when = _seconds(raw, "TIME_GPS" if "TIME_GPS" in raw.variables else "TIME", name)
    ok = np.isfinite(lat) & np.isfinite(lon) & np.isfinite(when)
    order = np.flatnonzero(ok)[np.argsort(when[ok], kind="stable")]
    order = order[increasing(when[order])]
    return {"time_s": when[order], "latitude_gps": lat[order],
            "longitude_gps": lon[order]}


def _position(columns) -> tuple[float, float]:
    """The median position of the record for gsw (45 N 0 E if it has none)."""
    lat, lon = columns["latitude"], columns["longitude"]
    ok = np.isfinite(lat) & np.isfinite(lon)
    if not ok.any():
        return DEFAULT_LATITUDE_DEG, DEFAULT_LONGITUDE_DEG
    return float(np.median(lat[ok])), float(np.median(lon[ok]))


def _glider(raw: xr.Dataset) -> str:
    """The glider's name: PLATFORM_NAME, else PLATFORM_SERIAL_NUMBER, else ""."""
    for og1 in ("PLATFORM_NAME", "PLATFORM_SERIAL_NUMBER"):
        if og1 in raw.variables and raw[og1].size == 1:
            value = raw[og1].values.item()
            value = value.decode() if isinstance(value, bytes) else str(value)
            if value.strip():
                return value.strip()
    return ""


__all__ = ["BAD_FLAGS", "DIMENSION", "MANDATORY", "read_og1"]
