"""Compiled integration: one driver for explicit Runge-Kutta methods given as tableaus
(:mod:`hugsim.core.tableaus`: Dormand-Prince 5(4) with adaptive steps, classical RK4 with
fixed steps), stepping the scheduled right-hand side, the divergence guard, the built-in
depth/surface events (the surface at ``rhs.surfacing_depth`` of the packed parameters) and
the output grid entirely in machine code (no Python call per step).

The adaptive step-size control, the initial step and the dense output are those of
``scipy.integrate.RK45`` (Hairer, Norsett and Wanner, *Solving ODEs I*, II.4), so that
with the Dormand-Prince tableau the two paths take the same steps.
"""

from math import cos, inf, isfinite, nan, sqrt

import numpy as np

from . import layout as L
from .jit import kernel
from .records import Outcome, Scratch
from .rhs import KIND_6DOF, STATUS_OK, scheduled_rhs, surfacing_depth

SAFETY, MIN_FACTOR, MAX_FACTOR = 0.9, 0.2, 10.0

# run status codes
RUN_COMPLETED, RUN_EVENT, RUN_DIVERGED, RUN_HALTED = 0, 1, 2, 3
# divergence reasons, then why a run was halted
WHY_NONE, WHY_RHS, WHY_NONFINITE, WHY_SPEED, WHY_RATE, WHY_EULER, WHY_STEP = 0, 1, 2, 3, 4, 5, 6
WHY_INTERRUPT, WHY_WALL_TIME, WHY_STEP_BUDGET = 7, 8, 9
# values of StepControl.halt[0] that the caller sets: interrupted (Ctrl-C), out of wall time
HALT_INTERRUPT, HALT_WALL_TIME = 1, 2
HALT_CHECK_EVERY = 64  # step attempts between two reads of the halt flag
# events
EVENT_DEPTH, EVENT_SURFACE = 1, 2


@kernel(inline="always")
def _rms(v, n):
    acc = 0.0
    for i in range(n):
        acc += v[i] * v[i]
    return sqrt(acc / n)


@kernel(inline="always")
def check_state(kind, y, guard):
    """(reason, index) of a state that the divergence guard rejects, or (WHY_NONE, -1):
    a non-finite state, a speed through the water above ``guard.max_speed``, an angular
    rate above ``guard.max_rate``, or (6-DOF) pitch at the Euler-angle singularity of J2
    (eq. 4, +-90 deg) with motion out of the vertical plane. The one guard of both paths.
    """
    n = y.shape[0]
    for i in range(n):
        if not isfinite(y[i]):
            return WHY_NONFINITE, i
    if kind == KIND_6DOF:
        iu, rates = L.X_U, (L.X_P, L.X_Q, L.X_R)
        speed = sqrt(y[L.X_U] ** 2 + y[L.X_V] ** 2 + y[L.X_W] ** 2)
    else:
        iu, rates = L.XL_U, (L.XL_Q, L.XL_Q, L.XL_Q)
        speed = sqrt(y[L.XL_U] ** 2 + y[L.XL_W] ** 2)
    if speed > guard.max_speed:
        return WHY_SPEED, iu
    for i in rates:
        if abs(y[i]) > guard.max_rate:
            return WHY_RATE, i
    if kind == KIND_6DOF and abs(cos(y[L.X_THETA])) < 1e-3:
        if y[L.X_PHI] != 0.0 or y[L.X_P] != 0.0 or y[L.X_R] != 0.0:
            return WHY_EULER, L.X_THETA
    return WHY_NONE, -1


@kernel
def _dense(y_old, q, h, t_old, t, out):
    """scipy's RkDenseOutput: y = y_old + h Q [x, x^2, x^3, x^4], x = (t - t_old) / h."""
    x = (t - t_old) / h
    p1 = x
    p2 = p1 * x
    p3 = p2 * x
    p4 = p3 * x
    for i in range(out.shape[0]):
        out[i] = y_old[i] + h * (q[i, 0] * p1 + q[i, 1] * p2 + q[i, 2] * p3 + q[i, 3] * p4)


@kernel(inline="always")
def _sample(y, q, h, t, t_last, grid, n_out, out):
    """Write the grid samples up to ``t_last`` from the dense output of the step that
    starts at (t, y); returns the new sample count."""
    while n_out < grid.shape[0] and grid[n_out] <= t_last * (1 + 1e-14):
        _dense(y, q, h, t, grid[n_out], out[n_out])
        n_out += 1
    return n_out


@kernel(inline="always")
def _locate_event(y, y_new, q, t, t_new, h, iz, depth_stop, surface_stop, tmp):
    """A depth/surface crossing on the step from (t, y) to (t_new, y_new): its time by
    bisection on the dense output, and its state in ``tmp``. Returns (t_stop, event),
    (inf, 0) if nothing is crossed."""
    z_old, z_new = y[iz], y_new[iz]
    crossed = depth_stop == depth_stop and z_old - depth_stop < 0.0 <= z_new - depth_stop
    surfaced = surface_stop == surface_stop and z_old > surface_stop >= z_new
    if not (crossed or surfaced):
        return inf, 0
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
    _dense(y, q, h, t, hi, tmp)
    return hi, EVENT_DEPTH if crossed else EVENT_SURFACE


@kernel(inline="always")
def _stages(kind, prm, forcing, hold, tableau, t, t_new, y, K, ys, work, inputs):
    """One step of the tableau from (t, y) to t_new, K[0] = f(t, y): the stages into
    K[1 .. s - 1] (their states in ys[0]), y_new into ys[1], and f(t_new, y_new) into K[s].
    Returns (rhs status, evaluations made)."""
    a, b, c = tableau.a, tableau.b, tableau.c
    h = t_new - t
    y_stage, y_new = ys[0], ys[1]
    s = b.shape[0]
    n = y.shape[0]
    for st in range(1, s):
        for i in range(n):
            acc = 0.0
            for j in range(st):
                acc += K[j, i] * a[st, j]
            y_stage[i] = y[i] + h * acc
        status = scheduled_rhs(kind, t + c[st] * h, hold, y_stage, forcing, prm, work, inputs,
                               K[st])
        if status != STATUS_OK:
            return status, st
    for i in range(n):
        acc = 0.0
        for j in range(s):
            acc += K[j, i] * b[j]
        y_new[i] = y[i] + h * acc
    return scheduled_rhs(kind, t_new, hold, y_new, forcing, prm, work, inputs, K[s]), s


@kernel(inline="always")
def _halted(control, attempts):
    """WHY_INTERRUPT / WHY_WALL_TIME if the caller set the halt flag, WHY_STEP_BUDGET if
    the budget of step attempts is spent, else WHY_NONE."""
    if attempts % HALT_CHECK_EVERY == 0 and control.halt[0] != 0:
        return WHY_INTERRUPT if control.halt[0] == HALT_INTERRUPT else WHY_WALL_TIME
    if control.max_steps > 0 and attempts >= control.max_steps:
        return WHY_STEP_BUDGET
    return WHY_NONE


@kernel
def integrate(kind, prm, y0, span, forcing, tableau, control, guard, stops, out, scratch):
    """Integrate from span.cuts[0] to span.cuts[-1], restarting at each cut (a schedule
    breakpoint), with the explicit Runge-Kutta method ``tableau``.

    Parameters (records of :mod:`hugsim.core.records`)
    ----------
    kind : int
        ``KIND_6DOF`` or ``KIND_LONGITUDINAL`` (:mod:`hugsim.core.rhs`).
    prm : (N_PARAMS,) float64
        The packed parameters.
    y0 : (n,) float64
        The initial state.
    span : Span
        Restart times and output grid.
    forcing : Forcing
        The input schedules and the sea (water column and current).
    tableau : Tableau
        The method; ``error_order > 0``: adaptive steps under ``control.rtol``,
        ``control.atol``, ``control.max_step`` (scipy's RK45 control); ``0``: fixed steps
        no longer than ``control.step``.
    control : StepControl
    guard : Guard
    stops : Stops
        The built-in terminal events.
    out : (n_grid, n) float64
        Receives the solution on ``span.grid`` (rows up to ``Outcome.n_out``).
    scratch : Scratch
        The working arrays (:func:`new_scratch` for ``tableau`` and n); nothing is
        allocated here.

    Returns
    -------
    Outcome
        Its ``y_final`` and ``y_bad`` are rows of ``scratch``: copy them before the scratch
        serves another run.

    The kernel stops with RUN_HALTED within HALT_CHECK_EVERY step attempts of a caller
    setting ``control.halt`` (Ctrl-C, a wall-time budget). Python calls it through
    :func:`integrate_outcome`.
    """
    cuts, grid = span.cuts, span.grid
    adaptive = tableau.error_order > 0
    s = tableau.b.shape[0]
    n = y0.shape[0]
    work, inputs, K, y, ys = (scratch.work, scratch.inputs, scratch.stages, scratch.state,
                              scratch.ends)
    scale, err, q, tmp = scratch.scale, scratch.error, scratch.dense, scratch.probe
    y_stage, y_new = ys[0], ys[1]
    for i in range(work.shape[0]):  # the caches start empty (layout.WORK_OK_*)
        work[i] = 0.0
    for i in range(inputs.shape[0]):
        inputs[i] = 0.0
    for i in range(n):
        y[i] = y0[i]
    iz = L.X_Z if kind == KIND_6DOF else L.XL_Z
    surface_stop = surfacing_depth(prm) if stops.surface else nan
    nfev = nsteps = nrej = 0
    t = cuts[0]
    reason, index = check_state(kind, y, guard)
    if reason != WHY_NONE:
        return Outcome(RUN_DIVERGED, reason, index, 0, t, t, 0, 0, 0, y, y)
    n_out = 0
    while n_out < grid.shape[0] and grid[n_out] <= t * (1 + 1e-14):
        for i in range(n):
            out[n_out, i] = y[i]
        n_out += 1
    grow = 1.0 / (tableau.error_order + 1)  # step exponent of the error estimate
    for seg in range(cuts.shape[0] - 1):
        t_end = cuts[seg + 1]
        hold = 0.5 * (t + t_end)
        status = scheduled_rhs(kind, t, hold, y, forcing, prm, work, inputs, K[0])
        nfev += 1
        if status != STATUS_OK:
            return Outcome(RUN_DIVERGED, WHY_RHS, status, n_out, t, t, nfev, nsteps, nrej, y, y)
        interval = t_end - t
        h_abs = 0.0
        n_fixed = 0
        if adaptive:  # scipy.integrate._ivp.common.select_initial_step
            for i in range(n):
                scale[i] = control.atol + abs(y[i]) * control.rtol
                tmp[i] = y[i] / scale[i]
            d0 = _rms(tmp, n)
            for i in range(n):
                tmp[i] = K[0, i] / scale[i]
            d1 = _rms(tmp, n)
            h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
            h0 = min(h0, interval)
            for i in range(n):
                y_stage[i] = y[i] + h0 * K[0, i]
            status = scheduled_rhs(kind, t + h0, hold, y_stage, forcing, prm, work, inputs,
                                   K[1])
            nfev += 1
            if status != STATUS_OK:
                return Outcome(RUN_DIVERGED, WHY_RHS, status, n_out, t, t, nfev, nsteps, nrej,
                               y, y)
            for i in range(n):
                tmp[i] = (K[1, i] - K[0, i]) / scale[i]
            d2 = _rms(tmp, n) / h0
            if d1 <= 1e-15 and d2 <= 1e-15:
                h1 = max(1e-6, h0 * 1e-3)
            else:
                h1 = (0.01 / max(d1, d2)) ** grow
            h_abs = min(100 * h0, h1, interval, control.max_step)
        else:
            n_fixed = max(1, int(np.ceil(interval / control.step - 1e-9)))
            h_abs = interval / n_fixed
        t0 = t
        k_step = 0
        while t < t_end:
            min_step = 10 * abs(np.nextafter(t, inf) - t)
            if adaptive:
                h_abs = min(max(h_abs, min_step), control.max_step)
            rejected = False
            while True:
                halt = _halted(control, nsteps + nrej)
                if halt != WHY_NONE:
                    return Outcome(RUN_HALTED, halt, -1, n_out, t, t, nfev, nsteps, nrej, y, y)
                if adaptive:
                    if h_abs < min_step:
                        return Outcome(RUN_DIVERGED, WHY_STEP, -1, n_out, t, t, nfev, nsteps,
                                       nrej, y, y)
                    t_new = t + h_abs
                    if t_new > t_end:
                        t_new = t_end
                    h = t_new - t
                    h_abs = abs(h)
                else:
                    t_new = t_end if k_step == n_fixed - 1 else t0 + (k_step + 1) * h_abs
                    h = t_new - t
                status, evaluations = _stages(kind, prm, forcing, hold, tableau, t, t_new, y,
                                              K, ys, work, inputs)
                nfev += evaluations
                if status != STATUS_OK:
                    return Outcome(RUN_DIVERGED, WHY_RHS, status, n_out, t, t, nfev, nsteps,
                                   nrej, y, y)
                if not adaptive:
                    break
                for i in range(n):
                    scale[i] = control.atol + max(abs(y[i]), abs(y_new[i])) * control.rtol
                    acc = 0.0
                    for j in range(s + 1):
                        acc += K[j, i] * tableau.e[j]
                    err[i] = acc * h / scale[i]
                error_norm = _rms(err, n)
                if error_norm < 1.0:
                    factor = MAX_FACTOR if error_norm == 0.0 else \
                        min(MAX_FACTOR, SAFETY * error_norm ** -grow)
                    if rejected:
                        factor = min(1.0, factor)
                    h_abs *= factor
                    break
                if not isfinite(error_norm):
                    h_abs *= MIN_FACTOR
                else:
                    h_abs *= max(MIN_FACTOR, SAFETY * error_norm ** -grow)
                rejected = True
                nrej += 1
            nsteps += 1
            k_step += 1
            reason, index = check_state(kind, y_new, guard)
            if reason != WHY_NONE:
                return Outcome(RUN_DIVERGED, reason, index, n_out, t, t_new, nfev, nsteps, nrej,
                               y, y_new)
            for i in range(n):  # the dense output Q = K^T P
                for col in range(4):
                    acc = 0.0
                    for j in range(s + 1):
                        acc += K[j, i] * tableau.p[j, col]
                    q[i, col] = acc
            t_stop, event = _locate_event(y, y_new, q, t, t_new, h, iz, stops.depth,
                                          surface_stop, tmp)
            n_out = _sample(y, q, h, t, min(t_new, t_stop), grid, n_out, out)
            if event != 0:
                return Outcome(RUN_EVENT, event, iz, n_out, t_stop, t_stop, nfev, nsteps, nrej,
                               tmp, y)
            t = t_new
            for i in range(n):
                y[i] = y_new[i]
                K[0, i] = K[s, i]
    return Outcome(RUN_COMPLETED, WHY_NONE, -1, n_out, t, inf, nfev, nsteps, nrej, y, y)


def new_scratch(tableau, n):
    """The working arrays of :func:`integrate` for ``tableau`` and n states."""
    s = tableau.b.shape[0]
    return Scratch(np.zeros(L.N_WORK), np.zeros(L.N_INPUTS), np.zeros((s + 1, n)),
                   np.zeros(n), np.zeros((2, n)), np.zeros(n), np.zeros(n), np.zeros((n, 4)),
                   np.zeros(n), np.zeros(9), np.zeros((2, n)))


@kernel(inline="always")
def store_outcome(o, scratch):
    """Write an Outcome into ``scratch.outcome`` (its nine numbers, float64) and
    ``scratch.outcome_states`` (rows y_final, y_bad), where Python reads it
    (:func:`outcome_from_fields`)."""
    fields, ends = scratch.outcome, scratch.outcome_states
    fields[0], fields[1], fields[2], fields[3] = o.status, o.reason, o.index, o.n_out
    fields[4], fields[5] = o.t_final, o.t_event
    fields[6], fields[7], fields[8] = o.nfev, o.nsteps, o.nrejected
    for i in range(ends.shape[1]):
        ends[0, i] = o.y_final[i]
        ends[1, i] = o.y_bad[i]


@kernel(nogil=True)
def integrate_fields(kind, prm, y0, span, forcing, tableau, control, guard, stops, out,
                     scratch):
    """:func:`integrate` without the GIL, its Outcome stored in ``scratch``
    (:func:`store_outcome`); see :func:`integrate_outcome`."""
    store_outcome(integrate(kind, prm, y0, span, forcing, tableau, control, guard, stops,
                            out, scratch), scratch)


def integrate_outcome(kind, prm, y0, span, forcing, tableau, control, guard, stops, out,
                      scratch=None):
    """:func:`integrate` called from Python: the same arguments and Outcome (its arrays
    copies), run without the GIL (so that the caller can wait in another thread and set
    ``control.halt``). ``scratch``: the working arrays (:func:`new_scratch`; None: new
    ones), which a caller that integrates many times may keep.

    The kernel writes the Outcome into arrays given to it and returns nothing: numba's
    boxing of a returned array fails when a Ctrl-C is pending (a SystemError; inside a
    NamedTuple, a segmentation fault)."""
    if scratch is None:
        scratch = new_scratch(tableau, y0.shape[0])
    integrate_fields(kind, prm, y0, span, forcing, tableau, control, guard, stops, out,
                     scratch)
    return outcome_from_fields(scratch)


def outcome_from_fields(scratch):
    """The Outcome that :func:`store_outcome` wrote into ``scratch`` (its arrays copies)."""
    fields, ends = scratch.outcome, scratch.outcome_states
    status, reason, index, n_out, nfev, nsteps, nrej = (
        int(fields[k]) for k in (0, 1, 2, 3, 6, 7, 8))
    return Outcome(status, reason, index, n_out, float(fields[4]), float(fields[5]), nfev,
                   nsteps, nrej, ends[0].copy(), ends[1].copy())
