"""Parameter paths: name, read and change vehicle parameters by dotted paths."""

from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Mapping
from functools import cache
from typing import NamedTuple

import numpy as np

from ..errors import UserError
from ..params.schema import section_named, sections
from ..params.vehicle import TRANSLATIONAL_DAMPING_TERMS, Vehicle

# ---------------------------------------------------------------------------------------
# parameter paths
# ---------------------------------------------------------------------------------------

# section name (as in vehicle files) -> attribute chain on Vehicle, for the sections that
# hold numbers (the vehicle-file schema declares them)
_SECTIONS: dict[str, tuple[str, ...]] = {
    s.name: s.attrs for s in sections()
    if s.terms is not None or any(f.kind in ("num", "optional-num", "vec3") for f in s.fields)}
# sections whose terms live in a mapping: section -> (attribute, allowed term names)
_MAPPINGS = {s.name: (s.mapping_attr, s.terms) for s in sections() if s.terms is not None}
# attribute spellings accepted for the file's section names
_SECTION_ALIASES = {"rigid_body.inertia": "rigid_body.inertia_kgm2"}
_LEAF = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)(?:\[(\d+)\])?")


class ParameterPath(NamedTuple):
    """A resolved parameter path: ``canonical`` is the spelling used in results."""

    canonical: str
    section: str
    field: str
    index: int | None


@cache
def _section_fields(section: str) -> tuple[tuple[str, ...], dict[str, int]]:
    """(scalar numeric fields, {vector field: length}) of a section, as declared."""
    fields = section_named(section).fields
    return (tuple(f.key for f in fields if f.kind in ("num", "optional-num")),
            {f.key: 3 for f in fields if f.kind == "vec3"})


def _section_paths(section: str) -> list[str]:
    if section in _MAPPINGS:
        return [f"{section}.{name}" for name in _MAPPINGS[section][1]]
    scalars, vectors = _section_fields(section)
    out = [f"{section}.{name}" for name in scalars]
    for name, size in vectors.items():
        out += [f"{section}.{name}[{i}]" for i in range(size)]
    return out


def parameter_paths(vehicle: Vehicle | None = None) -> list[str]:
    """Every parameter path that :func:`vary_vehicle` accepts, in canonical spelling.

    Parameters
    ----------
    vehicle
        If given, only the paths that take effect for it: the translational ``damping``
        terms are left out for the angle-of-attack hydrodynamic model, ``lift_drag``
        for the derivatives model.

    Returns
    -------
    list of str
    """
    out = []
    for section in _SECTIONS:
        for path in _section_paths(section):
            if vehicle is None or not _unused_reason(vehicle, section, path.split(".")[-1]):
                out.append(path)
    return out


def _unused_reason(vehicle: Vehicle, section: str, field: str) -> str:
    if (section == "damping" and field in TRANSLATIONAL_DAMPING_TERMS
            and vehicle.hydrodynamic_model == "angle-of-attack"):
        return (f"vehicle {vehicle.name!r} uses hydrodynamics.model = 'angle-of-attack', "
                "whose drag and lift come from [lift_drag]; [damping] takes only the rotational "
                f"terms there (not {', '.join(TRANSLATIONAL_DAMPING_TERMS)})")
    if section == "lift_drag" and vehicle.hydrodynamic_model != "angle-of-attack":
        return (f"vehicle {vehicle.name!r} uses hydrodynamics.model = "
                f"{vehicle.hydrodynamic_model!r}: [lift_drag] takes effect only with "
                "'angle-of-attack'; vary the [damping] terms instead")
    return ""


def resolve_path(path: str, vehicle: Vehicle | None = None) -> ParameterPath:
    """Check a parameter path and give its canonical form.

    Parameters
    ----------
    path
        ``"section.field"`` with the section names of vehicle files (``"damping.X_uu"``,
        ``"rigid_body.inertia_kgm2.Iyy"``, also spelled ``"rigid_body.inertia.Iyy"``), a
        vector component as ``"hydrostatics.cb_m[2]"``; the top-level fields are
        ``"vehicle.length_m"`` and ``"vehicle.diameter_m"``.
    vehicle
        If given, also reject a path that has no effect on this vehicle (see
        :func:`parameter_paths`).

    Returns
    -------
    ParameterPath

    Raises
    ------
    ValueError
        For an unknown section or field (naming the valid ones) or a path without effect.
    """
    if not isinstance(path, str):
        raise UserError(f"parameter path {path!r} must be a string 'section.field'")
    p = _resolve(path)
    if vehicle is not None:
        why = _unused_reason(vehicle, p.section, p.field)
        if why:
            raise UserError(f"parameter path {path!r} has no effect: {why}")
    return p


@cache
def _resolve(path: str) -> ParameterPath:
    """:func:`resolve_path` without the vehicle check (cached)."""
    if not isinstance(path, str) or "." not in path:
        raise UserError(f"parameter path {path!r} must be 'section.field' with a section out "
                         f"of {', '.join(_SECTIONS)}")
    section, leaf = path.rsplit(".", 1)
    section = _SECTION_ALIASES.get(section, section)
    if section not in _SECTIONS:
        raise UserError(f"parameter path {path!r}: unknown section {section!r} (sections: "
                         f"{', '.join(_SECTIONS)})")
    valid = _section_paths(section)
    match = _LEAF.fullmatch(leaf)
    field, index = (match.group(1), match.group(2)) if match else (leaf, None)
    index = None if index is None else int(index)
    canonical = f"{section}.{field}" + ("" if index is None else f"[{index}]")
    if canonical not in valid:
        hint = ""
        vectors = {} if section in _MAPPINGS else _section_fields(section)[1]
        if field in vectors and index is None:
            hint = f"; {section}.{field} is a vector: give one component"
        raise UserError(f"parameter path {path!r}: unknown field of [{section}]{hint} "
                         f"(valid paths: {', '.join(valid)})")
    return ParameterPath(canonical, section, field, index)


def nominal_value(vehicle: Vehicle, path: str) -> float | None:
    """The value of one parameter of ``vehicle`` (None for an unset optional field).

    Unnamed ``added_mass`` and ``damping`` terms are 0.
    """
    p = resolve_path(path)
    obj = vehicle
    for attr in _SECTIONS[p.section]:
        obj = getattr(obj, attr)
    if p.section in _MAPPINGS:
        return float(getattr(obj, _MAPPINGS[p.section][0]).get(p.field, 0.0))
    value = getattr(obj, p.field)
    if p.index is not None:
        value = value[p.index]
    return None if value is None else float(value)


def number(value, what: str) -> float:
    """``value`` as a finite float, or a UserError naming ``what``."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise UserError(f"{what} = {value!r} must be a number")
    try:
        value = float(value)
    except OverflowError:  # a 400-digit integer
        value = math.inf
    if not math.isfinite(value):
        raise UserError(f"{what} = {value!r} must be finite")
    return value


def _apply(vehicle: Vehicle, section: str, updates: dict) -> Vehicle:
    """Replace the fields ``updates`` ({field: value} or {(field, index): value}) of one
    section of ``vehicle``."""
    chain = _SECTIONS[section]
    objs = [vehicle]
    for attr in chain:
        objs.append(getattr(objs[-1], attr))
    leaf = objs[-1]
    if section in _MAPPINGS:
        attr = _MAPPINGS[section][0]
        new = dataclasses.replace(leaf, **{attr: {**getattr(leaf, attr), **updates}})
    else:
        fields = {}
        for key, value in updates.items():
            if isinstance(key, tuple):
                name, index = key
                vec = list(fields.get(name, getattr(leaf, name)))
                vec[index] = value
                fields[name] = tuple(vec)
            else:
                fields[key] = value
        new = dataclasses.replace(leaf, **fields)
    for obj, attr in zip(reversed(objs[:-1]), reversed(chain), strict=True):
        new = dataclasses.replace(obj, **{attr: new})
    return new


def vary_vehicle(vehicle: Vehicle, changes: Mapping[str, float], *,
                 relative: bool = False) -> Vehicle:
    """A copy of ``vehicle`` with the named parameters changed; nothing else changes.

    Parameters
    ----------
    vehicle
        The nominal vehicle.
    changes
        ``{path: value}`` with the paths of :func:`resolve_path` (e.g. ``"damping.X_uu"``,
        ``"added_mass.Z_wdot"``, ``"thruster.max_thrust_N"``, ``"rigid_body.mass_kg"``,
        ``"rigid_body.inertia_kgm2.Iyy"``, ``"elevator.moment_coefficient"``) and values
        in the SI units of the vehicle files.
    relative
        If True the values are factors: each parameter becomes ``factor * nominal``.

    Returns
    -------
    Vehicle
        Not validated: pass it to :func:`hugsim.params.validate_vehicle` (a changed
        off-diagonal added-mass term, say, breaks the symmetry of M_A unless its mirror
        term is changed with it).

    Raises
    ------
    ValueError
        For an unknown path (naming the valid paths of its section), a path without
        effect on this vehicle, or a value that is not a finite number.
    """
    by_section: dict[str, dict] = {}
    for path, value in changes.items():
        p = resolve_path(path, vehicle)
        value = number(value, path)
        if relative:
            nominal = nominal_value(vehicle, path)
            if nominal is None:
                raise UserError(f"{path} is not set on vehicle {vehicle.name!r}: a relative "
                                 "change needs a nominal value")
            value = nominal * value
        key = p.field if p.index is None else (p.field, p.index)
        by_section.setdefault(p.section, {})[key] = value
    out = vehicle
    for section, updates in by_section.items():
        out = _apply(out, section, updates)
    return out


def scale_vehicle(vehicle: Vehicle, factors: Mapping[str, float]) -> Vehicle:
    """``vary_vehicle(vehicle, factors, relative=True)``: multiply parameters by factors."""
    return vary_vehicle(vehicle, factors, relative=True)
