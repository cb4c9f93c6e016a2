"""The package's built-in TOML files (vehicle presets, scenarios, missions) and reading
TOML with errors that name the file. Imports only hugsim.errors, hugsim.checks and
hugsim.outputs, so every layer above those may use it.
"""

from __future__ import annotations

import tomllib
from importlib import resources
from pathlib import Path

from .checks import shown, too_long_name
from .errors import MissingFileError, OutputPathError, UserError
from .outputs import write_file

#: The kinds of built-in file, and their folders in the package.
BUILTIN_FOLDERS = {"vehicle": "data/vehicles", "scenario": "data/scenarios",
                   "mission": "data/missions", "environment": "data/environments",
                   "calibration": "data/calibration"}


def builtin_dir(folder: str) -> Path:
    """The installed folder of built-in files, e.g. ``"data/scenarios"``."""
    return Path(str(resources.files("hugsim").joinpath(folder)))


def builtin_names(folder: str) -> list[str]:
    """Names (file stems) of the built-in TOML files in ``folder``."""
    return sorted(p.name[:-5] for p in builtin_dir(folder).iterdir() if p.name.endswith(".toml"))


def _refuse_long_names(path: Path, label: str, error: type[Exception]) -> None:
    """Raise ``error`` naming the first name in ``path`` too long for a file system (before
    any look-up, which would fail with a bare "File name too long")."""
    long = too_long_name(path)
    if long is not None:
        raise error(f"{label}: the name {shown(long, 30)} is {len(long.encode())} bytes "
                    "long; file names are at most 255 bytes")


def resolve_builtin(name_or_path: str | Path, folder: str, what: str, error: type[Exception],
                    builtin_word: str = "built-in") -> Path:
    """A built-in name or a path to a TOML file -> the file's path.

    A name that is neither raises ``error`` listing the built-ins; a ``.toml`` path that does
    not exist raises FileNotFoundError ("{what} file not found").
    """
    path = Path(name_or_path)
    _refuse_long_names(path, f"{what} {shown(str(name_or_path))}", error)
    try:
        is_file = path.is_file()
    except OSError as exc:
        raise error(f"{what} {shown(str(name_or_path))}: cannot be looked up: "
                    f"{exc.strerror or exc}") from None
    # a bare name is a built-in unless a file has it: a folder of that name in the working
    # directory (say a run's output folder named after its mission) does not hide it
    if path.suffix != ".toml" and not is_file:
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


def copy_builtin(kind: str, name: str, destination: str | Path | None = None, *,
                 force: bool = False) -> Path:
    """Copy a built-in file, unchanged (its comments and sources with it), to edit it.

    Parameters
    ----------
    kind
        One of :data:`BUILTIN_FOLDERS` (``"vehicle"``, ``"scenario"``, ...).
    name
        The built-in's name (``hugsim vehicle list``, ``hugsim scenarios``, ...).
    destination
        The file to write, or a folder to write ``NAME.toml`` in (default: ``NAME.toml``
        in the current folder). A file that already holds the built-in is left as it is;
        any other existing file is replaced only if it is an earlier copy that nobody has
        edited (:func:`hugsim.outputs.result_file`), or with ``force``.

    Returns
    -------
    Path
        The copy.
    """
    if kind not in BUILTIN_FOLDERS:
        raise UserError(f"unknown kind of built-in {kind!r}; kinds: "
                        f"{', '.join(BUILTIN_FOLDERS)}")
    folder = BUILTIN_FOLDERS[kind]
    if name not in builtin_names(folder):
        raise UserError(f"unknown {kind} {name!r}; built-ins: "
                        f"{', '.join(builtin_names(folder))}")
    content = (builtin_dir(folder) / f"{name}.toml").read_bytes()
    out = Path(destination) if destination is not None else Path(f"{name}.toml")
    _refuse_long_names(out, f"cannot write {shown(str(out))}", OutputPathError)
    try:
        if out.is_dir():
            out = out / f"{name}.toml"
        if out.is_file() and not out.is_symlink() and out.read_bytes() == content:
            return out  # already the copy: nothing to write
    except OSError as exc:
        raise OutputPathError(f"cannot write {shown(str(out))}: {exc.strerror or exc}") from None
    return write_file(out, content, kind=f"copy of a built-in {kind} file", force=force)
