"""PID with explicit state: anti-windup by conditional integration, derivative on the
measurement through a first-order filter, output limits, a feedforward bias.

The controller holds its state (integral, filtered derivative, last measurement) as plain
attributes that the caller can read and reset; nothing is hidden in the ODE right-hand side.
It is meant to run at a fixed sample rate with a zero-order hold (see
:func:`hugsim.control.simulate_sampled`). The arithmetic of a sample is the compiled
:func:`hugsim.core.pid.pid_step`, which the compiled mission legs share.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..core.pid import PID_DERIVATIVE, PID_HAS_LAST, PID_INTEGRAL, PID_LAST, pid_step
from ..errors import UserError


@dataclass
class PID:
    """u = bias + kp e + ki int(e) - kd d(measurement)/dt, clipped to [output_min, output_max].

    Gains carry the sign of the plant: a moving mass shifted forward pitches the nose down,
    so a pitch autopilot on ``mass_shift`` has negative gains.
    """

    kp: float
    ki: float = 0.0
    kd: float = 0.0
    output_min: float = -math.inf
    output_max: float = math.inf
    derivative_tau_s: float = 0.0
    bias: float = 0.0
    integral: float = 0.0
    derivative: float = 0.0
    last_measurement: float | None = None

    def __post_init__(self):
        if not self.output_min < self.output_max:
            raise UserError(f"output_min = {self.output_min} must be below output_max = "
                             f"{self.output_max}")
        if self.derivative_tau_s < 0:
            raise UserError(f"derivative_tau_s = {self.derivative_tau_s} must be >= 0")

    def reset(self) -> None:
        self.integral, self.derivative, self.last_measurement = 0.0, 0.0, None

    def update(self, setpoint: float, measurement: float, dt: float) -> float:
        """One sample: the command for the next ``dt`` seconds."""
        if not dt > 0:
            raise UserError(f"dt = {dt} must be > 0")
        out, self.integral, self.derivative = pid_step(self._gains(), self._state(),
                                                       float(setpoint), float(measurement),
                                                       float(dt))
        self.last_measurement = measurement
        return out

    def _gains(self) -> tuple:
        """The gains in the order of :func:`hugsim.core.pid.pid_step` (PID_KP ...)."""
        return (float(self.kp), float(self.ki), float(self.kd), float(self.output_min),
                float(self.output_max), float(self.derivative_tau_s), float(self.bias))

    def _state(self) -> tuple:
        """The state in the order of :func:`hugsim.core.pid.pid_step` (PID_INTEGRAL ...)."""
        has_last = self.last_measurement is not None
        return (float(self.integral), float(self.derivative),
                float(self.last_measurement) if has_last else 0.0, has_last)

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """(gains, state): this controller as the arrays of :func:`hugsim.core.pid.pid_update`
        (a compiled loop runs it on them; :meth:`set_state` takes the state back)."""
        return np.array(self._gains()), np.array(self._state(), dtype=float)

    def set_state(self, state: np.ndarray) -> None:
        """Take back the state of :meth:`arrays` after a compiled loop ran the controller."""
        self.integral, self.derivative = float(state[PID_INTEGRAL]), float(state[PID_DERIVATIVE])
        self.last_measurement = float(state[PID_LAST]) if state[PID_HAS_LAST] else None
