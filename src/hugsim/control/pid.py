"""PID with explicit state: anti-windup by conditional integration, derivative on the
measurement through a first-order filter, output limits, a feedforward bias.

The controller holds its state (integral, filtered derivative, last measurement) as plain
attributes that the caller can read and reset; nothing is hidden in the ODE right-hand side.
It is meant to run at a fixed sample rate with a zero-order hold (see
:func:`hugsim.control.simulate_sampled`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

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
        error = setpoint - measurement
        if self.last_measurement is not None:
            raw = (measurement - self.last_measurement) / dt
            a = dt / (self.derivative_tau_s + dt)  # first-order filter, exact for tau = 0
            self.derivative += a * (raw - self.derivative)
        self.last_measurement = measurement
        unclipped = self.bias + self.kp * error + self.ki * self.integral \
            - self.kd * self.derivative
        # conditional integration: integrate unless saturated and the error pushes further
        pushes_out = (unclipped >= self.output_max and self.ki * error > 0) or \
            (unclipped <= self.output_min and self.ki * error < 0)
        if not pushes_out:
            self.integral += error * dt
        out = self.bias + self.kp * error + self.ki * self.integral - self.kd * self.derivative
        return min(max(out, self.output_min), self.output_max)
