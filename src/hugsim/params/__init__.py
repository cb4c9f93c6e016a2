"""Vehicle description: dataclasses in SI units, TOML loading, physical validation."""

from .errors import Finding, UnphysicalVehicleError, UnphysicalVehicleWarning, VehicleFileError
from .load import load_vehicle, preset_names, resolve_vehicle_path, vehicle_from_dict
from .validate import validate_vehicle
from .vehicle import (
    Actuators,
    AddedMass,
    BuoyancyEngine,
    Damping,
    Energy,
    Environment,
    Equations,
    Fin,
    Hydrostatics,
    Inertia,
    LiftDrag,
    MovingMass,
    RigidBody,
    Thruster,
    TunnelThruster,
    Vehicle,
)

__all__ = [
    "Actuators", "AddedMass", "BuoyancyEngine", "Damping", "Energy", "Environment",
    "Equations", "Fin", "Finding",
    "Hydrostatics", "Inertia", "LiftDrag", "MovingMass", "RigidBody", "Thruster", "TunnelThruster",
    "UnphysicalVehicleError", "UnphysicalVehicleWarning", "Vehicle", "VehicleFileError",
    "load_vehicle", "preset_names", "resolve_vehicle_path", "validate_vehicle",
    "vehicle_from_dict",
]
