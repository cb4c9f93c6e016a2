"""What an identification fits to: the samples of a flight kept by the masks, split into
a training and a held-out part.

Masks (:class:`Masks`) leave out what a steady flight model cannot describe: the samples
near the surface (waves, the glider's own surfacing), at small pitch (inflections, where
the pump and the battery move and the glider is far from a steady glide), samples
without the variables the fit needs, and every segment but the dives and climbs (a
propelled leg's thrust is not in the flight data). The split
(:func:`split`) is by time (the first ``fraction`` of the record trains, the rest is held
out) or by profile (the first ``fraction`` of the profiles).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import xarray as xr

from ..checks import shown
from ..errors import UserError
from ..flightdata import ASCENT, DESCENT, PHASE_MEANINGS
from ..flightdata.variables import BY_NAME

__all__ = ["NEEDED", "IdentificationError", "Masks", "Split", "split"]

#: The flight-data variables every identification needs.
NEEDED = ("depth", "depth_rate", "pitch", "pumped_volume", "battery_position", "density",
          "pressure")


class IdentificationError(UserError):
    """A bad identification set-up: the message names the field, the value and what is
    allowed."""


@dataclass(frozen=True)
class Masks:
    """Which samples an identification uses.

    Attributes
    ----------
    min_depth_m : float
        Samples shallower than this [m] are left out.
    max_depth_m : float
        Samples deeper than this [m] are left out.
    min_pitch_deg : float
        Samples whose |pitch| is below this [deg] are left out (inflections).
    exclude_segments : tuple of int
        OG1 PHASE codes left out (default: all but descent and ascent: the flight models
        have no thruster, and a surfacing, an inflection or a drift is no steady glide).
    """

    min_depth_m: float = 5.0
    max_depth_m: float = math.inf
    min_pitch_deg: float = 10.0
    exclude_segments: tuple[int, ...] = tuple(
        code for code in range(len(PHASE_MEANINGS)) if code not in (DESCENT, ASCENT))

    def __post_init__(self):
        for name in ("min_depth_m", "max_depth_m", "min_pitch_deg"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float) \
                    or math.isnan(value) or value < 0:
                raise IdentificationError(f"masks.{name} = {shown(value)} must be a "
                                          "number >= 0")
        if self.max_depth_m <= self.min_depth_m:
            raise IdentificationError(
                f"masks.max_depth_m = {self.max_depth_m:g} must exceed masks.min_depth_m "
                f"= {self.min_depth_m:g}")

    def keep(self, flight: xr.Dataset) -> np.ndarray:
        """Boolean per sample of ``flight``: True where the sample is used."""
        missing = [v for v in NEEDED if v not in flight]
        if missing:
            raise IdentificationError(f"the flight data have no {', '.join(missing)} "
                                      f"(an identification needs {', '.join(NEEDED)})")
        ok = np.ones(flight.sizes["time"], dtype=bool)
        for name in NEEDED:
            finite = np.isfinite(flight[name].values)
            if ok.size and not finite.any():  # say which, not "the masks leave 0 samples"
                og1 = f", OG1 {BY_NAME[name].og1_name}" if BY_NAME[name].og1_name else ""
                raise IdentificationError(
                    f"the flight data's {name}{og1} has no finite value in its "
                    f"{ok.size} samples: the file does not log it (or not on this time "
                    "base); an identification needs it")
            ok &= finite
        depth = flight["depth"].values
        ok &= (depth >= self.min_depth_m) & (depth <= self.max_depth_m)
        ok &= np.abs(flight["pitch"].values) >= math.radians(self.min_pitch_deg)
        if "segment" in flight and self.exclude_segments:
            ok &= ~np.isin(flight["segment"].values, self.exclude_segments)
        return ok


@dataclass(frozen=True)
class Split:
    """The training and held-out samples of a flight (boolean arrays on its time)."""

    train: np.ndarray
    test: np.ndarray
    how: str  # what the split was, for provenance


def split(flight: xr.Dataset, masks: Masks, *, by: str = "time",
          fraction: float = 0.5) -> Split:
    """The masked samples of ``flight``, the first ``fraction`` (in time, or of the
    profiles with ``by="profile"``) for training, the rest held out.

    Raises
    ------
    IdentificationError
        For a bad ``by`` or ``fraction``, or if the masks leave no sample in either part
        (the message gives the counts).
    """
    if by not in ("time", "profile"):
        raise IdentificationError(f"split.by = {shown(by)}; allowed: 'time', 'profile'")
    if isinstance(fraction, bool) or not isinstance(fraction, int | float) \
            or not 0 < fraction < 1:
        raise IdentificationError(f"split.fraction = {shown(fraction)} must lie strictly "
                                  "between 0 and 1")
    keep = masks.keep(flight)
    if by == "time":
        t = flight["time"].values
        cut = t[0] + (t[-1] - t[0]) * fraction
        first = t <= cut
        how = f"by time: training up to {np.datetime_as_string(cut, unit='s')}Z"
    else:
        if "profile_number" not in flight:
            raise IdentificationError("split.by = 'profile' needs the flight's "
                                      "profile_number")
        profiles = flight["profile_number"].values
        numbers = np.unique(profiles[keep])
        last = numbers[max(0, math.ceil(numbers.size * fraction) - 1)] if numbers.size else 0
        first = profiles <= last
        how = f"by profile: training profiles up to {int(last)}"
    train, test = keep & first, keep & ~first
    if not train.any() or not test.any():
        raise IdentificationError(
            f"the masks (depth {masks.min_depth_m:g}..{masks.max_depth_m:g} m, |pitch| >= "
            f"{masks.min_pitch_deg:g} deg) leave {int(train.sum())} training and "
            f"{int(test.sum())} held-out samples of {keep.size}; both need some")
    return Split(train, test, how)
