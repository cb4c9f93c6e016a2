"""A propelled leg's logic, sample by sample, and the loop of holds that flies it in one
compiled call (:mod:`hugsim.mission.run` keeps the leg objects; the numbers are here).

Each sample the leg adds the horizontal track since the last sample to its odometer,
decides whether it is done (its distance, its time-out, or the altitude over the sea
floor), and runs its autopilots (:mod:`hugsim.core.pid`): the depth loop (a PID on z; in a
cascade its output is the pitch reference of an inner PID on theta), and the speed loop (a
PID on u -> thrust fraction), over the trimmed commands. It records (t, depth error,
relative speed error) for the leg's report, the last sample included.

The leg's state and constants are float64 arrays (``TS_*``, ``TP_*``), the state and input
indices an int64 array (``TI_*``); each PID has its gains and state arrays (rows of
``gains`` and ``pids``: the depth loop, the inner pitch loop, the speed loop).
"""

import math
from typing import NamedTuple

import numpy as np

from . import layout as L
from .holds import FLY_DIVERGED, FLY_DONE, FLY_FULL, FLY_TIME_LIMIT, hold_commands, record_sample
from .jit import kernel
from .pid import pid_update

PROPELLED = 3  # the phase (index of hugsim.mission.run.PHASES)
# the leg's state: the odometer [m], the last horizontal position [m], the start [s], the
# report rows written
TS_DISTANCE, TS_LAST_X, TS_LAST_Y, TS_T0, TS_N_REPORT = range(5)
N_TRANSECT_STATE = 5
# the leg's constants: distance [m], time-out [s], minimum altitude [m] (NaN: none), the
# sea floor's depth [m], the depth [m] and speed [m/s] to hold, whether the depth loop has
# an inner pitch loop (1) or commands its actuator itself (0)
TP_DISTANCE, TP_DURATION, TP_MIN_ALTITUDE, TP_SEAFLOOR, TP_DEPTH, TP_SPEED, TP_CASCADE = range(7)
N_TRANSECT_PARAMS = 7
# indices: the states x, y (-1: none), z, u; the states the depth, pitch and speed loops
# measure; the inputs the depth loop and the speed loop command
TI_X, TI_Y, TI_Z, TI_U, TI_DEPTH_STATE, TI_PITCH_STATE, TI_SPEED_STATE = range(7)
TI_DEPTH_INPUT, TI_SPEED_INPUT = 7, 8
N_TRANSECT_INDICES = 9
# rows of the gains and PID state arrays
LOOP_DEPTH, LOOP_PITCH, LOOP_SPEED = 0, 1, 2


class TransectLeg(NamedTuple):
    """A propelled leg for :func:`fly_transect`: its state (TS_*), constants (TP_*),
    indices (TI_*), the PIDs' gains and states (rows LOOP_*, :mod:`hugsim.core.pid`), the
    trimmed commands ``base`` and the commands of the sample ``commands`` (N_INPUTS each),
    and the report's rows (t, depth error, relative speed error)."""

    state: np.ndarray
    params: np.ndarray
    indices: np.ndarray
    gains: np.ndarray
    pids: np.ndarray
    base: np.ndarray
    commands: np.ndarray
    report: np.ndarray


@kernel
def transect_decide(leg, t, x, dt):
    """One sample at time t in state x: the odometer, the commands into ``leg.commands``
    (``leg.base`` with the autopilots' outputs), a report row; returns whether the leg is
    done (its commands are then not flown)."""
    ts, tp, idx, gains, pids = leg.state, leg.params, leg.indices, leg.gains, leg.pids
    base, u, report = leg.base, leg.commands, leg.report
    px = x[idx[TI_X]]
    py = x[idx[TI_Y]] if idx[TI_Y] >= 0 else 0.0
    ts[TS_DISTANCE] += math.hypot(px - ts[TS_LAST_X], py - ts[TS_LAST_Y])
    ts[TS_LAST_X], ts[TS_LAST_Y] = px, py
    z = x[idx[TI_Z]]
    distance, duration, altitude = tp[TP_DISTANCE], tp[TP_DURATION], tp[TP_MIN_ALTITUDE]
    done = (distance == distance and ts[TS_DISTANCE] >= distance) or \
        (duration == duration and t - ts[TS_T0] >= duration) or \
        (altitude == altitude and tp[TP_SEAFLOOR] - z <= altitude)
    for i in range(L.N_INPUTS):
        u[i] = base[i]
    out = pid_update(gains[LOOP_DEPTH], pids[LOOP_DEPTH], tp[TP_DEPTH],
                     x[idx[TI_DEPTH_STATE]], dt)
    if tp[TP_CASCADE] != 0.0:  # the pitch reference of the inner loop
        out = pid_update(gains[LOOP_PITCH], pids[LOOP_PITCH], out, x[idx[TI_PITCH_STATE]],
                         dt)
    u[idx[TI_DEPTH_INPUT]] = out
    u[idx[TI_SPEED_INPUT]] = pid_update(gains[LOOP_SPEED], pids[LOOP_SPEED], tp[TP_SPEED],
                                        x[idx[TI_SPEED_STATE]], dt)
    k = int(ts[TS_N_REPORT])
    report[k, 0] = t
    report[k, 1] = x[idx[TI_Z]] - tp[TP_DEPTH]
    report[k, 2] = (x[idx[TI_U]] - tp[TP_SPEED]) / tp[TP_SPEED]
    ts[TS_N_REPORT] = k + 1
    return done


@kernel
def fly_transect(kind, prm, water, leg, x, t, dt, t_max, hold, scratch, samples):
    """Fly the propelled ``leg`` from (t, x) in samples of dt, as
    :func:`hugsim.core.yoyo.fly_glide` flies a glide: stop with full buffers (``samples``
    or the report), decide (:func:`transect_decide`), stop if done or at t >= t_max,
    record, hold, repeat. Returns (samples written, FLY_*, t)."""
    n = 0
    while True:
        if n == samples.t.shape[0] or int(leg.state[TS_N_REPORT]) == leg.report.shape[0]:
            return n, FLY_FULL, t
        if transect_decide(leg, t, x, dt):
            return n, FLY_DONE, t
        if t >= t_max:
            return n, FLY_TIME_LIMIT, t
        record_sample(n, t, x, leg.commands, PROPELLED, samples)
        n += 1
        if not hold_commands(kind, prm, water, x, t, dt, leg.commands, hold, scratch):
            return n, FLY_DIVERGED, t
        t = t + dt
