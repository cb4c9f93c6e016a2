"""The building blocks of a mission leg flown in one compiled call
(:mod:`hugsim.core.yoyo`, :mod:`hugsim.core.transect`): record a sample, and hold commands
for one sample interval with the compiled Dormand-Prince integrator, as
:class:`hugsim.control.sampled.HoldStepper` does from Python.
"""

from typing import NamedTuple

import numpy as np

from . import layout as L
from .integrate import RUN_COMPLETED, integrate, store_outcome
from .jit import kernel
from .records import Forcing, Guard, Schedule, Span, StepControl, Stops, Tableau

# how a compiled leg stopped
FLY_DONE, FLY_TIME_LIMIT, FLY_FULL, FLY_DIVERGED = 0, 1, 2, 3


class Hold(NamedTuple):
    """What a compiled hold needs besides the state and the commands
    (:meth:`hugsim.control.sampled.HoldStepper.kernel_hold`): the method and its control,
    the guard and the (no) events, the one-knot schedule's times, offsets and modes, a
    (2,) span and a (2, n) output buffer, and ``steady``: the water is steady in time, so
    each hold starts at t = 0 (the step sequence of a run from 0), else at the run's time."""

    tableau: Tableau
    control: StepControl
    guard: Guard
    stops: Stops
    times: np.ndarray
    offsets: np.ndarray
    modes: np.ndarray
    span: np.ndarray
    out: np.ndarray
    steady: bool


class Samples(NamedTuple):
    """Output buffers of a compiled leg, one row per sample: time [s], state, commands
    (N_INPUTS) and phase (an index of ``hugsim.mission.run.PHASES``)."""

    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    phase: np.ndarray


@kernel(inline="always")
def record_sample(n, t, x, u, phase, samples):
    """Row n of the output buffers: time, state, commands and phase of a sample."""
    samples.t[n] = t
    for i in range(x.shape[0]):
        samples.x[n, i] = x[i]
    for i in range(L.N_INPUTS):
        samples.u[n, i] = u[i]
    samples.phase[n] = phase


@kernel
def hold_commands(kind, prm, water, x, t, dt, u, hold, scratch):
    """Advance x in place over [t, t + dt] with the commands u held. Returns True, or False
    after a divergence, whose Outcome is then stored in ``scratch``
    (:func:`hugsim.core.integrate.store_outcome`)."""
    span = hold.span
    start = 0.0 if hold.steady else t
    span[0], span[1] = start, start + dt
    o = integrate(kind, prm, x, Span(span, span),
                  Forcing(Schedule(hold.times, u, hold.offsets, hold.modes), water),
                  hold.tableau, hold.control, hold.guard, hold.stops, hold.out, scratch)
    if o.status != RUN_COMPLETED:
        store_outcome(o, scratch)
        return False
    for i in range(x.shape[0]):
        x[i] = o.y_final[i]
    return True
