"""Write a vehicle as a TOML file that :func:`hugsim.params.load_vehicle` reads back.

The layout is that of the preset files; ``header`` lines become leading comments and
``notes`` (``{"section.key": "text"}``) trailing comments on their lines.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from .vehicle import Vehicle


def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, float) and not math.isfinite(v):
        raise ValueError(f"cannot write the non-finite number {v!r}")
    return repr(float(v))


def vehicle_to_toml(vehicle: Vehicle, *, header: str = "",
                    notes: Mapping[str, str] | None = None,
                    provenance: Mapping[str, str] | None = None) -> str:
    """The vehicle as TOML text (every value at full precision); ``provenance`` becomes a
    final ``[provenance]`` table (who wrote the file; the loader ignores it)."""
    notes = dict(notes or {})
    d = vehicle.to_dict()
    sections: list[tuple[str, dict]] = [
        ("vehicle", {"name": d["name"], "description": d["description"],
                     "length_m": d["length_m"], "diameter_m": d["diameter_m"]}),
        ("environment", d["environment"]),
        ("rigid_body", {k: v for k, v in d["rigid_body"].items() if k != "inertia"}),
        ("rigid_body.inertia_kgm2", d["rigid_body"]["inertia"]),
        ("hydrostatics", d["hydrostatics"]),
        ("added_mass", d["added_mass"]["derivatives"]),
        ("hydrodynamics", {"model": d["hydrodynamic_model"]}),
    ]
    if d["hydrodynamic_model"] == "angle-of-attack":
        sections.append(("lift_drag", d["lift_drag"]))
    sections += [("damping", d["damping"]["coefficients"])]
    for name in ("thruster", "elevator", "rudder", "stern_thruster", "bow_thruster",
                 "moving_mass", "buoyancy_engine", "equations", "energy", "actuators"):
        table = {k: v for k, v in d[name].items() if v is not None}
        if name == "elevator":
            table.pop("roll_arm_z_m")  # the elevator has no roll arm in the file format
        sections.append((name, table))
    if provenance:
        sections.append(("provenance", dict(provenance)))
    lines = [f"# {line}" if line else "#" for line in header.splitlines()]
    for section, table in sections:
        lines += ["", f"[{section}]"]
        for key, value in table.items():
            text = f"{key} = {_value(value)}"
            note = notes.pop(f"{section}.{key}", None)
            lines.append(f"{text:<39} # {note}" if note else text)
    if notes:
        raise ValueError(f"notes for unknown fields: {', '.join(sorted(notes))}")
    return "\n".join(lines).lstrip("\n") + "\n"
