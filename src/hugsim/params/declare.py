"""How the vehicle description declares its fields and sections (dataclass field metadata):
:func:`param` and :func:`section`, which :mod:`hugsim.params.schema` reads."""

from __future__ import annotations

import dataclasses
from dataclasses import MISSING


def param(unit: str = "", doc: str = "", *, default=MISSING, check: str | None = None,
          kernel: str | tuple | None = None, choices: tuple[str, ...] | None = None,
          required: bool | None = None, file_section: str | None = None,
          file_key: str | None = None):
    """A field of a vehicle-file section.

    Parameters
    ----------
    unit
        Its unit ("" for none), as written in the file.
    doc
        One line: what it is.
    default
        Its default; without one the field is required in the file.
    check
        The rule :func:`~hugsim.params.validate_vehicle` applies to it: ``"> 0"``,
        ``">= 0"`` or ``"(0, 1]"``; None for none (or a rule of its own there).
    kernel
        The :mod:`hugsim.core.layout` slot the value is packed into as it is (a name, or
        one name or None per vector component); None if the packing derives it.
    choices
        The allowed strings of a choice field.
    required
        Whether a file that has the section must give the key; default: when there is no
        ``default`` (a default may serve only a section the file leaves out).
    file_section, file_key
        For a field of the :class:`~hugsim.params.Vehicle` itself: the section that holds
        it (``"vehicle"``, ``"hydrodynamics"``) and its key there (default: its name).
    """
    metadata = {"unit": unit, "doc": doc, "check": check, "kernel": kernel,
                "choices": choices, "required": required, "file_section": file_section,
                "file_key": file_key}
    return dataclasses.field(default=default, metadata=metadata)


def section(name: str, *, default=MISSING, exclude: tuple[str, ...] = (),
            terms: tuple[str, ...] | None = None, kernel: str | None = None,
            ordered: tuple[tuple[str, str], ...] = ()):
    """A dataclass field of :class:`~hugsim.params.Vehicle` (or of a section) that the file
    holds as the section ``[name]``.

    Parameters
    ----------
    name
        The file's section, e.g. ``"rigid_body.inertia_kgm2"``.
    default
        The section's default: without one the section is required.
    exclude
        Fields of the section's class that this section does not hold in the file.
    terms
        For a mapping section (``added_mass``, ``damping``): the allowed term names.
    kernel
        For a mapping section: the :mod:`hugsim.core.layout` block its terms are packed
        into in ``terms`` order; None if the packing derives it.
    ordered
        Pairs of keys (lower, upper) that must be in order, e.g. ``("min_deg", "max_deg")``
        (a rule of :func:`~hugsim.params.validate_vehicle`).
    """
    metadata = {"section": name, "exclude": exclude, "terms": terms, "kernel": kernel,
                "ordered": ordered}
    return dataclasses.field(default=default, metadata=metadata)


__all__ = ["param", "section"]
