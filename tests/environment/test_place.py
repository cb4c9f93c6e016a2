"""Tests of hugsim.environment.place: positions against WGS84 geometry computed here from
the ellipsoid's radii of curvature (not by pymap3d), times against Python's datetime and a
netCDF round trip, gravity against Somigliana's normal gravity."""

from __future__ import annotations

import math
import re
import tomllib
from datetime import UTC, datetime

import gsw
import numpy as np
import pytest
import xarray as xr
from scipy.integrate import quad
from scipy.optimize import brentq

from hugsim.environment.errors import EnvironmentConfigError
from hugsim.environment.place import Place

A = 6378137.0  # WGS84 semi-major axis, m
F = 1 / 298.257223563
E2 = F * (2 - F)
R_MEAN = 6371008.8  # mean Earth radius, m


def meridian_radius(phi):
    return A * (1 - E2) / (1 - E2 * math.sin(phi) ** 2) ** 1.5


def normal_radius(phi):
    return A / math.sqrt(1 - E2 * math.sin(phi) ** 2)


def meridian_arc(phi0, phi):
    """Length (m) of the WGS84 meridian from latitude phi0 to phi (rad)."""
    return quad(meridian_radius, phi0, phi, epsabs=1e-7, epsrel=1e-13)[0]


def place(lat=60.0, lon=10.0):
    return Place.from_table({"start_latitude_deg": lat, "start_longitude_deg": lon}, "scenario")


def north_shortfall(d, lat0=60.0):
    """How much shorter (m) the meridian arc to the latitude reached is than ``d``."""
    lat, _ = place(lat0).geodetic(d, 0.0)
    return d - meridian_arc(math.radians(lat0), math.radians(float(lat)))


# --- positions ------------------------------------------------------------------------


def test_ten_km_north_reaches_the_geodesic_latitude():
    phi0 = math.radians(60.0)
    truth = brentq(lambda phi: meridian_arc(phi0, phi) - 10_000.0, phi0, phi0 + 0.01,
                   xtol=1e-15)
    lat, _ = place(60.0, 123.0).geodetic(10_000.0, 0.0)
    error_m = abs(math.radians(float(lat)) - truth) * meridian_radius(truth)
    assert error_m < 1.0
    # and it is the tangent-plane shortfall, not zero: the conversion is not a surface one
    assert 0.005 < error_m < 0.02


@pytest.mark.parametrize("d", [10e3, 50e3, 100e3])
def test_tangent_plane_error_scales_as_d_cubed(d):
    ratio = north_shortfall(d) / (d**3 / (3 * R_MEAN**2))
    assert 0.5 < ratio < 2.0


def test_ten_km_east_against_the_parallel():
    lat0, lon0, d = 60.0, 10.0, 10_000.0
    lat, lon = place(lat0, lon0).geodetic(0.0, d)
    p0 = normal_radius(math.radians(lat0)) * math.cos(math.radians(lat0))
    along_parallel = p0 * math.radians(float(lon) - lon0)
    # the east offset turns about the polar axis at radius p0: dlambda = atan(d / p0),
    # so the parallel arc falls short by d - p0 atan(d / p0), below d**3 / (3 p0**2)
    shortfall = d - along_parallel
    assert 0.0 < shortfall <= d**3 / (3 * p0**2)
    assert shortfall == pytest.approx(d - p0 * math.atan(d / p0), abs=1e-6)
    # a straight line east leaves the parallel towards the equator
    assert lat < lat0


def test_origin_is_exact_and_one_metre_matches_the_radii_of_curvature():
    lat0, lon0 = 60.0, 10.0
    here = place(lat0, lon0)
    lat, lon = here.geodetic(0.0, 0.0)
    assert (float(lat), float(lon)) == (lat0, lon0)
    phi = math.radians(lat0)
    lat, _ = here.geodetic(1.0, 0.0)
    assert math.radians(float(lat) - lat0) == pytest.approx(1 / meridian_radius(phi), rel=1e-6)
    _, lon = here.geodetic(0.0, 1.0)
    expected = 1 / (normal_radius(phi) * math.cos(phi))
    assert math.radians(float(lon) - lon0) == pytest.approx(expected, rel=1e-6)


def test_geodetic_is_vectorised_and_wraps_longitude():
    north = np.array([0.0, 1000.0, -2000.0])
    lat, lon = place(-30.0, 179.99).geodetic(north, 5000.0, np.zeros(3))
    assert isinstance(lat, np.ndarray) and isinstance(lon, np.ndarray)
    assert lat.shape == lon.shape == (3,)
    assert place().geodetic(1.0, 1.0)[0].shape == ()
    # 5 km east of 179.99 E at 30 S crosses the antimeridian
    assert np.all(lon < -179.9)
    assert np.all((lon >= -180.0) & (lon < 180.0))
    assert lat[1] > -30.0 > lat[2]


def test_longitude_is_stored_in_minus_180_to_180():
    assert place(0.0, 350.0).longitude_deg == -10.0
    assert place(0.0, 180.0).longitude_deg == -180.0
    assert place(0.0, -180.0).longitude_deg == -180.0


# --- times ----------------------------------------------------------------------------

START_EPOCH = datetime(2014, 9, 1, 10, tzinfo=UTC).timestamp()


def dated(start_time) -> Place:
    return Place.from_table({"start_time": start_time, "other_key": 1}, "scenario")


@pytest.mark.parametrize("start_time", [
    "2014-09-01T10:00:00Z",
    "2014-09-01T12:00:00+02:00",
    "2014-09-01T05:30:00-04:30",
    tomllib.loads("t = 2014-09-01T10:00:00Z")["t"],
    tomllib.loads("t = 2014-09-01T12:00:00+02:00")["t"],
])
def test_epoch_seconds_of_the_start(start_time):
    here = dated(start_time)
    assert here.start_time == np.datetime64("2014-09-01T10:00:00", "ns")
    assert here.start_time.dtype == np.dtype("datetime64[ns]")
    assert float(here.epoch_seconds(0.0)) == START_EPOCH


def test_epoch_seconds_is_float64_and_vectorised():
    seconds = dated("2014-09-01T10:00:00.25Z").epoch_seconds([0.0, 1.5])
    assert seconds.dtype == np.float64
    np.testing.assert_array_equal(seconds, START_EPOCH + np.array([0.25, 1.75]))


def test_epoch_seconds_survive_netcdf(tmp_path):
    here = dated("2014-09-01T10:00:00Z")
    t = np.array([0.0, 0.5, 3600.25, 30 * 86400 + 123e-6])
    units = {"units": "seconds since 1970-01-01T00:00:00Z", "calendar": "standard"}
    ds = xr.Dataset({"v": ("time", np.arange(t.size, dtype=float))},
                    coords={"time": ("time", here.epoch_seconds(t), units)})
    path = tmp_path / "run.nc"
    ds.to_netcdf(path, engine="h5netcdf")
    with xr.open_dataset(path, engine="h5netcdf") as back:
        times = back["time"].values
    assert np.issubdtype(times.dtype, np.datetime64)
    expected = np.datetime64("2014-09-01T10:00:00", "ns") + np.round(t * 1e9).astype(
        "timedelta64[ns]")
    off_us = np.abs((times.astype("datetime64[ns]") - expected) / np.timedelta64(1, "us"))
    assert off_us.max() <= 1.0


# --- gravity --------------------------------------------------------------------------


def somigliana(lat_deg):
    s2 = math.sin(math.radians(lat_deg)) ** 2
    return 9.7803253359 * (1 + 0.00193185265241 * s2) / math.sqrt(1 - E2 * s2)


@pytest.mark.parametrize("lat", [-90.0, -33.0, 0.0, 45.0, 60.0, 90.0])
def test_gravity_is_gsw_grav(lat):
    here = place(lat, 0.0)
    assert here.gravity_ms2() == gsw.grav(lat, 0.0)
    assert here.gravity_ms2() == pytest.approx(somigliana(lat), abs=1e-4)
    p = np.array([0.0, 500.0, 1000.0])
    np.testing.assert_array_equal(here.gravity_ms2(p), gsw.grav(lat, p))


def test_gravity_at_the_equator_and_poles():
    assert place(0.0).gravity_ms2() == pytest.approx(9.780, abs=1e-3)
    assert place(90.0).gravity_ms2() == pytest.approx(9.832, abs=1e-3)
    assert place(-90.0).gravity_ms2() == pytest.approx(9.832, abs=1e-3)


# --- bad inputs -----------------------------------------------------------------------

LON = {"start_longitude_deg": 10.0}
LAT = {"start_latitude_deg": 60.0}


@pytest.mark.parametrize("table, shown_as", [
    ({"start_time": "yesterday"}, "scenario.start_time = 'yesterday'"),
    ({"start_time": "2014-13-01T00:00:00Z"}, "scenario.start_time = '2014-13-01T00:00:00Z'"),
    ({"start_time": 12}, "scenario.start_time = 12"),
    ({"start_time": "2014-09-01T10:00:00"}, "scenario.start_time = '2014-09-01T10:00:00'"),
    ({"start_time": tomllib.loads("t = 2014-09-01T10:00:00")["t"]}, "scenario.start_time = "),
    ({"start_time": tomllib.loads("t = 2014-09-01")["t"]}, "scenario.start_time = "),
    ({"start_time": "9999-01-01T00:00:00Z"}, "scenario.start_time = '9999-01-01T00:00:00Z'"),
    ({"start_latitude_deg": 95.0, **LON}, "scenario.start_latitude_deg = 95.0"),
    ({"start_latitude_deg": -91, **LON}, "scenario.start_latitude_deg = -91"),
    ({"start_latitude_deg": "54", **LON}, "scenario.start_latitude_deg = '54'"),
    ({"start_latitude_deg": True, **LON}, "scenario.start_latitude_deg = True"),
    ({"start_latitude_deg": math.nan, **LON}, "scenario.start_latitude_deg = nan"),
    ({"start_longitude_deg": 400, **LAT}, "scenario.start_longitude_deg = 400"),
    ({"start_longitude_deg": 360.0, **LAT}, "scenario.start_longitude_deg = 360.0"),
    ({"start_longitude_deg": -180.5, **LAT}, "scenario.start_longitude_deg = -180.5"),
    (LAT, "scenario.start_latitude_deg = 60.0 is given without start_longitude_deg"),
    (LON, "scenario.start_longitude_deg = 10.0 is given without start_latitude_deg"),
])
def test_bad_inputs_name_the_field_and_value(table, shown_as):
    with pytest.raises(EnvironmentConfigError, match=re.escape(shown_as)) as info:
        Place.from_table(table, "scenario")
    # and says what is allowed
    assert any(word in str(info.value) for word in ("must", "give", "e.g."))


@pytest.mark.parametrize("value, allowed", [
    ("2014-09-01T10:00:00", "no time zone"),
    (tomllib.loads("t = 2014-09-01T10:00:00")["t"], "no time zone"),
    ("yesterday", "is not an ISO 8601 UTC time (e.g. '2014-09-01T10:00:00Z')"),
])
def test_a_time_without_a_zone_asks_for_utc(value, allowed):
    with pytest.raises(EnvironmentConfigError, match=re.escape(allowed)):
        dated(value)


@pytest.mark.parametrize("call, needs", [
    (lambda p: p.epoch_seconds(0.0), "start_time"),
    (lambda p: p.geodetic(0.0, 0.0), "start_latitude_deg"),
    (lambda p: p.gravity_ms2(), "start_latitude_deg"),
])
def test_what_is_not_given_cannot_be_used(call, needs):
    for here in (Place(), Place.from_table({}, "scenario")):
        with pytest.raises(EnvironmentConfigError, match=needs):
            call(here)
    # a date does not give a position, nor a position a date
    other = dated("2014-09-01T10:00:00Z") if needs != "start_time" else place()
    with pytest.raises(EnvironmentConfigError, match=needs):
        call(other)


def test_direct_construction_is_checked_too():
    with pytest.raises(EnvironmentConfigError, match="both or neither"):
        Place(latitude_deg=60.0)
    with pytest.raises(EnvironmentConfigError, match="latitude_deg = 95"):
        Place(latitude_deg=95.0, longitude_deg=0.0)
    with pytest.raises(EnvironmentConfigError, match="start_time = '2014"):
        Place(start_time="2014-09-01T10:00:00Z")
    assert Place(np.datetime64("2014-09-01T10:00", "m")).start_time.dtype == "datetime64[ns]"


# --- result-file attributes -----------------------------------------------------------


@pytest.mark.parametrize("table", [
    {},
    {"start_time": "2014-09-01T10:00:00Z"},
    {"start_time": "2014-09-01T10:00:00.000123Z"},
    {"start_latitude_deg": -33.9, "start_longitude_deg": 18.4},
    {"start_time": "2014-09-01T12:00:00+02:00", "start_latitude_deg": 60.0,
     "start_longitude_deg": 350.0},
])
def test_to_attrs_round_trips(table):
    here = Place.from_table(table, "scenario")
    attrs = here.to_attrs()
    assert set(attrs) == set(table)
    assert Place.from_table(attrs, "results") == here


def test_to_attrs_writes_utc():
    attrs = Place.from_table({"start_time": "2014-09-01T12:00:00+02:00", **LAT, **LON},
                             "scenario").to_attrs()
    assert attrs == {"start_time": "2014-09-01T10:00:00Z", "start_latitude_deg": 60.0,
                     "start_longitude_deg": 10.0}
