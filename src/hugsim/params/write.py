"""Write a vehicle as a TOML file that :func:`hugsim.params.load_vehicle` reads back.

The layout is that of the preset files; ``header`` lines become leading comments and
``notes`` (``{"section.key": "text"}``) trailing comments on their lines. tomlkit writes
the TOML (quoting, escapes, numbers), so any string or number hugsim writes reads back
as it was (tests/params/test_write_roundtrip.py).
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import tomlkit

from ..errors import UserError
from .schema import sections, value_at
from .vehicle import Vehicle


def _plain(v):
    """A field's value as TOML will hold it: numbers as floats (the loader's type),
    lists and strings as they are; a non-finite number cannot be written."""
    if isinstance(v, bool | str):
        return v
    if isinstance(v, list | tuple):
        return [_plain(x) for x in v]
    v = float(v)
    if not math.isfinite(v):
        raise UserError(f"cannot write the non-finite number {v!r}")
    return v


NOTE_COLUMN = 40  # where trailing notes start, as in the preset files


def _comment(text: str) -> str:
    """``text`` as one TOML comment line: line breaks become spaces and the control
    characters TOML forbids in comments are written as escapes (``\\x1b``)."""
    text = " ".join(str(text).splitlines())
    return "".join(c if c == "\t" or not (c < " " or c == "\x7f") else f"\\x{ord(c):02x}"
                   for c in text)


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
    doc = tomlkit.document()
    for line in header.splitlines():
        doc.add(tomlkit.comment(_comment(line)))
    for name, table in tables:
        section = tomlkit.table()
        for key, value in table.items():
            item = tomlkit.item(_plain(value))
            note = notes.pop(f"{name}.{key}", None)
            if note:
                item.comment(_comment(note))
                width = len(key) + 3 + len(item.as_string())
                item.trivia.comment_ws = " " * max(1, NOTE_COLUMN - width)
            section.add(key, item)
        *parents, leaf = name.split(".")  # [rigid_body.inertia_kgm2]: a sub-table
        container = doc
        for part in parents:
            container = container[part]
        container.add(leaf, section)
    if notes:
        raise UserError(f"notes for unknown fields: {', '.join(sorted(notes))}")
    return tomlkit.dumps(doc)

