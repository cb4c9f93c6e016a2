"""Export a simulated run or mission to the glider community's formats: OceanGliders OG1.0.

A hugsim result (its ``run.nc``, or the Dataset of :meth:`hugsim.SimResult.to_xarray`)
becomes a flight-data Dataset (:mod:`hugsim.flightdata`: the variables a glider logs, in
SI units) and then an OG1.0 file (:func:`hugsim.flightdata.write_og1`), marked as
simulated throughout. What goes where:

* ``TIME`` is the run's start time plus its times; ``LATITUDE`` and ``LONGITUDE`` its
  track on the WGS84 ellipsoid; ``DEPTH`` and ``PRES`` (TEOS-10, gsw) its depth;
  ``PITCH``, ``ROLL`` and ``HEADING`` its Euler angles (a longitudinal run flies north,
  wings level).
* ``PHASE``: a mission's own phases (descent, ascent, inflection, propelled, surface;
  ``drift`` has no OG1 term and is ``unknown``); a plain run's are found from its depth
  as for measured data (:func:`hugsim.flightdata.label_segments`), and are ``propelled``
  wherever its main thruster pushes. ``PROFILE_NUMBER`` counts the dives and climbs.
* ``TIME_GPS``, ``LATITUDE_GPS``, ``LONGITUDE_GPS``: one fix at the end of each
  surfacing (where a glider gets its fix before it dives), at the simulated position.
* ``PUMPED_VOLUME`` is the buoyancy change over rho g (rho in situ where the run has a
  water column), ``BATTERY_POSITION`` the moving-mass shift, ``FIN`` the rudder: the
  actuators' states where the run models them, else the commands.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import xarray as xr

from .checks import shown
from .environment import Place
from .errors import UserError
from .flightdata.og1_writer import Og1Platform, og1_dataset, og1_to_netcdf
from .flightdata.segments import depth_rate, label_segments
from .flightdata.variables import (
    ASCENT,
    DESCENT,
    INFLECTION,
    PROPELLED,
    SURFACING,
    UNKNOWN,
    flight_dataset,
    pressure_from_depth,
)
from .limits import check_declared_input
from .outputs import file_name_part, file_sha256, result_file

__all__ = ["MISSION_PHASES_OG1", "OG1_FILE", "export_og1", "og1_of_run", "run_track"]

#: The kind of file an export writes (:func:`hugsim.outputs.result_file`).
OG1_FILE = "OG1 file"

#: OG1 PHASE of each mission phase (hugsim.mission.PHASES).
MISSION_PHASES_OG1 = {"descent": DESCENT, "ascent": ASCENT, "inflection": INFLECTION,
                      "propelled": PROPELLED, "surface": SURFACING, "drift": UNKNOWN}


def _place(ds: xr.Dataset, start_time, latitude_deg, longitude_deg) -> Place:
    """The run's own start time and position, or the ones given for a run that has none
    (a given value that contradicts the run's is an error)."""
    given = {"start_time": start_time, "start_latitude_deg": latitude_deg,
             "start_longitude_deg": longitude_deg}
    table = {}
    for key, value in given.items():
        own = ds.attrs.get(key)
        if own is not None and value is not None and str(value) != str(own) and \
                not (key != "start_time" and float(value) == float(own)):
            raise UserError(f"the run already has {key} = {own}; {value} given")
        table[key] = own if own is not None else value
    absent = [k for k, v in table.items() if v is None]
    if absent:
        flags = ", ".join("--" + k.replace("_deg", "").replace("_", "-") for k in absent)
        raise UserError(f"an OG1 file needs a time and a position, and the run has no "
                        f"{', '.join(absent)}: set them in its scenario or mission, or "
                        f"give {flags}")
    return Place.from_table({k: (str(v) if k == "start_time" else float(v))
                             for k, v in table.items()}, "run")


def _column(ds, *names):
    for name in names:
        if name in ds:
            return ds[name].values.astype(float)
    return None


def _phases(ds: xr.Dataset, t: np.ndarray, depth: np.ndarray):
    """OG1 PHASE and PROFILE_NUMBER of a run: the mission's phases where it has them;
    else those found from the depth as for measured data, with every sample where the
    main thruster pushes (the thrust the vehicle felt: its actuator state, else the
    command) ``propelled``."""
    if "phase" not in ds:
        segment, profile = label_segments(t, depth, depth_rate(t, depth))
        thrust = _column(ds, "thrust_actual", "input_thrust")
        if thrust is not None:
            segment = np.where(thrust > 0.0, np.int8(PROPELLED), segment)
        return segment, profile
    meanings = ds["phase"].attrs["flag_meanings"].split()
    codes = np.array([MISSION_PHASES_OG1[m] for m in meanings], dtype=np.int8)
    segment = codes[ds["phase"].values.astype(int)]
    core = np.isin(segment, (DESCENT, ASCENT))
    begins = core & ~np.concatenate(([False], core[:-1] & (segment[1:] == segment[:-1])))
    return segment, np.cumsum(begins).astype(np.int32)


def _fixes(segment) -> np.ndarray:
    """The rows of the GPS fixes: the last sample of each surfacing."""
    surface = segment == SURFACING
    return np.flatnonzero(surface & ~np.concatenate((surface[1:], [False])))


def run_track(ds: xr.Dataset, *, start_time=None, latitude_deg=None,
              longitude_deg=None) -> xr.Dataset:
    """The flight-data Dataset of a hugsim run Dataset (see the module's description).

    Parameters
    ----------
    ds : xarray.Dataset
        A run's Dataset, as ``run.nc`` holds it (opened with ``decode_times=False``) or
        as :meth:`hugsim.SimResult.to_xarray` returns it.
    start_time, latitude_deg, longitude_deg
        The start time (ISO 8601, UTC) and position of a run that has none.
    """
    place = _place(ds, start_time, latitude_deg, longitude_deg)
    t = np.asarray(ds["time"].values, dtype=float)
    x = _column(ds, "x")
    y = _column(ds, "y")
    y = np.zeros_like(x) if y is None else y
    lat, lon = (_column(ds, "latitude"), _column(ds, "longitude")) if "latitude" in ds \
        else place.geodetic(x, y)
    depth = ds["depth"].values.astype(float)
    pressure = _column(ds, "pressure")
    density = _column(ds, "sea_water_density")
    water_density, gravity = _run_environment(ds)
    rho = density if density is not None else water_density
    g = float(ds.attrs.get("gravity_ms2", gravity))
    zeros = np.zeros_like(t)
    columns = {
        "depth": depth,
        "pressure": pressure * 1e4 if pressure is not None else
        pressure_from_depth(depth, float(np.nanmean(lat))),
        "latitude": lat, "longitude": lon,
        "pitch": ds["theta"].values.astype(float),
        "roll": _column(ds, "phi") if "phi" in ds else zeros,
        "heading": np.mod(_column(ds, "psi"), 2 * np.pi) if "psi" in ds else zeros,
        "depth_rate": depth_rate(t, depth),
    }
    buoyancy = _column(ds, "buoyancy_change_actual", "input_buoyancy_change")
    if buoyancy is not None:
        columns["pumped_volume"] = buoyancy / (rho * g)
    for name, sources in (("battery_position", ("mass_shift_actual", "input_mass_shift")),
                          ("fin", ("rudder_actual", "input_rudder"))):
        values = _column(ds, *sources)
        if values is not None:
            columns[name] = values
    if density is not None:
        columns["density"] = density
    columns["segment"], columns["profile_number"] = _phases(ds, t, depth)
    fixes = _fixes(columns["segment"])
    time_s = int(place.start_time.astype("int64")) / 1e9 + t
    gps = {"time_s": time_s[fixes], "latitude_gps": lat[fixes], "longitude_gps": lon[fixes]}
    summary = (f"{ds.attrs.get('summary', 'A simulated glider flight.')} Exported as an "
               "OceanGliders OG1.0 trajectory: the GPS variables are the simulated "
               "positions at the end of each surfacing.")
    return flight_dataset(time_s, columns, gps, {"summary": summary,
                                               "history": ds.attrs.get("history", "")})


def _run_environment(ds: xr.Dataset) -> tuple[float, float]:
    """The run's water density [kg/m^3] and gravity [m/s^2] from its vehicle's parameters
    (the attribute ``vehicle_parameters_json``), or a UserError naming the attribute."""
    text = ds.attrs.get("vehicle_parameters_json")
    try:
        env = json.loads(text)["environment"]
        values = float(env["water_density_kgm3"]), float(env["gravity_ms2"])
    except (TypeError, ValueError, KeyError) as exc:
        raise UserError(f"the run file's attribute vehicle_parameters_json = "
                        f"{shown(text)} is not the JSON of a hugsim vehicle with its "
                        f"[environment] ({type(exc).__name__}: {exc})") from None
    if not all(np.isfinite(values)) or min(values) <= 0:
        raise UserError(f"the run file's vehicle_parameters_json gives water density and "
                        f"gravity {values}: both must be positive numbers")
    return values


def og1_of_run(ds: xr.Dataset, *, start_time=None, latitude_deg=None,
               longitude_deg=None) -> xr.Dataset:
    """The OG1.0 Dataset of a hugsim run Dataset (:func:`run_track`, then
    :func:`hugsim.flightdata.og1_dataset`), marked as simulated; the platform is the
    vehicle, by its name."""
    track = run_track(ds, start_time=start_time, latitude_deg=latitude_deg,
                      longitude_deg=longitude_deg)
    vehicle = ds.attrs["vehicle"]
    platform = Og1Platform(serial_number=vehicle, name=vehicle,
                           model=f"hugsim vehicle {vehicle} (simulated)",
                           maker="none (simulated vehicle)")
    return og1_dataset(track, platform, data_mode="simulated", simulated=True)


def _run_file(source: Path) -> Path:
    path = source / "run.nc" if source.is_dir() else source
    if not path.is_file():
        raise UserError(f"{source}: not a hugsim run file nor a folder with a run.nc")
    return path


def export_og1(source: str | Path, output: str | Path | None = None, *, start_time=None,
               latitude_deg=None, longitude_deg=None, force: bool = False) -> Path:
    """Write the OG1.0 file of a hugsim run or mission.

    Parameters
    ----------
    source
        A run's ``run.nc``, or the folder ``hugsim run`` or ``hugsim mission`` wrote.
    output
        The file to write; by default the OG1 file name ``<id>.nc`` in the current
        folder (the id made one safe file name: :func:`hugsim.outputs.file_name_part`).
        An existing file is replaced only if hugsim exported it and nobody changed it
        since, and a default name only by an export of the same run file (two runs of one
        vehicle from one start time share an id); ``force`` replaces it whatever it is.
        The new file appears whole or not at all (:func:`hugsim.outputs.result_file`).
    start_time, latitude_deg, longitude_deg
        For a run without a start time or position (see :func:`run_track`).

    Returns
    -------
    Path
        The file written.
    """
    path = _run_file(Path(source))
    try:
        with xr.open_dataset(path, engine="h5netcdf", decode_times=False) as ds:
            check_declared_input(ds, path)  # (its message names the file)
            try:
                og1 = og1_of_run(ds.load(), start_time=start_time,
                                 latitude_deg=latitude_deg, longitude_deg=longitude_deg)
            except UserError as exc:  # what the file holds, or what the options add to it
                raise UserError(f"{path}: {exc}") from None
    except (OSError, KeyError) as exc:
        raise UserError(f"{path}: not a hugsim run file ({exc})") from None
    if output is not None:
        out, source_id = Path(output), None
    else:  # a name derived from the data: one safe component, kept for this run file
        out, source_id = Path(f"{file_name_part(og1.attrs['id'])}.nc"), file_sha256(path)
    with result_file(out, kind=OG1_FILE, force=force, source=source_id,
                     source_label=str(path)) as staged:
        og1_to_netcdf(og1, staged)
    return out
