"""Write a vehicle as a TOML file that :func:`hugsim.params.load_vehicle` reads back.

The layout is that of the preset files; ``header`` lines become leading comments and
``notes`` (``{"section.key": "text"}``) trailing comments on their lines.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from ..errors import UserError
from .schema import sections, value_at
from .vehicle import Vehicle


def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, float) and not math.isfinite(v):
        raise UserError(f"cannot write the non-finite number {v!r}")
    return repr(float(v))


def vehicle_to_toml(vehicle: Vehicle, *, header: str = "",
                    notes: Mapping[str, str] | None = None,
                    provenance: Mapping[str, str] | None = None) -> str:
    """The vehicle as TOML text (every value at full precision), section by section as
    :func:`hugsim.params.schema.sections` declares them; ``provenance`` becomes a final
    ``[provenance]`` table (who wrote the file; the loader ignores it)."""
    notes = dict(notes or {})
    tables: list[tuple[str, dict]] = []
    for sec in sections():
        if sec.name == "lift_drag" and vehicle.hydrodynamic_model != "angle-of-attack":
            continue  # the loader accepts [lift_drag] only with the angle-of-attack model
        if sec.terms is not None:
            table = dict(getattr(value_at(vehicle, sec.attrs), sec.mapping_attr))
        else:
            table = {f.key: value_at(vehicle, f.attrs) for f in sec.fields}
        tables.append((sec.name, {k: v for k, v in table.items() if v is not None}))
    if provenance:
        tables.append(("provenance", dict(provenance)))
    lines = [f"# {line}" if line else "#" for line in header.splitlines()]
    for name, table in tables:
        lines += ["", f"[{name}]"]
        for key, value in table.items():
            text = f"{key} = {_value(value)}"
            note = notes.pop(f"{name}.{key}", None)
            lines.append(f"{text:<39} # {note}" if note else text)
    if notes:
        raise UserError(f"notes for unknown fields: {', '.join(sorted(notes))}")
    return "\n".join(lines).lstrip("\n") + "\n"
