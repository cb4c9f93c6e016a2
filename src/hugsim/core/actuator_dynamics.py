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

    d(Delta_B)/dt <= rho g eta P / (rho g max(z, 0) + p_atm)

(hydraulic power eta P against the absolute ambient pressure).
"""


from . import layout as L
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
def pump_power_rate_limit(depth, prm):
    """d(Delta_B)/dt [N/s] that the pump's power allows at ``depth`` [m] (>= 0; a scalar or
    an array): rho g eta P / (rho g depth + p_atm)."""
    return prm[L.P_PUMP_POWER_RATE] / (prm[L.P_RHO] * prm[L.P_G] * depth + prm[L.P_P_ATM])


@kernel
def actuator_rates(x, n_body, depth, commands, prm, dx):
    """dx[n_body + k] = the rate of actuator k (see the module docstring)."""
    for k in range(L.N_ACTUATORS):
        lo, hi = prm[L.P_ACT_LO + k], prm[L.P_ACT_HI + k]
        target = min(max(commands[L.ACTUATED_INPUTS[k]], lo), hi)
        rate = (target - x[n_body + k]) / prm[L.P_ACT_TAU + k]
        up = prm[L.P_ACT_RATE + k]
        if k == 0:  # the pump: power-limited against the ambient pressure
            up = min(up, pump_power_rate_limit(max(depth, 0.0), prm))
        dx[n_body + k] = min(max(rate, -prm[L.P_ACT_RATE + k]), up)
