"""Compiled evaluation of actuator schedules (piecewise-constant and piecewise-linear).

All channels are packed into the flat arrays of a
:class:`~hugsim.core.records.Schedule`: channel c has knots
``times[offsets[c]:offsets[c + 1]]`` and ``values[...]`` and an interpolation ``modes[c]``
(MODE_PREVIOUS: the value of the last knot at or before t; MODE_LINEAR: linear between
knots). Before the first knot and after the last, the end value holds.
"""

from .jit import kernel

MODE_PREVIOUS = 0
MODE_LINEAR = 1


@kernel
def last_knot_at_or_before(times, lo, hi, t):
    """Largest k in [lo, hi) with times[k] <= t (lo if t is before every knot)."""
    if t < times[lo]:
        return lo
    a, b = lo, hi - 1
    while a < b:
        mid = (a + b + 1) // 2
        if times[mid] <= t:
            a = mid
        else:
            b = mid - 1
    return a


@kernel(inline="always")
def evaluate_schedules(t, t_hold, schedule, out):
    """Write every channel's command at time t into ``out``.

    Piecewise-constant channels are evaluated at ``t_hold`` instead of t: the integrator
    steps between breakpoints and passes the midpoint of the current interval, so that
    a stage evaluated exactly at a breakpoint does not see the next interval's value.
    """
    times, values, offsets, modes = (schedule.times, schedule.values, schedule.offsets,
                                     schedule.modes)
    for c in range(out.shape[0]):
        lo, hi = offsets[c], offsets[c + 1]
        if modes[c] == MODE_PREVIOUS:
            out[c] = values[last_knot_at_or_before(times, lo, hi, t_hold)]
            continue
        k = last_knot_at_or_before(times, lo, hi, t)
        if k == hi - 1 or t <= times[lo]:
            out[c] = values[k]
        else:
            frac = (t - times[k]) / (times[k + 1] - times[k])
            out[c] = values[k] + frac * (values[k + 1] - values[k])
