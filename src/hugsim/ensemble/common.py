"""Constants, warnings and errors shared by the ensemble modules."""

from __future__ import annotations

import logging

from ..errors import UserError
from ..outcome import REASON_CODES, STATUSES

logger = logging.getLogger(__name__)

EXECUTORS = ("serial", "processes", "dask", "compiled")
DISTRIBUTIONS = ("uniform", "normal", "relative_uniform", "relative_normal", "loguniform")
RUN_STATUSES = STATUSES
# reason of a run's stop, as recorded in the Dataset's ``reason`` variable
REASONS = REASON_CODES
TRAJECTORY_WARN_BYTES = 1e9  # warn above ~1 GB of stored trajectories
AUTO_PROGRESS_RUNS = 200  # show a progress bar from this many runs on (on a terminal)



class EnsembleSizeWarning(UserWarning):
    """The trajectories an ensemble would store are large (see :func:`trajectory_nbytes`)."""


class EnsembleInterrupted(KeyboardInterrupt):
    """Ctrl-C stopped an ensemble: ``dataset`` holds every run that finished (the others
    are recorded with reason ``interrupted``; its attribute ``complete`` is 0). A
    KeyboardInterrupt, so that code which does not look for it stops as on any Ctrl-C."""

    def __init__(self, dataset, written=None):
        super().__init__()
        self.dataset = dataset
        self.written = written  # where the sweep command wrote it, if it did

    def __str__(self) -> str:
        counts = self.dataset.attrs.get("status_counts_json", "{}")
        where = f"; written to {self.written}" if self.written else ""
        return (f"interrupted (Ctrl-C) after {self.dataset.attrs.get('n_finished', 0)} of "
                f"{self.dataset.sizes['run']} runs{where} (marked incomplete: attribute "
                f"complete = 0; status counts {counts})")


class SweepConfigError(UserError):
    """A sweep configuration that cannot be used; the message names the field."""
