"""A glide leg's yo-yo logic, sample by sample, and the loop of holds that flies it in one
compiled call (:mod:`hugsim.mission.run` keeps the leg objects; the numbers are here).

Each sample the leg looks at the depth z and its rate (eq. 2) and decides its phase: a
descent inflects (turns to the climb set point) once the depth it would still travel while
the pump reverses the net buoyancy reaches the lower limit; an ascent inflects likewise at
the upper limit; an inflection ends when the vertical speed has changed sign. What the
prediction missed at one inflection corrects the next of its kind (``G_CORR_*``). The
travel while turning: the vertical speed falls like sqrt(net buoyancy) while the buoyancy
ramps to zero at the pump's rate, 2/3 |zdot| |Delta_B| / rate, plus the pump's lag times
|zdot|; pumping out is power-limited at depth (``core.actuator_dynamics``).

The leg's state is a float64 array (``G_*``), its constants another (``GP_*``), the state
indices an int64 array (``GI_*``), and each turn reached is a row (kind, limit, reached
depth) of ``turns``. :func:`fly_glide` repeats decide - record - hold until the leg is done,
the mission's time limit, a full output buffer, or a divergence (:mod:`hugsim.core.holds`).
"""

from typing import NamedTuple

import numpy as np

from .actuator_dynamics import pump_power_rate_limit
from .holds import FLY_DIVERGED, FLY_DONE, FLY_FULL, FLY_TIME_LIMIT, hold_commands, record_sample
from .jit import kernel
from .kinematics import position_rates

# phases (the indices of hugsim.mission.run.PHASES)
DESCENT, INFLECTION, ASCENT = 0, 1, 2
# what an inflection turns at: none, the bottom, the top, or the leg's entry
TURN_NONE, TURN_BOTTOM, TURN_TOP, TURN_ENTRY_BOTTOM, TURN_ENTRY_TOP = 0, 1, 2, 3, 4
# the kind of a recorded turn (column 0 of ``turns``)
AT_BOTTOM, AT_TOP = 0.0, 1.0
# the leg's state
G_PHASE, G_TURNING, G_DIVES, G_YOYOS_DONE, G_EXTREME = 0, 1, 2, 3, 4
G_CORR_BOTTOM, G_CORR_TOP, G_T0, G_N_TURNS = 5, 6, 7, 8
N_GLIDE_STATE = 9
# the leg's constants: limits [m], yo-yos, time-out [s] (NaN: none), the surface layer
# [m], the pump's lag [s] and rate [N/s], the dive's and the climb's buoyancy commands [N]
GP_BOTTOM, GP_TOP, GP_YOYOS, GP_DURATION, GP_SURFACE_LAYER = 0, 1, 2, 3, 4
GP_LAG, GP_RATE, GP_DIVE_B, GP_CLIMB_B = 5, 6, 7, 8
N_GLIDE_PARAMS = 9
# state indices: depth, buoyancy actuator, then phi, theta, psi, u, v, w (-1: not a state)
GI_Z, GI_B, GI_ATTITUDE = 0, 1, 2
N_GLIDE_INDICES = 8


class GlideLeg(NamedTuple):
    """A glide leg for :func:`fly_glide`: its state (G_*), constants (GP_*), state indices
    (GI_*), turns buffer, and the dive's and the climb's command vectors (N_INPUTS)."""

    state: np.ndarray
    params: np.ndarray
    indices: np.ndarray
    turns: np.ndarray
    dive: np.ndarray
    climb: np.ndarray


@kernel(inline="always")
def _state(x, i):
    return x[i] if i >= 0 else 0.0


@kernel
def depth_rate(x, idx):
    """dz/dt in NED (eq. 2), the states the model lacks taken as 0."""
    a = GI_ATTITUDE
    return position_rates(_state(x, idx[a]), _state(x, idx[a + 1]), _state(x, idx[a + 2]),
                          _state(x, idx[a + 3]), _state(x, idx[a + 4]),
                          _state(x, idx[a + 5]))[2]


@kernel
def travel_while_turning(x, zdot, toward_b, gp, idx, prm, water):
    """Depth still travelled while the pump reverses the net buoyancy toward the command
    ``toward_b`` [N] (the module docstring)."""
    b = x[idx[GI_B]]
    rate = gp[GP_RATE]
    if toward_b > b:  # pumping out: power-limited at depth
        rate = min(rate, pump_power_rate_limit(x[idx[GI_Z]], prm, water))
    return abs(zdot) * (2.0 / 3.0 * abs(b) / rate + gp[GP_LAG])


@kernel(inline="always")
def _climbing(gs):
    """Whether the climb set point is commanded: ascending, or turning up."""
    turning = gs[G_TURNING]
    return gs[G_PHASE] == ASCENT or (gs[G_PHASE] == INFLECTION and (
        turning == TURN_BOTTOM or turning == TURN_ENTRY_BOTTOM))


@kernel(inline="always")
def _record(gs, turns, kind, limit):
    """A turn reached: its row in ``turns``, and what the prediction missed there into the
    next turn of its kind."""
    n = int(gs[G_N_TURNS])
    turns[n, 0], turns[n, 1], turns[n, 2] = kind, limit, gs[G_EXTREME]
    gs[G_N_TURNS] = n + 1
    if kind == AT_BOTTOM:
        gs[G_CORR_BOTTOM] += gs[G_EXTREME] - limit
    else:
        gs[G_CORR_TOP] += limit - gs[G_EXTREME]


@kernel
def glide_decide(gs, gp, idx, turns, t, x, prm, water):
    """One sample of the yo-yo at time t in state x: updates the leg's state ``gs`` (its
    phase in ``gs[G_PHASE]``) and returns (climbing, done): whether the climb set point
    is commanded, and whether the leg is over (its time-out, or the last climb at the top)."""
    z, zdot = x[idx[GI_Z]], depth_rate(x, idx)
    top = gp[GP_TOP]
    duration = gp[GP_DURATION]
    if duration == duration and t - gs[G_T0] >= duration:
        return False, True
    if gs[G_PHASE] == DESCENT:
        gs[G_EXTREME] = max(gs[G_EXTREME], z)
        stop = z + travel_while_turning(x, zdot, gp[GP_CLIMB_B], gp, idx, prm, water)
        if stop >= gp[GP_BOTTOM] - gs[G_CORR_BOTTOM]:
            gs[G_PHASE], gs[G_TURNING] = INFLECTION, TURN_BOTTOM
    elif gs[G_PHASE] == ASCENT:
        gs[G_EXTREME] = min(gs[G_EXTREME], z)
        if gs[G_DIVES] == gp[GP_YOYOS]:  # the last climb ends the leg at the top
            floating = z <= gp[GP_SURFACE_LAYER] and zdot > -1e-3
            if z <= top or floating:
                _record(gs, turns, AT_TOP, top)
                gs[G_YOYOS_DONE] += 1
                return True, True
        elif z - travel_while_turning(x, zdot, gp[GP_DIVE_B], gp, idx, prm, water) \
                <= top + gs[G_CORR_TOP]:
            gs[G_PHASE], gs[G_TURNING] = INFLECTION, TURN_TOP
    if gs[G_PHASE] == INFLECTION:
        climbing = _climbing(gs)
        gs[G_EXTREME] = max(gs[G_EXTREME], z) if climbing else min(gs[G_EXTREME], z)
        if climbing and zdot < 0:  # turned round: rising
            if gs[G_TURNING] == TURN_BOTTOM:
                _record(gs, turns, AT_BOTTOM, gp[GP_BOTTOM])
                gs[G_DIVES] += 1
            gs[G_PHASE], gs[G_EXTREME] = ASCENT, z
        elif not climbing and zdot > 0:  # turned round: sinking
            if gs[G_TURNING] == TURN_TOP:
                _record(gs, turns, AT_TOP, top)
                if gs[G_DIVES] > gs[G_YOYOS_DONE]:
                    gs[G_YOYOS_DONE] += 1
            gs[G_PHASE], gs[G_EXTREME] = DESCENT, z
    return _climbing(gs), False


@kernel
def fly_glide(kind, prm, water, leg, x, t, dt, t_max, hold, scratch, samples):
    """Fly the glide ``leg`` from (t, x) in samples of dt: stop with full buffers (``samples``
    or ``leg.turns``), decide
    (:func:`glide_decide`), stop if the leg is done or t >= t_max, record the sample (t, x,
    the commands, the phase) in the next row of ``samples``, hold the commands (the dive's
    or the climb's) for dt (:func:`hugsim.core.holds.hold_commands`), repeat. ``x`` is
    advanced in place.

    Returns (samples written, FLY_*, t); with FLY_DIVERGED the hold's Outcome is stored in
    ``scratch``.
    """
    gs = leg.state
    n = 0
    while True:
        # full buffers (a decision records at most one turn): before deciding, so that
        # the next call decides this sample
        if n == samples.t.shape[0] or int(gs[G_N_TURNS]) == leg.turns.shape[0]:
            return n, FLY_FULL, t
        climbing, done = glide_decide(gs, leg.params, leg.indices, leg.turns, t, x, prm,
                                      water)
        if done:
            return n, FLY_DONE, t
        if t >= t_max:
            return n, FLY_TIME_LIMIT, t
        u = leg.climb if climbing else leg.dive
        record_sample(n, t, x, u, gs[G_PHASE], samples)
        n += 1
        if not hold_commands(kind, prm, water, x, t, dt, u, hold, scratch):
            return n, FLY_DIVERGED, t
        t = t + dt
