"""Where and when a run starts: the origin of its NED track on the Earth and of its clock.

A run is simulated in a local north-east-down frame (metres) and on a clock that starts at
zero. A :class:`Place` puts that origin at a geodetic (WGS84) latitude and longitude and
at a UTC instant, so that results can be written with real positions and times and so that
gravity can be taken at the right latitude. Both are optional: a run at no place and no date
is still a valid run.

Positions are converted with pymap3d: pure Python, vectorised over numpy arrays, with no
compiled dependency, the WGS84 ellipsoid by default, and maintained by the geospatial Python
community. pyproj would bring the PROJ C library for what is here one local conversion.

The conversion treats the NED track as lying in the tangent plane at the origin (the origin
is at height 0): a point ``(n, e, d)`` is the point of space at those Cartesian offsets, and
its latitude and longitude are those of the foot of its ellipsoid normal. Against the
distance along the surface, a leg of length ``d`` on a sphere of radius ``R`` comes out short
by ``d - R atan(d / R) ~ d**3 / (3 R**2)``: about 1 cm at 10 km, 1 m at 50 km and 8 m at
100 km (the tests measure this on WGS84). A depth given with a position is taken along the
origin's vertical, which shifts the latitude by about ``n d / R`` of arc (1.6 m 10 km away
at 1 km depth); pass ``down_m = 0`` to map a track onto the surface.

Times are UTC to the microsecond; epoch seconds ignore leap seconds, as POSIX time and the
CF ``standard`` calendar do.
"""

from __future__ import annotations

import datetime as dt
from collections.abc import Mapping
from dataclasses import dataclass

import gsw
import numpy as np
import pymap3d

from ..checks import finite_float, shown
from .errors import EnvironmentConfigError

_WGS84 = pymap3d.Ellipsoid.from_name("wgs84")
_EXAMPLE = "'2014-09-01T10:00:00Z'"
_UTC = dt.UTC
# datetime64[ns] holds 1677-09-21 to 2262-04-11; whole years inside that span
_EARLIEST = dt.datetime(1678, 1, 1, tzinfo=_UTC)
_LATEST = dt.datetime(2262, 1, 1, tzinfo=_UTC)


def _start_time(field: str, value) -> np.datetime64 | None:
    """A TOML string or datetime as a UTC ``datetime64[ns]``; a naive time is an error."""
    if value is None:
        return None
    moment = value
    if isinstance(value, str):
        try:
            moment = dt.datetime.fromisoformat(value)
        except ValueError:
            raise EnvironmentConfigError(
                f"{field} = {shown(value)} is not an ISO 8601 UTC time (e.g. {_EXAMPLE})"
            ) from None
    # a TOML date or time alone is a datetime.date or datetime.time: not an instant
    if not isinstance(moment, dt.datetime):
        raise EnvironmentConfigError(
            f"{field} = {shown(value)} must be an ISO 8601 UTC time, as a string or a TOML "
            f"datetime (e.g. {_EXAMPLE})"
        )
    if moment.utcoffset() is None:
        # the computer's time zone is no property of the run: ask rather than guess
        raise EnvironmentConfigError(
            f"{field} = {shown(value)} has no time zone: give it in UTC, e.g. {_EXAMPLE}, "
            "or with an offset such as '+02:00'"
        )
    if not _EARLIEST <= moment < _LATEST:
        raise EnvironmentConfigError(
            f"{field} = {shown(value)} must be within the years 1678 to 2261"
        )
    utc = moment.astimezone(_UTC).replace(tzinfo=None)
    return np.datetime64(utc, "ns")


def _latitude(field: str, value) -> float | None:
    if value is None:
        return None
    number = finite_float(value)
    if number is None or not -90.0 <= number <= 90.0:
        raise EnvironmentConfigError(f"{field} = {shown(value)} must be within -90 to 90")
    return number


def _longitude(field: str, value) -> float | None:
    """Longitude in [-180, 360), as east longitudes 0-360 are common; kept in [-180, 180)."""
    if value is None:
        return None
    number = finite_float(value)
    if number is None or not -180.0 <= number < 360.0:
        raise EnvironmentConfigError(
            f"{field} = {shown(value)} must be within -180 to 360 (360 excluded)"
        )
    return number - 360.0 if number >= 180.0 else number


@dataclass(frozen=True)
class Place:
    """Where and when a run starts: the origin of its NED track and of its clock.

    Attributes
    ----------
    start_time : numpy.datetime64 or None
        UTC instant of ``t = 0``, ``datetime64[ns]``; None: a run at no date.
    latitude_deg, longitude_deg : float or None
        Geodetic (WGS84) latitude and longitude of the NED origin, both or neither;
        longitude in [-180, 180).
    """

    start_time: np.datetime64 | None = None
    latitude_deg: float | None = None
    longitude_deg: float | None = None

    def __post_init__(self):
        if (self.latitude_deg is None) != (self.longitude_deg is None):
            raise EnvironmentConfigError(
                f"Place: latitude_deg = {shown(self.latitude_deg)} and longitude_deg = "
                f"{shown(self.longitude_deg)} must be given both or neither"
            )
        if self.start_time is not None and not isinstance(self.start_time, np.datetime64):
            raise EnvironmentConfigError(
                f"Place: start_time = {shown(self.start_time)} must be a numpy.datetime64"
            )
        # frozen: normalise through object.__setattr__
        object.__setattr__(self, "latitude_deg", _latitude("Place.latitude_deg",
                                                           self.latitude_deg))
        object.__setattr__(self, "longitude_deg", _longitude("Place.longitude_deg",
                                                             self.longitude_deg))
        if self.start_time is not None:
            object.__setattr__(self, "start_time", self.start_time.astype("datetime64[ns]"))

    @classmethod
    def from_table(cls, table: Mapping, where: str) -> Place:
        """The place of ``table``'s ``start_time``, ``start_latitude_deg`` and
        ``start_longitude_deg`` (other keys are the caller's); errors name ``where.key``."""
        lat_key, lon_key = f"{where}.start_latitude_deg", f"{where}.start_longitude_deg"
        latitude = _latitude(lat_key, table.get("start_latitude_deg"))
        longitude = _longitude(lon_key, table.get("start_longitude_deg"))
        if (latitude is None) != (longitude is None):
            given, missing = (lat_key, lon_key) if longitude is None else (lon_key, lat_key)
            value = table.get(given.rsplit(".", 1)[1])
            raise EnvironmentConfigError(
                f"{given} = {shown(value)} is given without "
                f"{missing.rsplit('.', 1)[1]}: give both or neither")
        start = _start_time(f"{where}.start_time", table.get("start_time"))
        return cls(start_time=start, latitude_deg=latitude, longitude_deg=longitude)

    @property
    def located(self) -> bool:
        """Whether the origin has a latitude and a longitude."""
        return self.latitude_deg is not None

    @property
    def dated(self) -> bool:
        """Whether the run has a start time."""
        return self.start_time is not None

    def _need(self, what: str, dated: bool = False) -> None:
        if dated and not self.dated:
            raise EnvironmentConfigError(
                f"{what} needs a date, and this run has none: set start_time (e.g. {_EXAMPLE})"
            )
        if not dated and not self.located:
            raise EnvironmentConfigError(
                f"{what} needs a position, and this run has none: set start_latitude_deg and "
                "start_longitude_deg"
            )

    def epoch_seconds(self, t_s) -> np.ndarray:
        """Seconds since 1970-01-01T00:00:00Z (float64) of run times ``t_s`` (s)."""
        self._need("epoch_seconds", dated=True)
        ns = int(self.start_time.astype("int64"))
        # whole seconds apart, so the fraction is not lost against ~1.4e9 s
        whole, part = divmod(ns, 10**9)
        return np.asarray(float(whole) + (part * 1e-9 + np.asarray(t_s, dtype=np.float64)))

    def geodetic(self, north_m, east_m, down_m=0.0) -> tuple[np.ndarray, np.ndarray]:
        """(latitude_deg, longitude_deg) of NED positions (m) relative to the origin.

        Vectorised over broadcastable arrays; longitudes in [-180, 180). Heights are
        dropped: depth is reported on its own.
        """
        self._need("geodetic")
        lat0, lon0 = self.latitude_deg, self.longitude_deg
        lat, lon, _ = pymap3d.ned2geodetic(north_m, east_m, down_m, lat0, lon0, 0.0,
                                           ell=_WGS84, deg=True)
        # pymap3d's round trip of the origin is off by ~1e-14 deg: cancel it so that
        # (0, 0, 0) is exactly the origin and small offsets keep their digits
        lat_o, lon_o, _ = pymap3d.ned2geodetic(0.0, 0.0, 0.0, lat0, lon0, 0.0,
                                               ell=_WGS84, deg=True)
        lat = lat0 + (np.asarray(lat, dtype=np.float64) - lat_o)
        lon = lon0 + (np.asarray(lon, dtype=np.float64) - lon_o)
        lon = np.where(lon >= 180.0, lon - 360.0, np.where(lon < -180.0, lon + 360.0, lon))
        return np.asarray(lat), lon

    def gravity_ms2(self, pressure_dbar=0.0) -> float | np.ndarray:
        """Gravity (m/s^2) at the origin's latitude and sea pressure ``pressure_dbar``
        (TEOS-10, ``gsw.grav``)."""
        self._need("gravity_ms2")
        g = gsw.grav(self.latitude_deg, pressure_dbar)
        return float(g) if np.ndim(g) == 0 else np.asarray(g)

    def to_attrs(self) -> dict:
        """The given fields as result-file attributes, in the form :meth:`from_table` reads."""
        attrs = {}
        if self.dated:
            fraction = int(self.start_time.astype("int64")) % 10**9
            unit = "s" if fraction == 0 else "us" if fraction % 1000 == 0 else "ns"
            attrs["start_time"] = np.datetime_as_string(self.start_time, unit=unit) + "Z"
        if self.located:
            attrs["start_latitude_deg"] = self.latitude_deg
            attrs["start_longitude_deg"] = self.longitude_deg
        return attrs


__all__ = ["Place"]
