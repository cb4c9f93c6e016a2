"""Write a flight-data Dataset as an OceanGliders OG1.0 file.

OG1.0 (the OceanGliders format, https://oceangliderscommunity.github.io/OG-format-user-manual/,
release v1.0.0) is a CF-1.10 trajectory on one dimension ``N_MEASUREMENTS``: ``TIME``
(seconds since 1970), ``LATITUDE``, ``LONGITUDE``, ``DEPTH``, the GPS fixes
(``TIME_GPS``, ``LATITUDE_GPS``, ``LONGITUDE_GPS``: on the row of a measurement at the
fix's time, or on a row of their own where the measured variables are missing; NaN
elsewhere), the trajectory name ``TRAJECTORY``, platform and deployment variables, and the
geophysical variables of the OG1 vocabulary (``PRES``, ``PITCH``, ``TEMP``, ...), with
``PHASE`` (int8, the OG1 phase vocabulary) and ``PROFILE_NUMBER``. The names and units
come from :data:`~hugsim.flightdata.variables.VARIABLES`, the table the OG1 reader uses.

Two departures from the printed specification, both for CF: ``coordinates`` lists its
variables separated by spaces (the specification's example has commas, which CF 5
reads as part of the names), and ``DEPTH`` is in ``m`` (the UDUNITS symbol of the
specification's "metres").
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xarray as xr

from .._version import __version__
from ..discovery import discovery_attrs
from ..units import UNIT_FACTORS
from .errors import FlightDataError
from .variables import BY_NAME, PHASE_MEANINGS, PHASE_VOCABULARY, SURFACING

__all__ = ["OG1_CONVENTIONS", "Og1Platform", "og1_dataset", "og1_to_netcdf", "write_og1"]

OG1_CONVENTIONS = "CF-1.10, ACDD-1.3, OG-1.0"
_EPOCH = "seconds since 1970-01-01T00:00:00Z"
_COORDINATES = "TIME LONGITUDE LATITUDE DEPTH"
_QC_FREE = "No QC applied"
_GLIDERS = "https://vocab.nerc.ac.uk/collection/L06/current/27/"  # "sub-surface gliders"
_ROLE_VOCABULARY = "https://vocab.nerc.ac.uk/collection/W08/current/"
_OG1_VOCABULARY = "https://vocab.nerc.ac.uk/collection/OG1/current/"
_FILL = -9999.9
_TIME_RANGE = (1e9, 4e9)  # OG1.0's valid_min and valid_max of TIME [s since 1970]


@dataclass(frozen=True)
class Og1Platform:
    """The glider an OG1 file describes (its platform variables).

    Attributes
    ----------
    serial_number : str
        ``PLATFORM_SERIAL_NUMBER``: the maker's prefix and number (``"unit_345"`` for a
        Slocum), or the glider's nickname where the number is not known.
    model : str
        ``PLATFORM_MODEL`` (for example ``"Teledyne Webb Research Slocum G2 glider"``).
    name : str
        ``PLATFORM_NAME``: the glider's nickname.
    wmo_identifier : str
        ``WMO_IDENTIFIER`` ("" if it has none, as a simulated glider).
    maker : str
        ``PLATFORM_MAKER``.
    depth_rating_m : int or None
        ``PLATFORM_DEPTH_RATING`` [m].
    """

    serial_number: str
    model: str
    name: str = ""
    wmo_identifier: str = ""
    maker: str = ""
    depth_rating_m: int | None = None


def _seconds(times) -> np.ndarray:
    """datetime64 -> float seconds since 1970 (NaN for NaT)."""
    t = np.asarray(times, dtype="datetime64[ns]")
    out = t.astype("int64").astype(float) / 1e9
    out[np.isnat(t)] = np.nan
    return out


def _stamp(t: np.datetime64) -> str:
    """OG1's date format, YYYYmmddTHHMMss."""
    return np.datetime_as_string(t.astype("datetime64[s]"), unit="s").replace(
        "-", "").replace(":", "")


@dataclass(frozen=True)
class _Rows:
    """The rows of N_MEASUREMENTS: the track's measurements and its GPS fixes, in time.
    A fix at the time of a measurement shares its row; any other fix has a row of its
    own, where the measured variables are missing (OG1 puts the GPS variables along
    N_MEASUREMENTS)."""

    time: np.ndarray  # (n_rows,) seconds since 1970
    measured: np.ndarray  # (n_track,) row of each measurement
    fixes: np.ndarray  # (n_fixes,) row of each fix

    @classmethod
    def of(cls, track: xr.Dataset) -> _Rows:
        t = _seconds(track["time"].values)
        fixes = (_seconds(track["time_gps"].values) if "time_gps" in track.coords
                 else np.zeros(0))
        extra = np.setdiff1d(fixes, t)
        time = np.concatenate([t, extra])
        order = np.argsort(time, kind="stable")
        rank = np.empty_like(order)
        rank[order] = np.arange(order.size)
        return cls(time[order], rank[:t.size], np.searchsorted(time[order], fixes))

    def spread(self, values, fill) -> np.ndarray:
        """Measurement values on the rows (``fill`` on the rows of fixes alone)."""
        values = np.asarray(values)
        out = np.full(self.time.size, fill, dtype=values.dtype)
        out[self.measured] = values
        return out

    def gps(self, values) -> np.ndarray:
        """The fixes' values on their rows, NaN elsewhere."""
        out = np.full(self.time.size, np.nan)
        out[self.fixes] = values
        return out


def og1_dataset(track: xr.Dataset, platform: Og1Platform, *, data_mode: str = "R",
                simulated: bool = False, attrs: Mapping | None = None) -> xr.Dataset:
    """The OG1.0 Dataset of a flight-data Dataset.

    Parameters
    ----------
    track : xarray.Dataset
        A flight-data Dataset (:mod:`hugsim.flightdata.variables`: ``time`` in UTC,
        ``latitude`` and ``longitude`` of every measurement, ``depth``, SI units,
        radians); its first measurement is the deployment.
    platform : Og1Platform
        The glider.
    data_mode : str
        The last part of the file's ``id`` (OG1: ``R`` real time, ``P`` provisional,
        ``D`` delayed mode); ``"simulated"`` for a hugsim run.
    simulated : bool
        Model output, not measurements: said in ``title``, ``summary``,
        ``processing_level``, ``source`` and the attribute ``simulated = 1``.
    attrs : mapping, optional
        Global attributes to add or override (a summary, contributors, a project).

    Raises
    ------
    FlightDataError
        If the track has no measurement, or lacks ``latitude``, ``longitude`` or
        ``depth`` (mandatory in OG1).
    """
    missing = [v for v in ("latitude", "longitude", "depth") if v not in track]
    if missing or not track.sizes.get("time"):
        raise FlightDataError(
            "an OG1 file needs measurements with a position: the flight data have "
            + (f"no {', '.join(missing)}" if missing else "no measurement"))
    time = np.asarray(track["time"].values, dtype="datetime64[ns]")
    seconds = _seconds(time)
    if not (_TIME_RANGE[0] <= np.nanmin(seconds) and np.nanmax(seconds) <= _TIME_RANGE[1]):
        raise FlightDataError(
            f"an OG1 file's TIME lies in {_TIME_RANGE[0]:g} .. {_TIME_RANGE[1]:g} s since "
            "1970 (2001-09-09 to 2096-10-02, OG1.0's valid_min and valid_max); these data "
            f"run from {np.datetime_as_string(time[0], unit='s')} to "
            f"{np.datetime_as_string(time[-1], unit='s')}")
    start = time[0]
    trajectory = f"{platform.serial_number}_{_stamp(start)}"
    dim = "N_MEASUREMENTS"
    measured = "modelResult" if simulated else "physicalMeasurement"
    rows = _Rows.of(track)
    fixes = "time_gps" in track.coords
    gps = {"TIME_GPS": rows.gps(_seconds(track["time_gps"].values) if fixes else []),
           **{k: rows.gps(track[v].values if fixes else [])
              for k, v in (("LATITUDE_GPS", "latitude_gps"),
                           ("LONGITUDE_GPS", "longitude_gps"))}}
    position = {name: np.where(np.isnan(gps[f"{axis}_GPS"]),
                               rows.spread(track[name].values.astype(float), np.nan),
                               gps[f"{axis}_GPS"])
                for name, axis in (("latitude", "LATITUDE"), ("longitude", "LONGITUDE"))}
    data: dict[str, tuple] = {
        "TIME": (dim, rows.time, {
            "long_name": "Time elapsed since 1970-01-01T00:00:00Z", "standard_name": "time",
            "calendar": "standard", "units": _EPOCH, "axis": "T", "_FillValue": -1.0,
            "valid_min": _TIME_RANGE[0], "valid_max": _TIME_RANGE[1],
            "coverage_content_type": "coordinate",
            "time_vocabulary": f"{_OG1_VOCABULARY}TIME/"}),
        "LATITUDE": _coordinate(position, "latitude", "Latitude north (WGS84)", "LAT"),
        "LONGITUDE": _coordinate(position, "longitude", "longitude of each measurement and "
                                 "GPS location", "LON"),
        "DEPTH": (dim, rows.spread(track["depth"].values.astype(float), np.nan), {
            "long_name": "Depth below surface of the water body", "standard_name": "depth",
            "units": "m", "positive": "down", "_FillValue": _FILL, "valid_min": 0.0,
            "valid_max": 10000.0, "coverage_content_type": "coordinate",
            "depth_vocabulary": f"{_OG1_VOCABULARY}DEPTH/"}),
    }
    data["TIME_GPS"] = (dim, gps["TIME_GPS"], {
        "long_name": "time of each GPS location", "standard_name": "time", "units": _EPOCH,
        "calendar": "standard", "coverage_content_type": measured,
        "_FillValue": -1.0, "valid_min": _TIME_RANGE[0], "valid_max": _TIME_RANGE[1]})
    for axis, units in (("LATITUDE", "degrees_north"), ("LONGITUDE", "degrees_east")):
        bound = 90.0 if axis == "LATITUDE" else 180.0
        data[f"{axis}_GPS"] = (dim, gps[f"{axis}_GPS"], {
            "long_name": f"{axis.lower()} of each GPS location",
            "standard_name": axis.lower(), "units": units, "_FillValue": _FILL,
            "coverage_content_type": measured,
            "valid_min": -bound, "valid_max": bound})
    for name in BY_NAME:
        var = BY_NAME[name]
        if name not in track or not var.og1_name or var.og1_name in data \
                or "time" not in track[name].dims:
            continue
        data[var.og1_name] = _geophysical(track[name].values, name, measured, rows)
    info = {
        "TRAJECTORY": ((), trajectory, {"cf_role": "trajectory_id",
                                        "long_name": "trajectory name"}),
        "WMO_IDENTIFIER": ((), platform.wmo_identifier, {"long_name": "wmo id"}),
        "PLATFORM_MODEL": ((), platform.model, {"long_name": "model of the glider",
                                                "platform_model_vocabulary": ""}),
        "PLATFORM_SERIAL_NUMBER": ((), platform.serial_number,
                                   {"long_name": "glider serial number"}),
        "PLATFORM_NAME": ((), platform.name or platform.serial_number,
                          {"long_name": "Local or nickname of the glider"}),
        "PLATFORM_MAKER": ((), platform.maker, {"long_name": "glider manufacturer"}),
        "DEPLOYMENT_TIME": ((), float(_seconds(time[:1])[0]), {
            "long_name": "date of deployment", "standard_name": "time",
            "calendar": "standard", "units": _EPOCH,
            "coverage_content_type": "referenceInformation"}),
        "DEPLOYMENT_LATITUDE": ((), _first(track["latitude"]), {
            "long_name": "latitude of deployment", "standard_name": "latitude",
            "units": "degrees_north", "coverage_content_type": "referenceInformation"}),
        "DEPLOYMENT_LONGITUDE": ((), _first(track["longitude"]), {
            "long_name": "longitude of deployment", "standard_name": "longitude",
            "units": "degrees_east", "coverage_content_type": "referenceInformation"}),
    }
    if platform.depth_rating_m is not None:
        info["PLATFORM_DEPTH_RATING"] = ((), np.int32(platform.depth_rating_m), {
            "long_name": "depth limit in meters of the glider for this mission",
            "convention": "positive value expected - e.g. 100m depth = 100"})
    ds = xr.Dataset({**data, **info})
    ds.attrs = _global_attrs(ds, track, platform, trajectory, data_mode, simulated)
    ds.attrs.update(attrs or {})
    for name in ds.variables:  # encode exactly as the attributes above say
        ds[name].encoding["_FillValue"] = ds[name].attrs.pop("_FillValue", None)
        if "units" in ds[name].attrs and ds[name].attrs["units"] == _EPOCH:
            ds[name].encoding["dtype"] = "float64"
    return ds


def _first(values: xr.DataArray) -> float:
    finite = values.values[np.isfinite(values.values)]
    return float(finite[0]) if finite.size else float("nan")


def _coordinate(position, name, long_name, vocabulary):
    north = name == "latitude"
    bound = 90.0 if north else 180.0
    return ("N_MEASUREMENTS", position[name], {
        "long_name": long_name, "standard_name": name,
        "units": "degrees_north" if north else "degrees_east", "axis": "Y" if north else "X",
        "_FillValue": _FILL, "valid_min": -bound, "valid_max": bound,
        "coverage_content_type": "coordinate",
        f"{name}_vocabulary": f"{_OG1_VOCABULARY}{vocabulary}/"})


def _geophysical(values: np.ndarray, name: str, coverage: str, rows: _Rows) -> tuple:
    """An OG1 geophysical variable (or PHASE, PROFILE_NUMBER) of the track's ``name``
    (``values``), of ACDD ``coverage_content_type`` ``coverage``, on ``rows``."""
    var = BY_NAME[name]
    attrs = {"long_name": var.long_name, "coordinates": _COORDINATES,
             "coverage_content_type": coverage}
    if var.standard_name:
        attrs["standard_name"] = var.standard_name
    if name == "segment":
        attrs.update(long_name="behavior of the glider at sea",
                     coverage_content_type="thematicClassification",
                     phase_vocabulary=PHASE_VOCABULARY,
                     flag_values=np.arange(len(PHASE_MEANINGS), dtype=np.int8),
                     flag_meanings=" ".join(PHASE_MEANINGS))
        # a row of a fix alone: the glider is at the surface
        return "N_MEASUREMENTS", rows.spread(values.astype(np.int8), SURFACING), attrs
    if name == "profile_number":
        attrs.update(units="1", coverage_content_type="auxiliaryInformation")
        numbers = rows.spread(values.astype(np.int32), -1)
        return "N_MEASUREMENTS", np.maximum.accumulate(np.maximum(numbers, 0)), attrs
    factor = UNIT_FACTORS[var.units][var.og1_units] if var.og1_units != var.units else 1.0
    converted = rows.spread(values.astype(float), np.nan) / factor
    if name == "heading":  # OG1 headings are compass degrees, 0 .. 360
        converted = np.mod(converted, 360.0)
    attrs.update(units=var.og1_units, _FillValue=np.nan,
                 vocabulary=(f"{_OG1_VOCABULARY}{var.og1_name}/"
                             if var.og1_name not in ("PUMPED_VOLUME", "BATTERY_POSITION",
                                                     "FIN") else
                             "hugsim extension (no OG1 vocabulary term)"))
    return "N_MEASUREMENTS", converted, attrs


def _global_attrs(ds, track, platform, trajectory, data_mode, simulated) -> dict:
    start, end = ds["TIME"].values[0], ds["TIME"].values[-1]
    what = "simulated glider trajectory (hugsim model output)" if simulated else \
        "glider trajectory"
    acdd = discovery_attrs(
        title=f"OceanGliders trajectory file: {what} of {platform.serial_number}",
        summary=track.attrs.get("summary", f"The {what} of the glider "
                                f"{platform.serial_number} in the OG1.0 format."),
        t=ds["TIME"].values - start,
        start_time=np.datetime64(int(round(start * 1e9)), "ns"),
        depth=ds["DEPTH"].values, latitude=ds["LATITUDE"].values,
        longitude=ds["LONGITUDE"].values)
    not_known = "not applicable: simulated data" if simulated else "unknown"
    attrs = {
        **acdd,
        "Conventions": OG1_CONVENTIONS,
        "featureType": "trajectory",
        "id": f"{trajectory}_{data_mode}",
        "platform": "sub-surface gliders",
        "platform_vocabulary": _GLIDERS,
        "rtqc_method": _QC_FREE,
        "start_date": _stamp(np.datetime64(int(round(start * 1e9)), "ns")),
        "date_created": acdd["date_created"].replace("-", "").replace(":", "").rstrip("Z"),
        "time_coverage_start": _stamp(np.datetime64(int(round(start * 1e9)), "ns")),
        "time_coverage_end": _stamp(np.datetime64(int(round(end * 1e9)), "ns")),
        "contributor_name": track.attrs.get("contributor_name", not_known),
        "contributor_email": track.attrs.get("contributor_email", not_known),
        "contributor_role": "Principal Investigator",
        "contributor_role_vocabulary": _ROLE_VOCABULARY,
        "contributing_institutions": track.attrs.get("contributing_institutions", not_known),
        "contributing_institutions_role": "Operator",
        "contributing_institutions_role_vocabulary": _ROLE_VOCABULARY,
        "source": f"hugsim {__version__} simulation" if simulated else
        track.attrs.get("source", "glider"),
        "history": track.attrs.get("history", ""),
    }
    if simulated:
        attrs["simulated"] = np.int8(1)
        attrs["comment"] = ("SIMULATED DATA: every value is hugsim model output, not a "
                            "measurement; the GPS fixes are the simulated positions at "
                            "the surfacings.")
    return attrs


def write_og1(track: xr.Dataset, path: str | Path, platform: Og1Platform, *,
              data_mode: str = "R", simulated: bool = False,
              attrs: Mapping | None = None) -> Path:
    """Write :func:`og1_dataset` of ``track`` to ``path`` (netCDF-4 by h5netcdf, with
    ``N_MEASUREMENTS`` unlimited as OG1 asks). The caller chooses where (for a result
    folder, inside :func:`hugsim.outputs.result_directory`)."""
    ds = og1_dataset(track, platform, data_mode=data_mode, simulated=simulated, attrs=attrs)
    return og1_to_netcdf(ds, path)


def og1_to_netcdf(ds: xr.Dataset, path: str | Path) -> Path:
    """Write an OG1 Dataset (:func:`og1_dataset`) as netCDF-4 (h5netcdf) with
    ``N_MEASUREMENTS`` unlimited, as OG1 asks."""
    path = Path(path)
    ds.to_netcdf(path, engine="h5netcdf", unlimited_dims=["N_MEASUREMENTS"])
    return path
