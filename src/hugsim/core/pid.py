"""One sample of a PID controller, compiled: anti-windup by conditional integration, the
derivative on the measurement through a first-order filter, output limits, a bias
(:class:`hugsim.control.PID` keeps the state and calls this; the compiled mission legs call
it on their own state arrays).

    u = bias + kp e + ki int(e) - kd d(measurement)/dt, clipped to [lo, hi]
"""

from .jit import kernel

# a controller's constants and its state, as float64 arrays
PID_KP, PID_KI, PID_KD, PID_LO, PID_HI, PID_TAU, PID_BIAS = range(7)
N_PID_GAINS = 7
PID_INTEGRAL, PID_DERIVATIVE, PID_LAST, PID_HAS_LAST = range(4)
N_PID_STATE = 4


@kernel
def pid_step(gains, state, setpoint, measurement, dt):
    """(command, integral, derivative) after one sample of ``dt`` seconds: the command for
    the next ``dt``, and the new integral and filtered derivative (the last measurement
    becomes ``measurement``). ``gains``: (kp, ki, kd, lo, hi, tau, bias); ``state``:
    (integral, derivative, last measurement, whether there was one)."""
    kp, ki, kd, lo, hi, tau, bias = gains
    integral, derivative, last, has_last = state
    error = setpoint - measurement
    if has_last:
        raw = (measurement - last) / dt
        a = dt / (tau + dt)  # first-order filter, exact for tau = 0
        derivative += a * (raw - derivative)
    unclipped = bias + kp * error + ki * integral - kd * derivative
    # conditional integration: integrate unless saturated and the error pushes further
    pushes_out = (unclipped >= hi and ki * error > 0) or (unclipped <= lo and ki * error < 0)
    if not pushes_out:
        integral += error * dt
    out = bias + kp * error + ki * integral - kd * derivative
    return min(max(out, lo), hi), integral, derivative


@kernel(inline="always")
def pid_update(gains, state, setpoint, measurement, dt):
    """:func:`pid_step` on a controller's ``gains`` (PID_*) and ``state`` arrays, the state
    updated in place; returns the command."""
    out, state[PID_INTEGRAL], state[PID_DERIVATIVE] = pid_step(
        (gains[PID_KP], gains[PID_KI], gains[PID_KD], gains[PID_LO], gains[PID_HI],
         gains[PID_TAU], gains[PID_BIAS]),
        (state[PID_INTEGRAL], state[PID_DERIVATIVE], state[PID_LAST],
         state[PID_HAS_LAST] != 0.0), setpoint, measurement, dt)
    state[PID_LAST], state[PID_HAS_LAST] = measurement, 1.0
    return out
