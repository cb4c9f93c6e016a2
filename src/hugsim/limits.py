"""Resource limits, checked before the work starts.

A request whose output or ensemble would exceed a limit is refused with a
:class:`~hugsim.errors.UserError` that gives the number and the way to raise the limit:
an environment variable (read at every check, so it can be set for one command).

================================  ===============  ==========================================
limit                             default          what it bounds
================================  ===============  ==========================================
``HUGSIM_MAX_OUTPUT_BYTES``       2e9 (2 GB)       one run's output grid: samples x (states
                                                   + inputs) x 8 bytes
``HUGSIM_MAX_ENSEMBLE_BYTES``     8e9 (8 GB)       an ensemble's stored trajectories
``HUGSIM_MAX_RUNS``               10,000,000       the runs of one ensemble
``HUGSIM_MAX_MISSION_SAMPLES``    10,000,000       a mission's control samples
                                                   (max_duration_s / sample_s)
``HUGSIM_MAX_INPUT_BYTES``        2e9 (2 GB)       what one input netCDF file's variables
                                                   declare (checked before they are read)
================================  ===============  ==========================================
"""

from __future__ import annotations

import math
import os

from .errors import UserError

DEFAULTS = {"HUGSIM_MAX_OUTPUT_BYTES": 2e9, "HUGSIM_MAX_ENSEMBLE_BYTES": 8e9,
            "HUGSIM_MAX_RUNS": 1e7, "HUGSIM_MAX_MISSION_SAMPLES": 1e7,
            "HUGSIM_MAX_INPUT_BYTES": 2e9}


def limit(name: str) -> float:
    """The limit ``name`` (a key of :data:`DEFAULTS`): its environment variable, else the
    default."""
    text = os.environ.get(name)
    if text is None:
        return DEFAULTS[name]
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not value > 0:
        raise UserError(f"{name} = {text!r} must be a number > 0")
    return value


def check(name: str, amount: float, what: str) -> None:
    """Refuse ``amount`` (of what ``what`` says) beyond the limit ``name``."""
    bound = limit(name)
    try:
        amount = float(amount)
    except OverflowError:  # an integer beyond the float range
        amount = math.inf
    if not amount <= bound:  # also refuses nan and inf
        raise UserError(f"{what}: {amount:.3g} is beyond the limit of {bound:.3g} "
                        f"(raise it with the environment variable {name}, for example "
                        f"{name}={max(10 * bound, amount):.0e} if you mean it)")


def check_declared_input(dataset, path) -> None:
    """Refuse a netCDF file whose variables declare more than ``HUGSIM_MAX_INPUT_BYTES``
    (a small file can declare billions of values), from its lazily opened ``dataset``
    (xarray, nothing read yet): every variable's size times its item size."""
    declared = sum(float(v.size) * v.dtype.itemsize for v in dataset.variables.values())
    check("HUGSIM_MAX_INPUT_BYTES", declared, f"{path}: the bytes its variables declare")


def output_samples(duration_s: float, dt_s: float) -> float:
    """The samples of a uniform grid 0, dt, ... <= duration, without making it."""
    return math.floor(duration_s * (1 + 1e-12) / dt_s) + 1.0 if math.isfinite(
        duration_s / dt_s) else math.inf


__all__ = ["DEFAULTS", "check", "check_declared_input", "limit", "output_samples"]
