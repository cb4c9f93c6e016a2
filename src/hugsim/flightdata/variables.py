"""The one table of the flight-data Dataset's variables, their units, and the sea-water
quantities derived from the measured ones.

Every reader (Slocum, OG1) fills the same Dataset: a ``time`` coordinate (datetime64[ns],
UTC) and the variables of :data:`VARIABLES`, in SI units and radians, NED (depth and
depth rate positive down). Each :class:`Variable` names its units (UDUNITS spelling), its
CF standard name where one exists, its long name, its physical range (which
:func:`~hugsim.flightdata.check_ranges` enforces) and its name and units in an OceanGliders
OG1.0 file, so that a reader and a writer of OG1 use one mapping.

Three variables have no OG1 vocabulary name; hugsim reads and writes them under its own
extension names (OG1.0 allows variables outside its vocabulary): ``PUMPED_VOLUME`` [m3],
``BATTERY_POSITION`` [m] and ``FIN`` [degree].

Sea water follows TEOS-10 (IOC, SCOR and IAPSO 2010) through gsw: depth from pressure by
``gsw.z_from_p``, practical salinity from conductivity by ``gsw.SP_from_C`` and the in-situ
density by ``gsw.rho`` of the absolute salinity and conservative temperature.
"""

from __future__ import annotations

import importlib.metadata
import math
from collections.abc import Mapping
from dataclasses import dataclass

import gsw
import numpy as np
import xarray as xr

from ..units import DBAR_PA

# where a record has no position: gsw's depth and absolute salinity then differ by under
# 0.3 % and 0.01 g/kg from those at the true latitude
DEFAULT_LATITUDE_DEG, DEFAULT_LONGITUDE_DEG = 45.0, 0.0

# OG1 PHASE (vocabularyCollection/phase.md of the OG format manual): the segment codes
UNKNOWN, ASCENT, DESCENT, SURFACING, PARKING, INFLECTION, PROPELLED, TRANSITION = range(8)
PHASE_MEANINGS = ("unknown", "ascent", "descent", "surfacing", "parking", "inflexion",
                  "propelled", "transition")  # the vocabulary's spelling: "inflexion"
PHASE_VOCABULARY = ("https://github.com/OceanGlidersCommunity/OG-format-user-manual/blob/main/"
                    "vocabularyCollection/phase.md")


@dataclass(frozen=True)
class Variable:
    """One variable of the flight-data Dataset.

    Attributes
    ----------
    name : str
        The Dataset's name.
    units : str
        The SI unit (UDUNITS spelling) the Dataset holds it in; "" for a flag.
    long_name : str
        What it is, with its sign convention.
    standard_name : str
        The CF standard name, "" where there is none.
    valid_min, valid_max : float
        The physical range; a value outside is bad input.
    og1_name : str
        Its name in an OG1.0 file ("" where OG1 files do not carry it).
    og1_units : str
        The units an OG1.0 file writes it in.
    dtype : str
        The Dataset's dtype.
    """

    name: str
    units: str
    long_name: str
    standard_name: str
    valid_min: float
    valid_max: float
    og1_name: str = ""
    og1_units: str = ""
    dtype: str = "float64"


_PA_MIN, _PA_MAX = -1e5, 1.2e8  # -1 bar (a sensor offset at the surface) .. 1200 bar
VARIABLES: tuple[Variable, ...] = (
    Variable("pressure", "Pa", "sea pressure (gauge: the atmosphere excluded) at the CTD",
             "sea_water_pressure_due_to_sea_water", _PA_MIN, _PA_MAX, "PRES", "dbar"),
    Variable("engineering_pressure", "Pa",
             "sea pressure (gauge) of the flight computer's own sensor",
             "sea_water_pressure_due_to_sea_water", _PA_MIN, _PA_MAX),
    Variable("depth", "m", "depth of the pressure sensor below the surface, positive down",
             "depth", -10.0, 12_000.0, "DEPTH", "m"),
    Variable("depth_rate", "m s-1", "rate of change of depth, positive down", "",
             -5.0, 5.0),
    Variable("pitch", "rad", "pitch angle theta, positive nose up (SNAME, NED)",
             "platform_pitch_fore_up", -math.pi / 2, math.pi / 2, "PITCH", "degree"),
    Variable("roll", "rad", "roll angle phi, positive starboard wing down (SNAME, NED)",
             "platform_roll_starboard_down", -math.pi, math.pi, "ROLL", "degree"),
    Variable("heading", "rad", "heading psi, clockwise from north", "platform_orientation",
             0.0, 2 * math.pi, "HEADING", "degree"),
    Variable("fin", "rad", "rudder (fin) angle, positive turns to starboard", "",
             -math.pi / 2, math.pi / 2, "FIN", "degree"),
    Variable("pumped_volume", "m3",
             "volume pumped by the buoyancy engine from neutral, positive buoyant", "",
             -0.01, 0.01, "PUMPED_VOLUME", "m3"),
    Variable("battery_position", "m",
             "position of the moving battery (pitch mass) from its reference, positive "
             "forward", "", -1.0, 1.0, "BATTERY_POSITION", "m"),
    Variable("temperature", "degC", "in-situ sea-water temperature (ITS-90)",
             "sea_water_temperature", -2.5, 40.0, "TEMP", "degree_Celsius"),
    Variable("conductivity", "S m-1", "sea-water electrical conductivity",
             "sea_water_electrical_conductivity", 0.0, 10.0, "CNDC", "mS cm-1"),
    Variable("salinity", "1", "practical salinity (PSS-78)", "sea_water_practical_salinity",
             0.0, 42.0, "PSAL", "1"),
    Variable("density", "kg m-3", "in-situ sea-water density (TEOS-10)", "sea_water_density",
             990.0, 1100.0, "DENSITY", "kg m-3"),
    Variable("latitude", "degree_north", "latitude of each measurement", "latitude",
             -90.0, 90.0, "LATITUDE", "degrees_north"),
    Variable("longitude", "degree_east", "longitude of each measurement", "longitude",
             -180.0, 180.0, "LONGITUDE", "degrees_east"),
    Variable("latitude_gps", "degree_north", "latitude of each GPS fix", "latitude",
             -90.0, 90.0, "LATITUDE_GPS", "degrees_north"),
    Variable("longitude_gps", "degree_east", "longitude of each GPS fix", "longitude",
             -180.0, 180.0, "LONGITUDE_GPS", "degrees_east"),
    Variable("segment", "", "behavior of the glider at sea (OG1 PHASE)", "", 0, 7,
             "PHASE", "", "int8"),
    Variable("profile_number", "1", "profile number (OG1 PROFILE_NUMBER)", "", 0,
             2**31 - 1, "PROFILE_NUMBER", "1", "int32"),
)
BY_NAME: dict[str, Variable] = {v.name: v for v in VARIABLES}
# hugsim's own OG1 names for what OG1's vocabulary has no name for
OG1_EXTENSIONS = ("PUMPED_VOLUME", "BATTERY_POSITION", "FIN")
GPS_VARIABLES = ("latitude_gps", "longitude_gps")  # on their own dimension, time_gps

def attributes(name: str) -> dict:
    """The netCDF attributes of the Dataset variable ``name``, from the table."""
    var = BY_NAME[name]
    kind = np.dtype(var.dtype).type
    attrs = {"long_name": var.long_name}
    if var.units:
        attrs["units"] = var.units
    if var.standard_name:
        attrs["standard_name"] = var.standard_name
    attrs["valid_min"], attrs["valid_max"] = kind(var.valid_min), kind(var.valid_max)
    if name == "segment":
        attrs["flag_values"] = np.arange(len(PHASE_MEANINGS), dtype=np.int8)
        attrs["flag_meanings"] = " ".join(PHASE_MEANINGS)
        attrs["phase_vocabulary"] = PHASE_VOCABULARY
    return attrs


def flight_dataset(time_s, columns: Mapping[str, np.ndarray],
                   gps: Mapping[str, np.ndarray] | None = None,
                   attrs: Mapping[str, str] | None = None) -> xr.Dataset:
    """The flight-data Dataset of ``columns`` (table names -> arrays on ``time``).

    Parameters
    ----------
    time_s : array_like
        The ``time`` coordinate as seconds since 1970-01-01 UTC, strictly increasing.
    columns : mapping
        Arrays, one value per time, under the names of :data:`VARIABLES`.
    gps : mapping, optional
        ``time_s`` and the :data:`GPS_VARIABLES` of the GPS fixes (dimension
        ``time_gps``).
    attrs : mapping, optional
        Global attributes.
    """
    unknown = set(columns) - set(BY_NAME)
    if unknown:
        raise ValueError(f"not flight-data variables: {sorted(unknown)}")
    data = {name: ("time", np.asarray(columns[name], dtype=BY_NAME[name].dtype),
                   attributes(name))
            for name in BY_NAME if name in columns}
    coords = {"time": ("time", datetimes(time_s),
                       {"standard_name": "time", "long_name": "time (UTC)", "axis": "T"})}
    if gps is not None:
        coords["time_gps"] = ("time_gps", datetimes(gps["time_s"]),
                              {"standard_name": "time", "long_name": "time of each GPS fix"})
        for name in GPS_VARIABLES:
            data[name] = ("time_gps", np.asarray(gps[name], dtype=float), attributes(name))
    ds = xr.Dataset(data, coords=coords, attrs=dict(attrs or {}))
    for name in ("time", "time_gps"):
        if name in ds:
            ds[name].encoding.update(units="seconds since 1970-01-01T00:00:00Z",
                                     calendar="standard", dtype="float64")
    return ds


def datetimes(seconds) -> np.ndarray:
    """Seconds since 1970-01-01 UTC as datetime64[ns] (to the nearest nanosecond)."""
    return (np.round(np.asarray(seconds, dtype=float) * 1e9).astype("int64")
            .astype("datetime64[ns]"))


def reader_description(function: str, *others: str) -> str:
    """The ``reader`` attribute: the function, hugsim's version and that of the
    distributions ``others`` it read the files with."""
    def version(distribution: str) -> str:
        try:
            return importlib.metadata.version(distribution)
        except importlib.metadata.PackageNotFoundError:
            return "unknown"
    used = ", ".join(f"{d} {version(d)}" for d in ("hugsim", *others))
    return f"hugsim.flightdata.{function} ({used})"


def depth_from_pressure(pressure_pa, latitude_deg: float) -> np.ndarray:
    """Depth [m, positive down] of sea pressure [Pa] at a latitude (gsw.z_from_p)."""
    return -gsw.z_from_p(np.asarray(pressure_pa, dtype=float) / DBAR_PA, latitude_deg)


def pressure_from_depth(depth_m, latitude_deg: float) -> np.ndarray:
    """Sea pressure [Pa] at a depth [m, positive down] and latitude (gsw.p_from_z)."""
    return gsw.p_from_z(-np.asarray(depth_m, dtype=float), latitude_deg) * DBAR_PA


def practical_salinity(conductivity_sm, temperature_c, pressure_pa) -> np.ndarray:
    """Practical salinity (PSS-78, gsw.SP_from_C) of conductivity [S/m], in-situ
    temperature [degC] and sea pressure [Pa]."""
    p = np.clip(np.asarray(pressure_pa, dtype=float), 0.0, None) / DBAR_PA
    return gsw.SP_from_C(np.asarray(conductivity_sm, dtype=float) * 10.0, temperature_c, p)


def in_situ_density(salinity, temperature_c, pressure_pa, latitude_deg: float,
                    longitude_deg: float) -> np.ndarray:
    """In-situ density [kg/m^3] (TEOS-10: absolute salinity from practical salinity at the
    position, conservative temperature, gsw.rho).

    Sea pressure below zero (a sensor's offset at the surface) counts as zero.
    """
    p = np.clip(np.asarray(pressure_pa, dtype=float), 0.0, None) / DBAR_PA
    absolute = gsw.SA_from_SP(salinity, p, longitude_deg, latitude_deg)
    conservative = gsw.CT_from_t(absolute, temperature_c, p)
    return gsw.rho(absolute, conservative, p)


__all__ = ["ASCENT", "BY_NAME", "DEFAULT_LATITUDE_DEG", "DEFAULT_LONGITUDE_DEG", "DESCENT",
           "GPS_VARIABLES", "INFLECTION", "OG1_EXTENSIONS", "PARKING", "PHASE_MEANINGS",
           "PHASE_VOCABULARY", "PROPELLED", "SURFACING", "TRANSITION",
           "UNKNOWN", "VARIABLES", "Variable", "attributes", "datetimes", "depth_from_pressure",
           "flight_dataset", "in_situ_density", "practical_salinity", "pressure_from_depth",
           "reader_description"]
