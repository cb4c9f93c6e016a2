"""Operating points, linearization, modal analysis and the linear range of a GliderModel."""

from .cases import TrimCase
from .linearize import LinearModel, linearize, linearize_function, to_nlsys
from .modes import Mode, format_modes, modes, stability_verdict
from .trim import (
    OperatingPoint,
    TrimError,
    find_operating_point,
    shallowest_glide,
    trim_glide,
    trim_level_flight,
    trim_spiral,
    trim_straight,
)
from .validity import (
    LinearRange,
    StepComparison,
    StepRunStopped,
    compare_step,
    format_linear_ranges,
    linear_range,
    linear_ranges,
)

__all__ = [
    "LinearModel", "LinearRange", "Mode", "OperatingPoint", "StepComparison", "StepRunStopped",
    "TrimCase", "TrimError", "compare_step", "find_operating_point", "format_linear_ranges",
    "format_modes", "linear_range", "linear_ranges", "linearize", "linearize_function",
    "modes", "shallowest_glide", "stability_verdict", "to_nlsys", "trim_glide",
    "trim_level_flight", "trim_spiral", "trim_straight",
]
