"""Running a compiled kernel so that Ctrl-C and a wall-time budget can stop it.

The kernels run without the GIL (``nogil=True``) in a worker thread while this thread
waits; Python handles Ctrl-C only in the main thread, between bytecodes, so the waiting
thread receives it, sets the kernel's halt flag (``StepControl.halt``) and waits for the
kernel, which reads the flag every ``HALT_CHECK_EVERY`` step attempts and returns what it
has. The caller then gets the kernel's result and whether it was interrupted.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable

import numpy as np

from .core.integrate import HALT_INTERRUPT, HALT_WALL_TIME

POLL_S = 0.05


def new_halt_flag() -> np.ndarray:
    """The (1,) int64 array a kernel's StepControl carries (0: go on)."""
    return np.zeros(1, dtype=np.int64)


def run_halting(call: Callable, halt: np.ndarray, max_wall_s: float = math.inf,
                meanwhile: Callable[[], None] | None = None):
    """``call()`` (a nogil kernel that reads ``halt``) in a worker thread.

    Returns ``(result, interrupted)``: ``interrupted`` is True when Ctrl-C arrived while
    it ran (the kernel was halted; re-raise ``KeyboardInterrupt`` unless the partial
    result is wanted). Past ``max_wall_s`` seconds the kernel is halted with
    HALT_WALL_TIME. An exception in ``call`` is raised here. ``meanwhile()``, if given,
    runs in this thread while the kernel runs (Python work on data the kernel does not
    touch); a Ctrl-C in it halts the kernel as above, another exception halts the kernel
    and is raised once the kernel has stopped.
    """
    box: dict = {}
    done = threading.Event()

    def target():
        try:
            box["result"] = call()
        except BaseException as exc:  # noqa: BLE001 - handed to the waiting thread
            box["error"] = exc
        finally:
            done.set()

    worker = threading.Thread(target=target, name="hugsim-kernel", daemon=True)
    deadline = time.monotonic() + max_wall_s
    interrupted = False
    worker.start()
    failure = None
    if meanwhile is not None:
        try:
            meanwhile()
        except KeyboardInterrupt:
            halt[0] = HALT_INTERRUPT
            interrupted = True
        except BaseException as exc:  # noqa: BLE001 - raised once the kernel has stopped
            halt[0] = HALT_INTERRUPT
            failure = exc
    # wait on an Event, which Ctrl-C interrupts cleanly and which returns as soon as the
    # kernel is done (an interrupted Thread.join can leave the thread looking finished
    # while it still runs)
    while not done.is_set():
        try:
            done.wait(POLL_S)
        except KeyboardInterrupt:
            halt[0] = HALT_INTERRUPT
            interrupted = True
            continue  # the kernel stops within a few steps; wait for what it has
        if halt[0] == 0 and time.monotonic() > deadline:
            halt[0] = HALT_WALL_TIME
    if failure is not None:
        raise failure
    if "error" in box:
        raise box["error"]
    return box["result"], interrupted


__all__ = ["new_halt_flag", "run_halting"]
