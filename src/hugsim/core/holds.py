"""The building blocks of a mission leg flown in one compiled call
(:mod:`hugsim.core.yoyo`, :mod:`hugsim.core.transect`): record a sample, and hold commands
for one sample interval with the compiled Dormand-Prince integrator, as
:class:`hugsim.control.sampled.HoldStepper` does from Python.

``hold`` is the tuple (tableau, control, guard, stops, times, offsets, modes, span (2,),
out (2, n)) of :meth:`hugsim.control.sampled.HoldStepper.kernel_hold`.
"""

from . import layout as L
from .integrate import RUN_COMPLETED, integrate
from .jit import kernel
from .records import Forcing, Schedule, Span

# how a compiled leg stopped
FLY_DONE, FLY_TIME_LIMIT, FLY_FULL, FLY_DIVERGED = 0, 1, 2, 3


@kernel(inline="always")
def record_sample(n, t, x, u, phase, out_t, out_x, out_u, out_phase):
    """Row n of the output buffers: time, state, commands and phase of a sample."""
    out_t[n] = t
    for i in range(x.shape[0]):
        out_x[n, i] = x[i]
    for i in range(L.N_INPUTS):
        out_u[n, i] = u[i]
    out_phase[n] = phase


@kernel
def hold_commands(kind, prm, water, x, t, dt, u, from_zero, hold, scratch, fields, ends):
    """Advance x in place over [t, t + dt] with the commands u held. A hold starts at 0 when
    ``from_zero`` (steady water: the step sequence of a run from 0), else at t. Returns
    True, or False after a divergence, whose Outcome is then in ``fields`` and ``ends``
    as :func:`hugsim.core.integrate.integrate_fields` writes them."""
    tableau, control, guard, stops, times, offsets, modes, span, out = hold
    start = 0.0 if from_zero else t
    span[0], span[1] = start, start + dt
    o = integrate(kind, prm, x, Span(span, span),
                  Forcing(Schedule(times, u, offsets, modes), water), tableau, control,
                  guard, stops, out, scratch)
    n = x.shape[0]
    if o.status != RUN_COMPLETED:
        fields[0], fields[1], fields[2], fields[3] = o.status, o.reason, o.index, o.n_out
        fields[4], fields[5] = o.t_final, o.t_event
        fields[6], fields[7], fields[8] = o.nfev, o.nsteps, o.nrejected
        for i in range(n):
            ends[0, i] = o.y_final[i]
            ends[1, i] = o.y_bad[i]
        return False
    for i in range(n):
        x[i] = o.y_final[i]
    return True
