"""Read a vehicle from a TOML file or a built-in preset name.

Every key is checked: unknown keys, missing required keys, wrong types and invalid choices
raise :class:`VehicleFileError` naming the field. Physical consistency is then checked by
:func:`validate_vehicle`.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from pathlib import Path

from ..files import builtin_names, read_toml, resolve_builtin
from .errors import UnphysicalVehicleError, UnphysicalVehicleWarning, VehicleFileError
from .validate import validate_vehicle
from .vehicle import (
    ADDED_MASS_NAMES,
    BUOYANCY_MODEL_CHOICES,
    CG_FORMULA_CHOICES,
    CORIOLIS_CHOICES,
    DAMPING_TERMS,
    HYDRODYNAMIC_MODEL_CHOICES,
    LIFT_DRAG_TERMS,
    RESTORING_CHOICES,
    TRANSLATIONAL_DAMPING_TERMS,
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

_VEHICLE_DIR = "data/vehicles"

REQUIRED, OPTIONAL = True, False
# section -> {key: (kind, required)}; kind is "num", "vec3", "str", or a tuple of choices
_SCHEMA = {
    "vehicle": {"name": ("str", REQUIRED), "description": ("str", OPTIONAL),
                "length_m": ("num", REQUIRED), "diameter_m": ("num", REQUIRED)},
    "environment": {"water_density_kgm3": ("num", REQUIRED), "gravity_ms2": ("num", REQUIRED)},
    "rigid_body": {"mass_kg": ("num", REQUIRED), "cg_m": ("vec3", REQUIRED)},
    "rigid_body.inertia_kgm2": {k: ("num", k in ("Ixx", "Iyy", "Izz"))
                                for k in ("Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz")},
    "hydrostatics": {"displaced_volume_m3": ("num", REQUIRED), "cb_m": ("vec3", REQUIRED)},
    "added_mass": {k: ("num", OPTIONAL) for k in ADDED_MASS_NAMES},
    "damping": {k: ("num", OPTIONAL) for k in DAMPING_TERMS},
    "thruster": {"max_thrust_N": ("num", REQUIRED), "position_m": ("vec3", OPTIONAL)},
    "elevator": {"force_coefficient": ("num", REQUIRED), "moment_coefficient": ("num", REQUIRED),
                 "min_deg": ("num", REQUIRED), "max_deg": ("num", REQUIRED)},
    "rudder": {"force_coefficient": ("num", REQUIRED), "moment_coefficient": ("num", REQUIRED),
               "min_deg": ("num", REQUIRED), "max_deg": ("num", REQUIRED),
               "roll_arm_z_m": ("num", OPTIONAL)},
    "stern_thruster": {"max_thrust_N": ("num", REQUIRED), "position_m": ("vec3", REQUIRED)},
    "bow_thruster": {"max_thrust_N": ("num", REQUIRED), "position_m": ("vec3", REQUIRED)},
    "moving_mass": {"mass_kg": ("num", REQUIRED), "stroke_min_m": ("num", REQUIRED),
                    "stroke_max_m": ("num", REQUIRED),
                    "cg_formula": (CG_FORMULA_CHOICES, OPTIONAL),
                    "rest_x_m": ("num", OPTIONAL), "hull_mass_kg": ("num", OPTIONAL),
                    "hull_cg_x_m": ("num", OPTIONAL), "total_mass_kg": ("num", OPTIONAL)},
    "buoyancy_engine": {"volume_min_L": ("num", REQUIRED), "volume_max_L": ("num", REQUIRED),
                        "model": (BUOYANCY_MODEL_CHOICES, OPTIONAL),
                        "max_change_N": ("num", OPTIONAL),
                        "drag_coefficient": ("num", OPTIONAL), "area_m2": ("num", OPTIONAL)},
    "equations": {"coriolis": (CORIOLIS_CHOICES, OPTIONAL),
                  "restoring": (RESTORING_CHOICES, OPTIONAL)},
    "hydrodynamics": {"model": (HYDRODYNAMIC_MODEL_CHOICES, OPTIONAL)},
    "lift_drag": {k: ("num", OPTIONAL) for k in LIFT_DRAG_TERMS},
    "energy": {f.name: ("num", OPTIONAL) for f in dataclasses.fields(Energy)},
    "actuators": {f.name: ("num", OPTIONAL) for f in dataclasses.fields(Actuators)},
    # who wrote the file (hugsim calibrate); recorded, not part of the vehicle
    "provenance": {k: ("str", OPTIONAL)
                   for k in ("written_by", "hugsim_version", "date", "base_vehicle")},
}
_OPTIONAL_SECTIONS = ("stern_thruster", "bow_thruster", "equations", "added_mass", "damping",
                      "hydrodynamics", "lift_drag", "energy", "actuators", "provenance")


def preset_names() -> list[str]:
    """Names of the built-in vehicle presets."""
    return builtin_names(_VEHICLE_DIR)


def resolve_vehicle_path(name_or_path: str | Path) -> Path:
    """A preset name or a path to a TOML file -> the file's path."""
    return resolve_builtin(name_or_path, _VEHICLE_DIR, "vehicle", VehicleFileError,
                           builtin_word="preset")


def load_vehicle(name_or_path: str | Path, *, allow_unphysical: bool = False) -> Vehicle:
    """Load and validate a vehicle from a preset name or a TOML file.

    Parameters
    ----------
    name_or_path
        A built-in preset (``hugsim.params.preset_names()``) or a path to a TOML file.
    allow_unphysical
        Load a vehicle that breaks physical-consistency rules (for example the paper's
        printed parameters), issuing an :class:`UnphysicalVehicleWarning` that lists them.
        Without it such a vehicle raises :class:`UnphysicalVehicleError`.
    """
    path = resolve_vehicle_path(name_or_path)
    data = read_toml(path, VehicleFileError)
    vehicle = vehicle_from_dict(data, source=str(path))
    findings = validate_vehicle(vehicle)
    if findings:
        if not allow_unphysical:
            raise UnphysicalVehicleError(vehicle.name, findings)
        listing = "\n".join(f"  - {f}" for f in findings)
        warnings.warn(f"vehicle {vehicle.name!r} loaded although physically inconsistent:\n"
                      f"{listing}", UnphysicalVehicleWarning, stacklevel=2)
    return vehicle


def _check_section(data: dict, section: str, where: str) -> dict:
    schema = _SCHEMA[section]
    table = data
    for part in section.split("."):
        table = table.get(part) if isinstance(table, dict) else None
    if table is None:  # an absent optional section: its defaults apply
        missing = [k for k, (_, required) in schema.items() if required]
        if section not in _OPTIONAL_SECTIONS and missing:
            raise VehicleFileError(f"{where}: missing table [{section}] (required fields: "
                                   f"{', '.join(missing)})")
        return {}
    if not isinstance(table, dict):
        raise VehicleFileError(f"{where}: [{section}] must be a table")
    out = {}
    for key, value in table.items():
        if isinstance(value, dict) and f"{section}.{key}" in _SCHEMA:
            continue
        if key not in schema:
            allowed = ", ".join(schema)
            raise VehicleFileError(f"{where}: unknown field {section}.{key} (allowed: {allowed})")
        kind, _ = schema[key]
        out[key] = _convert(value, kind, f"{section}.{key}", where)
    for key, (_, required) in schema.items():
        if required and key not in out:
            raise VehicleFileError(f"{where}: missing required field {section}.{key}")
    return out


def _is_finite_number(value) -> bool:
    return (isinstance(value, (int, float)) and not isinstance(value, bool)
            and math.isfinite(value))


def _convert(value, kind, field, where):
    if kind == "num":
        if not _is_finite_number(value):
            raise VehicleFileError(f"{where}: {field} = {value!r} must be a finite number")
        return float(value)
    if kind == "vec3":
        if (not isinstance(value, list) or len(value) != 3
                or not all(_is_finite_number(v) for v in value)):
            raise VehicleFileError(f"{where}: {field} = {value!r} must be a list of 3 finite "
                                   "numbers [m]")
        return tuple(float(v) for v in value)
    if kind == "str":
        if not isinstance(value, str):
            raise VehicleFileError(f"{where}: {field} = {value!r} must be a string")
        return value
    if value not in kind:
        raise VehicleFileError(f"{where}: {field} = {value!r} is not one of {', '.join(kind)}")
    return value


def vehicle_from_dict(data: dict, *, source: str = "<dict>") -> Vehicle:
    """Build a :class:`Vehicle` from the parsed TOML tables (field checks only)."""
    top_allowed = {s.split(".")[0] for s in _SCHEMA}
    for key in data:
        if key not in top_allowed:
            raise VehicleFileError(f"{source}: unknown section [{key}] "
                                   f"(allowed: {', '.join(sorted(top_allowed))})")
    for section in top_allowed:
        if section not in _OPTIONAL_SECTIONS and section not in data:
            raise VehicleFileError(f"{source}: missing section [{section}]")
    sec = {name: _check_section(data, name, source) for name in _SCHEMA}
    rb = sec["rigid_body"]
    hydro = sec["hydrodynamics"].get("model", "derivatives")
    if hydro == "angle-of-attack":
        doubled = sorted(set(sec["damping"]) & set(TRANSLATIONAL_DAMPING_TERMS))
        if doubled:
            raise VehicleFileError(
                f"{source}: damping.{doubled[0]} with hydrodynamics.model = 'angle-of-attack': "
                "drag and lift come from [lift_drag]; [damping] may hold only rotational "
                f"terms (remove {', '.join(doubled)})")
    elif "lift_drag" in data:
        raise VehicleFileError(f"{source}: [lift_drag] is used only with [hydrodynamics] "
                               "model = 'angle-of-attack'")
    return Vehicle(
        name=sec["vehicle"]["name"],
        description=sec["vehicle"].get("description", ""),
        length_m=sec["vehicle"]["length_m"],
        diameter_m=sec["vehicle"]["diameter_m"],
        environment=Environment(**sec["environment"]),
        rigid_body=RigidBody(mass_kg=rb["mass_kg"], cg_m=rb["cg_m"],
                             inertia=Inertia(**sec["rigid_body.inertia_kgm2"])),
        hydrostatics=Hydrostatics(**sec["hydrostatics"]),
        added_mass=AddedMass(sec["added_mass"]),
        damping=Damping(sec["damping"]),
        thruster=Thruster(**sec["thruster"]),
        elevator=Fin(**sec["elevator"]),
        rudder=Fin(**sec["rudder"]),
        stern_thruster=TunnelThruster(**sec["stern_thruster"]),
        bow_thruster=TunnelThruster(**sec["bow_thruster"]),
        moving_mass=MovingMass(**sec["moving_mass"]),
        buoyancy_engine=BuoyancyEngine(**sec["buoyancy_engine"]),
        equations=Equations(**sec["equations"]),
        hydrodynamic_model=hydro,
        lift_drag=LiftDrag(**sec["lift_drag"]),
        energy=Energy(**sec["energy"]),
        actuators=Actuators(**sec["actuators"]),
        source=source,
    )
