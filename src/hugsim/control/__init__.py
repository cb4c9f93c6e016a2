"""Controllers with explicit state, run at a sample rate with a zero-order hold."""

from .autopilot import DepthAutopilot, HeadingAutopilot, PitchAutopilot, SpeedAutopilot, wrap_angle
from .lqr import LQR
from .pid import PID
from .sampled import HoldStepper, simulate_sampled

__all__ = ["LQR", "PID", "DepthAutopilot", "HeadingAutopilot", "HoldStepper", "PitchAutopilot",
           "SpeedAutopilot", "simulate_sampled", "wrap_angle"]
