"""Checks of values read from files and command lines, shared by every loader: a finite
number is an int or a float (not a bool) that a float can hold (a 400-digit integer is
not one), and a path's every name fits a file system (at most 255 bytes)."""

from __future__ import annotations

import math
import os
from pathlib import Path

NAME_MAX = 255  # bytes in one path component (Linux, macOS, Windows)


def finite_float(value) -> float | None:
    """``value`` as a finite float, or None if it is not a finite number."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    try:
        value = float(value)
    except OverflowError:
        return None
    return value if math.isfinite(value) else None


def is_finite_number(value) -> bool:
    return finite_float(value) is not None


def too_long_name(path: str | Path) -> str | None:
    """The first name in ``path`` longer than a file system allows, or None."""
    return next((part for part in Path(path).parts if len(os.fsencode(part)) > NAME_MAX), None)


def shown(value, width: int = 60) -> str:
    """A value for a message, shortened (a 400-digit integer, a deep table)."""
    text = repr(value)
    return text if len(text) <= width else text[:width - 3] + "..."


_KINDS = {"str": "a string", "bool": "true or false", "int": "a whole number",
          "num": "a finite number", "table": "a table"}


def typed(where: str, key: str, value, kind: str, error: type[Exception]):
    """``value`` if it is of ``kind`` (``"str"``, ``"bool"``, ``"int"``, ``"num"``: a
    finite number, returned as a float, ``"table"``); else raise ``error`` naming
    ``where``, ``key`` and the value."""
    ok = {"str": isinstance(value, str), "bool": isinstance(value, bool),
          "int": isinstance(value, int) and not isinstance(value, bool),
          "num": is_finite_number(value), "table": isinstance(value, dict)}[kind]
    if not ok:
        raise error(f"{where}: {key} = {shown(value)} must be {_KINDS[kind]}")
    return float(value) if kind == "num" else value


__all__ = ["NAME_MAX", "finite_float", "is_finite_number", "shown", "too_long_name", "typed"]
