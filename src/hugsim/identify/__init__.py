"""Identify a vehicle's flight parameters from real dives, and predict held-out dives.

A flight (:mod:`hugsim.flightdata`: a Slocum pair or an OG1 file) is masked and split in
two (:class:`Masks`, :func:`split`); :func:`identify` fits free vehicle parameters to the
training part, for the depth rate or the pitch, by a steady or a dynamic model
(:mod:`hugsim.identify.predict`), and scores the fit on the held-out part.
:func:`run_identification` runs an identification file's stages in order;
``hugsim identify CONFIG.toml`` writes the fitted vehicle as a preset with its provenance
(:func:`identify_to_file`). See docs/real-data.md.

Example
-------
>>> from hugsim.flightdata import read_slocum
>>> from hugsim.calibrate import FreeParameter
>>> from hugsim.params import load_vehicle
>>> flight = read_slocum("amadeus-2014-204-05-000.[de]bd")  # doctest: +SKIP
>>> fit = identify(flight, load_vehicle("slocum-g1-shallow"),
...                [FreeParameter("lift_drag.K_D0", 1, 40),
...                 FreeParameter("hydrostatics.displaced_volume_m3", 0.0495, 0.0525)],
...                target="depth_rate", variant="dynamic")  # doctest: +SKIP
>>> print(fit.report())  # doctest: +SKIP
"""

from .config import IdentifyConfig, Stage, load_identify_config
from .data import NEEDED, IdentificationError, Masks, Split, split
from .fit import TARGETS, VARIANTS, Identification, identify, linear_pitch_baseline
from .predict import (
    FlightArrays,
    dynamic_pitch,
    free_flight,
    slaved_depth_rate,
    static_pitch,
    steady_depth_rate,
)
from .run import (
    IdentificationRun,
    identify_to_file,
    read_flight,
    run_identification,
)

__all__ = ["NEEDED", "TARGETS", "VARIANTS", "FlightArrays", "IdentificationError",
           "Identification", "IdentificationRun", "IdentifyConfig", "Masks", "Split", "Stage",
           "dynamic_pitch", "free_flight", "identify", "identify_to_file",
           "linear_pitch_baseline", "load_identify_config",
           "read_flight", "run_identification", "slaved_depth_rate", "split",
           "static_pitch", "steady_depth_rate"]
