"""The package's built-in TOML files (vehicle presets, scenarios, missions) and reading
TOML with errors that name the file. Imports only hugsim.errors, so every layer may use
it.
"""

from __future__ import annotations

import tomllib
from importlib import resources
from pathlib import Path

from .checks import shown, too_long_name
from .errors import MissingFileError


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
    long = too_long_name(path)
    if long is not None:
        raise error(f"{what} {shown(str(name_or_path))}: the name {shown(long, 30)} is "
                    f"{len(long.encode())} bytes long; file names are at most 255 bytes")
    try:
        exists, is_file = path.exists(), path.is_file()
    except OSError as exc:
        raise error(f"{what} {shown(str(name_or_path))}: cannot be looked up: "
                    f"{exc.strerror or exc}") from None
    if path.suffix != ".toml" and not exists:
        names = builtin_names(folder)
        if str(name_or_path) not in names:
            raise error(f"unknown {what} {str(name_or_path)!r}: not a file, and not a "
                        f"{builtin_word} ({builtin_word}s: {', '.join(names)})")
        return builtin_dir(folder) / f"{name_or_path}.toml"
    if not is_file:
        raise MissingFileError(f"{what} file not found: {path}")
    return path


def read_toml(path: Path, error: type[Exception], label: str | None = None) -> dict:
    """The parsed tables of a TOML file; invalid TOML raises ``error`` naming ``label``
    (default: the path)."""
    where = label or path
    try:
        text = Path(path).read_bytes().decode("utf-8")
    except UnicodeDecodeError as exc:
        raise error(f"{where}: not UTF-8 text (TOML files are UTF-8): byte {exc.start} "
                    f"is {exc.object[exc.start:exc.start + 1]!r}") from None
    except OSError as exc:
        raise error(f"{where}: cannot be read: {exc.strerror or exc}") from None
    try:
        return tomllib.loads(text)
    except ValueError as exc:  # TOMLDecodeError, and integers beyond 4300 digits
        raise error(f"{where}: not valid TOML: {exc}") from None
    except RecursionError:
        raise error(f"{where}: not valid TOML: nested too deeply") from None
