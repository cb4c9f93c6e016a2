"""hugsim: a simulator for hybrid underwater gliders (Latifah et al. 2023, and beyond).

Quick start::

    import hugsim
    vehicle = hugsim.load_vehicle("hug-consistent")
    model = hugsim.GliderModel(vehicle, "longitudinal")
    result = hugsim.simulate(model, hugsim.Inputs(thrust=1.0), duration_s=200)
    print(result.summary()["max_surge_speed_ms"])

or, with the problem and the solver as objects::

    problem = hugsim.Problem(model, hugsim.Inputs(thrust=1.0), duration_s=200)
    result = hugsim.solve(problem, hugsim.Dopri5(rtol=1e-8))
    print(result.outcome.reason)
"""

from ._version import __version__
from .ensemble import simulate_many, vary_vehicle
from .errors import UserError
from .events import depth_reached, surfaced
from .inputs import InputLimitError, Inputs, Schedule
from .model import GliderModel
from .outcome import Outcome, StopReason
from .params import (
    UnphysicalVehicleError,
    UnphysicalVehicleWarning,
    Vehicle,
    VehicleFileError,
    load_vehicle,
    preset_names,
    validate_vehicle,
)
from .problem import DivergenceGuard, Problem
from .results import SimResult
from .simulate import simulate
from .solve import solve
from .solvers import RK4, Dopri5, Scipy

__all__ = [
    "RK4", "DivergenceGuard", "Dopri5", "GliderModel", "InputLimitError", "Inputs", "Outcome",
    "Problem", "Schedule", "Scipy", "SimResult", "StopReason", "UnphysicalVehicleError",
    "UnphysicalVehicleWarning", "UserError", "Vehicle", "VehicleFileError", "__version__",
    "depth_reached", "load_vehicle", "preset_names", "simulate", "simulate_many", "solve",
    "surfaced", "validate_vehicle", "vary_vehicle",
]
