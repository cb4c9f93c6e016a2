"""hugsim: a simulator for hybrid underwater gliders (Latifah et al. 2023, and beyond).

Quick start::

    import hugsim
    vehicle = hugsim.load_vehicle("hug-consistent")
    model = hugsim.GliderModel(vehicle, "longitudinal")
    result = hugsim.simulate(model, hugsim.Inputs(thrust=1.0), duration_s=200)
    print(result.summary()["max_surge_speed_ms"])
"""

from ._version import __version__
from .ensemble import simulate_many, vary_vehicle
from .inputs import InputLimitError, Inputs, Schedule
from .model import GliderModel
from .params import (
    UnphysicalVehicleError,
    UnphysicalVehicleWarning,
    Vehicle,
    VehicleFileError,
    load_vehicle,
    preset_names,
    validate_vehicle,
)
from .results import SimResult
from .simulate import DivergenceGuard, depth_reached, simulate, surfaced

__all__ = [
    "DivergenceGuard", "GliderModel", "InputLimitError", "Inputs", "Schedule", "SimResult",
    "UnphysicalVehicleError", "UnphysicalVehicleWarning", "Vehicle", "VehicleFileError",
    "__version__", "depth_reached", "load_vehicle", "preset_names", "simulate",
    "simulate_many", "surfaced", "validate_vehicle", "vary_vehicle",
]
