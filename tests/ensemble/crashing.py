"""Chunk runners that kill their own worker process, for the processes executor's tests
(importable by loky's workers, which run them)."""

from __future__ import annotations

import os
import signal
from pathlib import Path

from hugsim.ensemble.runs import run_chunk


def die_once(marker: Path, victim: int, job, chunk):
    """Like run_chunk, but the first worker to meet run ``victim`` is killed (SIGKILL),
    as a user's ``kill -9`` or the kernel's out-of-memory killer would."""
    if any(r == victim for r, _, _ in chunk) and not marker.exists():
        marker.touch()
        os.kill(os.getpid(), signal.SIGKILL)
    return run_chunk(job, chunk)


def die_always(victim: int, job, chunk):
    """Like run_chunk, but run ``victim`` kills its worker every time (a crash in
    compiled code); the runs before it in the chunk are done first."""
    out = []
    for r, changes, x0 in chunk:
        if r == victim:
            os.kill(os.getpid(), signal.SIGKILL)
        out += run_chunk(job, [(r, changes, x0)])
    return out
