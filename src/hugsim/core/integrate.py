"""Compiled integration: Dormand-Prince 5(4) with dense output (and a fixed-step classical
Runge-Kutta 4 option), stepping the scheduled right-hand side, the divergence guard, the
built-in depth/surface events (the surface at ``rhs.surfacing_depth`` of the packed
parameters) and the output grid entirely in machine code (no Python call per step).

The step-size control, the initial step and the dense output are those of
``scipy.integrate.RK45`` (Hairer, Norsett and Wanner, *Solving ODEs I*, II.4), with the
same Dormand-Prince tableau, so that the two paths take the same steps.
"""

from math import cos, inf, isfinite, nan, sqrt

import numpy as np
from numba import njit

from .layout import N_INPUTS, N_WORK
from .rhs import KIND_6DOF, STATUS_OK, scheduled_rhs, surfacing_depth

# The Dormand-Prince 5(4) tableau (Dormand and Prince 1980) with the error weights E = b - b*
# and the dense-output matrix P of its continuous extension (Shampine 1986), as exact
# fractions; equal, entry by entry, to the arrays of scipy.integrate.RK45 (tested).
DP_C = np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0])
DP_A = np.array([
    [0.0, 0.0, 0.0, 0.0, 0.0],
    [1 / 5, 0.0, 0.0, 0.0, 0.0],
    [3 / 40, 9 / 40, 0.0, 0.0, 0.0],
    [44 / 45, -56 / 15, 32 / 9, 0.0, 0.0],
    [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0.0],
    [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656],
])
DP_B = np.array([35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84])
DP_E = np.array([-71 / 57600, 0.0, 71 / 16695, -71 / 1920, 17253 / 339200, -22 / 525, 1 / 40])
DP_P = np.array([
    [1.0, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432],
    [0.0, 0.0, 0.0, 0.0],
    [0.0, 131558114200 / 32700410799, -68118460800 / 10900136933, 87487479700 / 32700410799],
    [0.0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072],
    [0.0, 127303824393 / 49829197408, -318862633887 / 49829197408,
     701980252875 / 199316789632],
    [0.0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844],
    [0.0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423],
])

SAFETY, MIN_FACTOR, MAX_FACTOR = 0.9, 0.2, 10.0
ERROR_EXPONENT = -1.0 / 5.0  # -1 / (error estimator order + 1)

# run status codes
RUN_COMPLETED, RUN_EVENT, RUN_DIVERGED, RUN_FAILED = 0, 1, 2, 3
# divergence reasons
WHY_NONE, WHY_RHS, WHY_NONFINITE, WHY_SPEED, WHY_RATE, WHY_EULER, WHY_STEP = 0, 1, 2, 3, 4, 5, 6
# events
EVENT_DEPTH, EVENT_SURFACE = 1, 2


@njit(cache=True, inline="always")
def _rms(v, n):
    acc = 0.0
    for i in range(n):
        acc += v[i] * v[i]
    return sqrt(acc / n)


@njit(cache=True)
def _check(kind, y, max_speed, max_rate):
    """(reason, index) of a state that the divergence guard rejects, or (WHY_NONE, -1)."""
    n = y.shape[0]
    for i in range(n):
        if not isfinite(y[i]):
            return WHY_NONFINITE, i
    if kind == KIND_6DOF:
        iu, iv, iw, rates, itheta = 6, 7, 8, (9, 10, 11), 4
        speed = sqrt(y[iu] ** 2 + y[iv] ** 2 + y[iw] ** 2)
    else:
        iu, iw, rates, itheta = 3, 4, (5, 5, 5), 2
        speed = sqrt(y[iu] ** 2 + y[iw] ** 2)
    if speed > max_speed:
        return WHY_SPEED, iu
    for i in rates:
        if abs(y[i]) > max_rate:
            return WHY_RATE, i
    if kind == KIND_6DOF and abs(cos(y[itheta])) < 1e-3:
        if y[3] != 0.0 or y[9] != 0.0 or y[11] != 0.0:
            return WHY_EULER, itheta
    return WHY_NONE, -1


@njit(cache=True)
def _start(kind, y, t, grid, out, max_speed, max_rate):
    """Check the initial state and write the grid samples at the start time.

    Returns (reason, index, n_out); reason is WHY_NONE when the state is valid."""
    reason, index = _check(kind, y, max_speed, max_rate)
    n_out = 0
    if reason == WHY_NONE:
        while n_out < grid.shape[0] and grid[n_out] <= t * (1 + 1e-14):
            out[n_out] = y
            n_out += 1
    return reason, index, n_out


@njit(cache=True)
def _dense(y_old, q, h, t_old, t, out):
    """scipy's RkDenseOutput: y = y_old + h Q [x, x^2, x^3, x^4], x = (t - t_old) / h."""
    x = (t - t_old) / h
    p1 = x
    p2 = p1 * x
    p3 = p2 * x
    p4 = p3 * x
    for i in range(out.shape[0]):
        out[i] = y_old[i] + h * (q[i, 0] * p1 + q[i, 1] * p2 + q[i, 2] * p3 + q[i, 3] * p4)


@njit(cache=True)
def _event_setup(kind, prm, stop_at_surface):
    """The depth's index in the state and the surface event's depth (nan: no event)."""
    iz = 2 if kind == KIND_6DOF else 1
    return iz, (surfacing_depth(prm) if stop_at_surface else nan)


@njit(cache=True)
def _events_and_output(y, y_new, q, t, t_new, h, iz, depth_stop, surface_stop, grid,
                       n_out, out, tmp):
    """After an accepted step from (t, y) to (t_new, y_new) with dense polynomial q: locate
    a depth/surface crossing by bisection on the dense output (its time, and its state
    in ``tmp``), and write the grid samples up to the step end or the event.

    Returns (n_out, t_stop, event) with event 0 (none), EVENT_DEPTH or EVENT_SURFACE.
    """
    z_old, z_new = y[iz], y_new[iz]
    crossed = depth_stop == depth_stop and z_old - depth_stop < 0.0 <= z_new - depth_stop
    surfaced = surface_stop == surface_stop and z_old > surface_stop >= z_new
    t_stop = inf
    if crossed or surfaced:
        target = depth_stop if crossed else surface_stop
        lo, hi = t, t_new
        for _ in range(100):
            mid = 0.5 * (lo + hi)
            _dense(y, q, h, t, mid, tmp)
            if (tmp[iz] - target >= 0.0) if crossed else (tmp[iz] <= target):
                hi = mid
            else:
                lo = mid
            if hi - lo <= 1e-12 * max(1.0, abs(hi)):
                break
        t_stop = hi
    t_last = t_new if t_stop == inf else t_stop
    while n_out < grid.shape[0] and grid[n_out] <= t_last * (1 + 1e-14):
        _dense(y, q, h, t, grid[n_out], out[n_out])
        n_out += 1
    if t_stop == inf:
        return n_out, t_stop, 0
    _dense(y, q, h, t, t_stop, tmp)
    return n_out, t_stop, EVENT_DEPTH if crossed else EVENT_SURFACE


@njit(cache=True)
def integrate_dp54(kind, y0, cuts, grid, times, values, offsets, modes, prm, rtol, atol,
                   max_step, max_speed, max_rate, depth_stop, stop_at_surface,
                   A, B, C, E, P, out):
    """Integrate from cuts[0] to cuts[-1], restarting at each cut (schedule breakpoint).

    Writes the solution on ``grid`` into ``out`` (rows) and returns
    (status, reason, index, n_out, t_final, y_final, t_event, nfev, nsteps, nrejected, y_bad):
    t_final, y_final the last valid state; t_event the event time, or for a divergence the
    end of the rejected step, whose state is y_bad.
    """
    n = y0.shape[0]
    work = np.zeros(N_WORK)
    inputs = np.zeros(N_INPUTS)
    K = np.zeros((7, n))
    y = y0.copy()
    y_new = np.empty(n)
    y_stage = np.empty(n)
    f = np.empty(n)
    scale = np.empty(n)
    err = np.empty(n)
    q = np.empty((n, 4))
    tmp = np.empty(n)
    iz, surface_stop = _event_setup(kind, prm, stop_at_surface)
    nfev = nsteps = nrej = 0
    t = cuts[0]
    reason, index, n_out = _start(kind, y, t, grid, out, max_speed, max_rate)
    if reason != WHY_NONE:
        return RUN_DIVERGED, reason, index, 0, t, y, t, 0, 0, 0, y
    for seg in range(cuts.shape[0] - 1):
        t_end = cuts[seg + 1]
        hold = 0.5 * (t + t_end)
        if scheduled_rhs(kind, t, hold, y, times, values, offsets, modes, prm, work, inputs,
                         f) != STATUS_OK:
            return RUN_DIVERGED, WHY_RHS, -1, n_out, t, y, t, nfev + 1, nsteps, nrej, y
        nfev += 1
        # initial step (scipy.integrate._ivp.common.select_initial_step)
        for i in range(n):
            scale[i] = atol + abs(y[i]) * rtol
            tmp[i] = y[i] / scale[i]
        d0 = _rms(tmp, n)
        for i in range(n):
            tmp[i] = f[i] / scale[i]
        d1 = _rms(tmp, n)
        interval = t_end - t
        h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
        h0 = min(h0, interval)
        for i in range(n):
            y_stage[i] = y[i] + h0 * f[i]
        if scheduled_rhs(kind, t + h0, hold, y_stage, times, values, offsets, modes, prm,
                         work, inputs, K[1]) != STATUS_OK:
            return RUN_DIVERGED, WHY_RHS, -1, n_out, t, y, t, nfev + 1, nsteps, nrej, y
        nfev += 1
        for i in range(n):
            tmp[i] = (K[1, i] - f[i]) / scale[i]
        d2 = _rms(tmp, n) / h0
        if d1 <= 1e-15 and d2 <= 1e-15:
            h1 = max(1e-6, h0 * 1e-3)
        else:
            h1 = (0.01 / max(d1, d2)) ** (1.0 / 5.0)
        h_abs = min(100 * h0, h1, interval, max_step)
        while t < t_end:
            min_step = 10 * abs(np.nextafter(t, inf) - t)
            h_abs = min(max(h_abs, min_step), max_step)
            rejected = False
            while True:
                if h_abs < min_step:
                    return RUN_DIVERGED, WHY_STEP, -1, n_out, t, y, t, nfev, nsteps, nrej, y
                t_new = t + h_abs
                if t_new > t_end:
                    t_new = t_end
                h = t_new - t
                h_abs = abs(h)
                for i in range(n):
                    K[0, i] = f[i]
                ok = True
                for s in range(1, 6):
                    for i in range(n):
                        acc = 0.0
                        for j in range(s):
                            acc += K[j, i] * A[s, j]
                        y_stage[i] = y[i] + h * acc
                    if scheduled_rhs(kind, t + C[s] * h, hold, y_stage, times, values,
                                     offsets, modes, prm, work, inputs, K[s]) != STATUS_OK:
                        ok = False
                        break
                    nfev += 1
                if ok:
                    for i in range(n):
                        acc = 0.0
                        for j in range(6):
                            acc += K[j, i] * B[j]
                        y_new[i] = y[i] + h * acc
                    if scheduled_rhs(kind, t_new, hold, y_new, times, values, offsets, modes,
                                     prm, work, inputs, K[6]) != STATUS_OK:
                        ok = False
                    nfev += 1
                if not ok:
                    return RUN_DIVERGED, WHY_RHS, -1, n_out, t, y, t, nfev, nsteps, nrej, y
                for i in range(n):
                    scale[i] = atol + max(abs(y[i]), abs(y_new[i])) * rtol
                    acc = 0.0
                    for j in range(7):
                        acc += K[j, i] * E[j]
                    err[i] = acc * h / scale[i]
                error_norm = _rms(err, n)
                if error_norm < 1.0:
                    factor = MAX_FACTOR if error_norm == 0.0 else \
                        min(MAX_FACTOR, SAFETY * error_norm ** ERROR_EXPONENT)
                    if rejected:
                        factor = min(1.0, factor)
                    h_abs *= factor
                    break
                if not isfinite(error_norm):
                    h_abs *= MIN_FACTOR
                else:
                    h_abs *= max(MIN_FACTOR, SAFETY * error_norm ** ERROR_EXPONENT)
                rejected = True
                nrej += 1
            nsteps += 1
            reason, index = _check(kind, y_new, max_speed, max_rate)
            if reason != WHY_NONE:
                return RUN_DIVERGED, reason, index, n_out, t, y, t_new, nfev, nsteps, nrej, y_new
            # dense output Q = K^T P
            for i in range(n):
                for c in range(4):
                    acc = 0.0
                    for j in range(7):
                        acc += K[j, i] * P[j, c]
                    q[i, c] = acc
            n_out, t_stop, event = _events_and_output(y, y_new, q, t, t_new, h, iz, depth_stop,
                                                      surface_stop, grid, n_out, out, tmp)
            if event != 0:
                return RUN_EVENT, event, iz, n_out, t_stop, tmp.copy(), t_stop, nfev, nsteps, \
                    nrej, y
            t = t_new
            for i in range(n):
                y[i] = y_new[i]
                f[i] = K[6, i]
    return RUN_COMPLETED, WHY_NONE, -1, n_out, t, y, inf, nfev, nsteps, nrej, y


@njit(cache=True)
def integrate_rk4(kind, y0, cuts, grid, times, values, offsets, modes, prm, step,
                  max_speed, max_rate, depth_stop, stop_at_surface, out):
    """Classical fixed-step Runge-Kutta 4 with the same guard, events and output as
    :func:`integrate_dp54` (same return tuple; nrejected is 0).

    Each segment between cuts is divided into equal steps no longer than ``step``; the
    dense output is the cubic Hermite interpolant of (y, f) at the step ends, written in
    the same polynomial form as the Dormand-Prince one.
    """
    n = y0.shape[0]
    work = np.zeros(N_WORK)
    inputs = np.zeros(N_INPUTS)
    k = np.zeros((4, n))
    y = y0.copy()
    y_new = np.empty(n)
    y_stage = np.empty(n)
    f = np.empty(n)
    f_new = np.empty(n)
    q = np.zeros((n, 4))
    tmp = np.empty(n)
    iz, surface_stop = _event_setup(kind, prm, stop_at_surface)
    nfev = nsteps = 0
    t = cuts[0]
    reason, index, n_out = _start(kind, y, t, grid, out, max_speed, max_rate)
    if reason != WHY_NONE:
        return RUN_DIVERGED, reason, index, 0, t, y, t, 0, 0, 0, y
    for seg in range(cuts.shape[0] - 1):
        t_end = cuts[seg + 1]
        hold = 0.5 * (t + t_end)
        n_steps = max(1, int(np.ceil((t_end - t) / step - 1e-9)))
        h = (t_end - t) / n_steps
        if scheduled_rhs(kind, t, hold, y, times, values, offsets, modes, prm, work, inputs,
                         f) != STATUS_OK:
            return RUN_DIVERGED, WHY_RHS, -1, n_out, t, y, t, nfev + 1, nsteps, 0, y
        nfev += 1
        t0 = t
        for s_ in range(n_steps):
            t_new = t_end if s_ == n_steps - 1 else t0 + (s_ + 1) * h
            for i in range(n):
                k[0, i] = f[i]
            ok = True
            for st in range(1, 4):
                c = 0.5 if st < 3 else 1.0
                for i in range(n):
                    y_stage[i] = y[i] + c * h * k[st - 1, i]
                if scheduled_rhs(kind, t + c * h, hold, y_stage, times, values, offsets, modes,
                                 prm, work, inputs, k[st]) != STATUS_OK:
                    ok = False
                    break
                nfev += 1
            if ok:
                for i in range(n):
                    y_new[i] = y[i] + h / 6.0 * (k[0, i] + 2 * k[1, i] + 2 * k[2, i] + k[3, i])
                ok = scheduled_rhs(kind, t_new, hold, y_new, times, values, offsets, modes,
                                   prm, work, inputs, f_new) == STATUS_OK
                nfev += 1
            if not ok:
                return RUN_DIVERGED, WHY_RHS, -1, n_out, t, y, t, nfev, nsteps, 0, y
            nsteps += 1
            reason, index = _check(kind, y_new, max_speed, max_rate)
            if reason != WHY_NONE:
                return RUN_DIVERGED, reason, index, n_out, t, y, t_new, nfev, nsteps, 0, y_new
            for i in range(n):  # cubic Hermite as y_old + h (q1 x + q2 x^2 + q3 x^3)
                slope = (y_new[i] - y[i]) / h
                q[i, 0] = f[i]
                q[i, 1] = 3 * slope - 2 * f[i] - f_new[i]
                q[i, 2] = f[i] + f_new[i] - 2 * slope
            n_out, t_stop, event = _events_and_output(y, y_new, q, t, t_new, h, iz, depth_stop,
                                                      surface_stop, grid, n_out, out, tmp)
            if event != 0:
                return RUN_EVENT, event, iz, n_out, t_stop, tmp.copy(), t_stop, nfev, nsteps, \
                    0, y
            t = t_new
            for i in range(n):
                y[i] = y_new[i]
                f[i] = f_new[i]
    return RUN_COMPLETED, WHY_NONE, -1, n_out, t, y, inf, nfev, nsteps, 0, y

