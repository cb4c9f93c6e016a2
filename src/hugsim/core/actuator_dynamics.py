"""Actuator dynamics: the actuators' positions as integrated states.

Each actuated input (buoyancy change, moving-mass shift, elevator, rudder, thrust
fraction; ``layout.ACTUATED_INPUTS``) follows its command through a first-order lag with
a rate limit, the magnitude- and rate-limited servo model of ship steering machines
(Van Amerongen 1982; Fossen 2011, *Handbook of Marine Craft Hydrodynamics and Motion
Control*, on rudder servos):

    a_dot = sat_[-r, r]((sat_[lo, hi](c) - a) / tau)

The command c is clipped to the actuator's travel [lo, hi] before the lag, so a command
beyond the limits drives the actuator to its stop and no further: from inside [lo, hi]
the lag can only approach the clipped command, and the body sees the position clipped to
[lo, hi] besides (a hard stop, against the integrator's round-off). The tunnel thrusters
stay instantaneous, their commands clipped to their maximum force. The buoyancy pump's
rate of pumping out (more buoyant) is also power-limited, so it slows with depth:

    d(Delta_B)/dt <= rho g eta(p_s) P / (p_s + p_atm - p_int)

(hydraulic power eta P against the pressure difference across the hull: the sea pressure
p_s (rho g max(z, 0) in uniform water, the column's in-situ pressure in a water column,
with its in-situ density rho) plus the atmosphere outside, the hull's internal pressure p_int inside; eta(p_s) the
pump's efficiency table, or its constant efficiency). Where the difference is not
positive (near the surface of a hull sealed at 1 atm) the power sets no limit: only the
volume rate does.
"""

import math

from . import layout as L
from .environment import water_at
from .jit import kernel


@kernel
def actuator_positions(x, n_body, commands, prm, out):
    """The inputs the body feels: the actuator states clipped to their travel, and the
    tunnel-thruster commands clipped to their maximum force."""
    for i in range(L.N_INPUTS):
        out[i] = commands[i]
    out[L.U_STERN] = min(max(commands[L.U_STERN], -prm[L.P_STERN_MAX]), prm[L.P_STERN_MAX])
    out[L.U_BOW] = min(max(commands[L.U_BOW], -prm[L.P_BOW_MAX]), prm[L.P_BOW_MAX])
    for k in range(L.N_ACTUATORS):
        a = x[n_body + k]
        out[L.ACTUATED_INPUTS[k]] = min(max(a, prm[L.P_ACT_LO + k]), prm[L.P_ACT_HI + k])


@kernel
def pump_efficiency(sea_pressure, prm):
    """The pump's efficiency at ``sea_pressure`` [Pa]: its table (``P_PUMP_ETA_*``)
    interpolated linearly, the end values held outside."""
    n = max(int(prm[L.P_PUMP_ETA_ROWS]), 1)  # an unpacked vector: its first (zero) row
    at, eta = L.P_PUMP_ETA_PRESSURE, L.P_PUMP_ETA
    if sea_pressure <= prm[at]:
        return prm[eta]
    for k in range(1, n):
        hi = prm[at + k]
        if sea_pressure <= hi:
            lo = prm[at + k - 1]  # lo < sea_pressure <= hi: never a zero-width row
            w = (sea_pressure - lo) / (hi - lo)
            return prm[eta + k - 1] + w * (prm[eta + k] - prm[eta + k - 1])
    return prm[eta + n - 1]


@kernel
def pump_power_limit(rho, sea, prm):
    """d(Delta_B)/dt [N/s] that the pump's power allows in water of in-situ density rho
    [kg/m^3] at sea pressure ``sea`` [Pa]: rho g eta(p_s) P / (p_s + p_atm - p_int); inf
    (no limit) where the pressure difference across the hull is not positive."""
    dp = sea + prm[L.P_P_ATM] - prm[L.P_P_INTERNAL]
    if dp <= 0.0:  # the inside pushes the oil out: no work, no power limit
        return math.inf
    # a tiny dp gives a huge (at worst inf) limit, beyond the volume rate: no zero division
    return rho * prm[L.P_G] * pump_efficiency(sea, prm) * prm[L.P_PUMP_POWER] / dp


@kernel
def pump_power_rate_limit(depth, prm, water):
    """:func:`pump_power_limit` at ``depth`` [m] in ``water``, with the in-situ density
    and sea pressure at max(depth, 0) (``core.environment.water_at``: rho g z in uniform
    water), as the energy budget has them."""
    rho, _, sea = water_at(max(depth, 0.0), water, prm)
    return pump_power_limit(rho, sea, prm)


@kernel
def pump_power_rate_limits(depths, prm, water, out):
    """:func:`pump_power_rate_limit` at each of ``depths`` [m] in ``water``, into ``out``."""
    for i in range(depths.shape[0]):
        out[i] = pump_power_rate_limit(depths[i], prm, water)


@kernel
def actuator_rates(x, n_body, pump_limit, commands, prm, dx):
    """dx[n_body + k] = the rate of actuator k (see the module docstring), the pump's
    rate of pumping out at most ``pump_limit`` [N/s] (:func:`pump_power_limit`)."""
    for k in range(L.N_ACTUATORS):
        lo, hi = prm[L.P_ACT_LO + k], prm[L.P_ACT_HI + k]
        target = min(max(commands[L.ACTUATED_INPUTS[k]], lo), hi)
        rate = (target - x[n_body + k]) / prm[L.P_ACT_TAU + k]
        up = prm[L.P_ACT_RATE + k]
        if k == 0:  # the pump: power-limited against the ambient pressure
            up = min(up, pump_limit)
        dx[n_body + k] = min(max(rate, -prm[L.P_ACT_RATE + k]), up)
