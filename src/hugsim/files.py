"""The package's built-in TOML files (vehicle presets, scenarios, missions) and reading
TOML with errors that name the file. Imports nothing else of hugsim, so every layer may use
it.
"""

from __future__ import annotations

import tomllib
from importlib import resources
from pathlib import Path


def builtin_dir(folder: str) -> Path:
    """The installed folder of built-in files, e.g. ``"data/scenarios"``."""
    return Path(str(resources.files("hugsim").joinpath(folder)))


def builtin_names(folder: str) -> list[str]:
    """Names (file stems) of the built-in TOML files in ``folder``."""
    return sorted(p.name[:-5] for p in builtin_dir(folder).iterdir() if p.name.endswith(".toml"))


def resolve_builtin(name_or_path: str | Path, folder: str, what: str, error: type[Exception],
                    builtin_word: str = "built-in") -> Path:
    """A built-in name or a path to a TOML file -> the file's path.

    A name that is neither raises ``error`` listing the built-ins; a ``.toml`` path that does
    not exist raises FileNotFoundError ("{what} file not found").
    """
    path = Path(name_or_path)
    if path.suffix != ".toml" and not path.exists():
        names = builtin_names(folder)
        if str(name_or_path) not in names:
            raise error(f"unknown {what} {str(name_or_path)!r}: not a file, and not a "
                        f"{builtin_word} ({builtin_word}s: {', '.join(names)})")
        return builtin_dir(folder) / f"{name_or_path}.toml"
    if not path.is_file():
        raise FileNotFoundError(f"{what} file not found: {path}")
    return path


def read_toml(path: Path, error: type[Exception], label: str | None = None) -> dict:
    """The parsed tables of a TOML file; invalid TOML raises ``error`` naming ``label``
    (default: the path)."""
    try:
        return tomllib.loads(Path(path).read_text())
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{label or path}: not valid TOML: {exc}") from None
