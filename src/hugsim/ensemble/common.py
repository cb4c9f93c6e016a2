"""Constants, warnings and errors shared by the ensemble modules."""

from __future__ import annotations

import logging

from ..errors import UserError
from ..outcome import REASON_CODES

logger = logging.getLogger(__name__)

EXECUTORS = ("serial", "processes", "dask", "compiled")
DISTRIBUTIONS = ("uniform", "normal", "relative_uniform", "relative_normal", "loguniform")
RUN_STATUSES = ("completed", "event", "diverged", "invalid")
# reason of a run's stop, as recorded in the Dataset's ``reason`` variable
REASONS = REASON_CODES
TRAJECTORY_WARN_BYTES = 1e9  # warn above ~1 GB of stored trajectories
AUTO_PROGRESS_RUNS = 200  # show a progress bar from this many runs on (on a terminal)



class EnsembleSizeWarning(UserWarning):
    """The trajectories an ensemble would store are large (see :func:`trajectory_nbytes`)."""


class SweepConfigError(UserError):
    """A sweep configuration that cannot be used; the message names the field."""
