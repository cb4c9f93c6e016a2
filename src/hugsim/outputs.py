"""Writing results without destroying anything that hugsim did not write.

:func:`result_directory` (a run's or a mission's folder) and :func:`result_file` (every
single file: a sweep's netCDF file and figure, a calibrated or identified vehicle file, a
trim point, a linear model, an OG1 export, a copy of a built-in) are context managers:
they check the destination before any work is done, hold a lock on it for the whole job,
hand out a hidden staging location beside it, and only when the job succeeded put the
staged result in place by a rename. The guarantees (``docs/reliability.md``):

* A result is recognised by the hashes hugsim recorded when it wrote it, never by what
  its files contain. A result directory carries its marker file :data:`MARKER` (JSON: what
  wrote it, and the name and SHA-256 of every file it wrote); a single file is listed, with
  its SHA-256 and its kind, in the folder's record :data:`REGISTRY`. A directory holding
  anything else, a file changed since hugsim wrote it, a file hugsim did not write (or
  wrote as another kind of output) is refused; a single file may be replaced anyway when
  the caller asks (``force``, the command line's ``--force``). A symbolic link, and the
  working directory or one of its parents, are always refused.
* The old result is replaced in one step: an atomic exchange of the two directories
  (Linux ``renameat2(RENAME_EXCHANGE)``), or else rename aside, rename into place; a file by
  ``os.replace``. A process killed at any moment leaves the old result whole or the new one.
* One writer per location: an exclusive ``flock`` on a hidden sibling lock file; a second
  writer is refused at once (:class:`~hugsim.errors.OutputPathError`), before its work.
* The lock file is also the job's journal: every staging name is written to it before the
  staging file or folder is created. The next job writing the same location removes
  exactly what a killed job's journal lists (and puts back a result it had moved aside),
  so a file of the user's that merely looks like a staging name is never touched.

Every file-system problem (an unwritable folder, a file where a folder is expected, a name
too long, a full disk) is raised as :class:`~hugsim.errors.OutputPathError` naming the path.
Names derived from data (a vehicle's name in a default file name) go through
:func:`file_name_part` first, so that they stay one path component.
"""

from __future__ import annotations

import ctypes
import errno
import fcntl  # POSIX: hugsim's supported platforms (docs/reliability.md)
import hashlib
import json
import os
import re
import secrets
import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import NoReturn

from ._version import __version__
from .checks import NAME_MAX, too_long_name
from .errors import OutputPathError, UserError

MARKER = ".hugsim-result"
#: The record, in each folder hugsim writes single files to, of what it wrote there.
REGISTRY = ".hugsim-files"
PATH_MAX = 4096  # bytes in a whole path (Linux)
_FORCE_HINT = "give --force (force=True) to replace it anyway, or choose a new name"


def file_name_part(text: str, *, fallback: str = "hugsim") -> str:
    """``text`` (a name read from data: a vehicle's, a run's identifier) as one safe path
    component: every character but letters, digits, ``.``, ``_`` and ``-`` becomes ``_``,
    leading dots are dropped (no ``..``, no hidden file), at most 200 bytes."""
    name = re.sub(r"[^A-Za-z0-9._-]", "_", text).lstrip(".")[:200]
    return name or fallback


def _tag(out: Path) -> str:
    """The hidden siblings' stem: a readable prefix of the name and a hash of all of it, so
    that siblings of a 255-byte name still fit in 255 bytes."""
    digest = hashlib.sha1(out.name.encode()).hexdigest()[:8]
    return f".{out.name[:48]}.{digest}.hugsim"


def _sibling(out: Path, role: str) -> Path:
    return out.parent / f"{_tag(out)}-{role}"


def file_sha256(path: Path) -> str:
    """The SHA-256 of a file's bytes (hex)."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def read_marker(directory: Path) -> dict | None:
    """The marker of a hugsim result directory, or None if it has none (or a broken one)."""
    try:
        marker = json.loads((Path(directory) / MARKER).read_text())
    except (OSError, UnicodeDecodeError, ValueError):
        return None
    if not (isinstance(marker, dict) and marker.get("written_by") == "hugsim"):
        return None
    files = marker.get("files")
    if not (isinstance(files, dict) and all(isinstance(k, str) and isinstance(v, str)
                                            for k, v in files.items())):
        return None
    return marker


def read_registry(folder: Path) -> dict[str, dict]:
    """The single files hugsim wrote in ``folder``: name -> ``{"sha256", "kind", ...}``
    (empty if the folder has no valid :data:`REGISTRY`)."""
    try:
        data = json.loads((Path(folder) / REGISTRY).read_text())
    except (OSError, UnicodeDecodeError, ValueError):
        return {}
    files = data.get("files") if isinstance(data, dict) else None
    if not isinstance(files, dict):
        return {}
    return {name: entry for name, entry in files.items()
            if isinstance(entry, dict) and isinstance(entry.get("sha256"), str)}


def _why_not_replaceable(out: Path) -> str | None:
    """Why the existing directory ``out`` must not be replaced, or None if it may be."""
    entries = sorted(os.listdir(out))
    if not entries:
        return None
    marker = read_marker(out)
    if marker is None:
        return (f"is not empty and is not a hugsim result (it has no valid {MARKER} marker "
                "file)")
    listed = marker["files"]
    foreign = [e + ("/" if (out / e).is_dir() else "") for e in entries
               if e != MARKER and e not in listed]
    if foreign:
        return "holds files hugsim did not write: " + _few(foreign)
    changed = [name for name, digest in listed.items() if (out / name).exists()
               and ((out / name).is_symlink() or not (out / name).is_file()
                    or file_sha256(out / name) != digest)]
    if changed:
        return "holds files changed since hugsim wrote them: " + _few(changed)
    return None


def _recorded(out: Path) -> tuple[dict | None, str | None]:
    """The record's entry for the existing file ``out``, and the file's SHA-256 if the
    entry lists it (hugsim wrote it and nobody changed it since), else None."""
    entry = read_registry(out.parent).get(out.name)
    if entry is None:
        return None, None
    digest = file_sha256(out)
    return entry, digest if digest in (entry["sha256"], entry.get("replacing_sha256")) \
        else None


def _why_not_replaceable_file(entry: dict | None, own: str | None, kind: str,
                              source: str | None) -> str | None:
    """Why the existing file with this record ``entry`` (and its hash ``own`` if the entry
    lists it) must not be replaced by a ``kind`` (from ``source``), or None."""
    if entry is None:
        return "exists and hugsim did not write it"
    if own is None:
        return "has changed since hugsim wrote it"
    if entry.get("kind") != kind:
        return f"is a {entry.get('kind')} that hugsim wrote, not a {kind}"
    if source is not None and entry.get("source") != source:
        return (f"is the {kind} of another input "
                f"({entry.get('source_label') or 'unknown'}), not of this one")
    return None


def _few(names: list[str]) -> str:
    return ", ".join(names[:5]) + (f" and {len(names) - 5} more" if len(names) > 5 else "")


def _check_path(out: Path) -> None:
    """Problems of the path itself, whatever is (or is not) there."""
    if len(os.fsencode(out.name)) > NAME_MAX:
        raise OutputPathError(f"output name {out.name[:40]}... is {len(os.fsencode(out.name))}"
                              f" bytes long; file systems allow at most {NAME_MAX}")
    long = too_long_name(out.parent)
    if long is not None:
        raise OutputPathError(f"output path {str(out)[:60]}...: the folder name {long[:40]}... "
                              f"is {len(os.fsencode(long))} bytes long; file systems allow "
                              f"at most {NAME_MAX}")
    if len(os.fsencode(str(out.absolute()))) >= PATH_MAX:
        raise OutputPathError(f"output path {str(out)[:60]}... is "
                              f"{len(os.fsencode(str(out.absolute())))} bytes long as an "
                              f"absolute path; the system allows at most {PATH_MAX - 1}")
    if out.is_symlink():
        raise OutputPathError(f"output path {out} is a symbolic link (to {os.readlink(out)}); "
                              "hugsim replaces a result by renaming, which would replace the "
                              "link, not its target: give the target's path or a new name")
    resolved, cwd = out.resolve(), Path.cwd().resolve()
    if resolved == cwd or resolved in cwd.parents:
        raise OutputPathError(f"output directory {out} is the working directory or one of "
                              "its parents; choose a new directory")


def _check_directory(out: Path) -> None:
    _check_path(out)
    if out.exists() and not out.is_dir():
        raise OutputPathError(f"output path {out} exists and is not a directory; refusing to "
                              "replace it (choose a new directory)")
    if out.is_dir():
        reason = _why_not_replaceable(out)
        if reason:
            raise OutputPathError(f"output directory {out} {reason}; refusing to replace it "
                                  "(choose a new directory, or remove it yourself)")


def _check_file(out: Path, kind: str, force: bool, source: str | None) -> str | None:
    """Refuse ``out`` unless it may be written; return the SHA-256 of the file there if it
    is hugsim's own, unchanged (what the record keeps while it is replaced)."""
    _check_path(out)
    if out.is_dir():
        raise OutputPathError(f"output path {out} is a directory; give a file name")
    if not out.exists():
        return None
    if not out.is_file():
        raise OutputPathError(f"output path {out} exists and is not a regular file; "
                              "choose a new name")
    entry, own = _recorded(out)
    reason = None if force else _why_not_replaceable_file(entry, own, kind, source)
    if reason:
        raise OutputPathError(f"output file {out} {reason}; refusing to replace it "
                              f"({_FORCE_HINT})")
    return own


def check_output_file(out: str | Path, *, kind: str, force: bool = False,
                      source: str | None = None) -> None:
    """Raise :class:`~hugsim.errors.OutputPathError` now if :func:`result_file` would refuse
    ``out`` (nothing is created): for a command that opens its file only after a long
    computation."""
    out = Path(out)
    try:
        _check_file(out, kind, force, source)
        folder = out.parent
        while not folder.exists() and not folder.is_symlink():
            folder = folder.parent
    except OSError as exc:
        raise OutputPathError(f"cannot write {out}: {exc.strerror or exc}") from None
    if not folder.is_dir():
        raise OutputPathError(f"cannot write {out}: {folder} is not a directory")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise OutputPathError(f"cannot write {out}: its folder {folder} is not writable")


def _make_parent(out: Path) -> list[Path]:
    """Create the folders above ``out``; return those created (deepest last)."""
    parent = out.parent
    missing = []
    while not parent.exists() and not parent.is_symlink():
        missing.append(parent)
        parent = parent.parent
    if not parent.is_dir():
        raise OutputPathError(f"cannot write {out}: {parent} is not a directory")
    for folder in reversed(missing):
        try:
            folder.mkdir()
        except OSError as exc:
            _remove_empty(missing)
            raise OutputPathError(f"cannot create the folder {folder} for {out}: "
                                  f"{exc.strerror}") from None
    if not os.access(out.parent, os.W_OK | os.X_OK):
        raise OutputPathError(f"cannot write {out}: its folder {out.parent} is not writable")
    return list(reversed(missing))


def _beside(path: Path, out: Path) -> bool:
    """``path`` is the output, its staging location or within them."""
    try:
        path.resolve().relative_to(out.parent.resolve())
    except (ValueError, OSError):
        return False
    return True


def _remove_empty(folders: list[Path]) -> None:
    for folder in sorted(folders, key=lambda p: len(p.parts), reverse=True):
        try:
            folder.rmdir()
        except OSError:
            pass


@dataclass
class _Journal:
    """The locked lock file of one output, used as its job's journal: one JSON line per
    staging name (``{"role": "tmp" | "old", "name": ...}``), written before the name is
    created. ``previous`` is what a killed job left in it."""

    out: Path
    fd: int
    previous: list[dict] = field(default_factory=list)

    def new_name(self, role: str, suffix: str = "") -> Path:
        """A fresh staging name beside the output, recorded (and synced) before use."""
        path = _sibling(self.out, f"{role}-{secrets.token_hex(6)}{suffix}")
        os.write(self.fd, (json.dumps({"role": role, "name": path.name}) + "\n").encode())
        os.fsync(self.fd)
        return path


def _read_journal(fd: int) -> list[dict]:
    chunks = []
    while chunk := os.read(fd, 1 << 16):
        chunks.append(chunk)
    entries = []
    for line in b"".join(chunks).decode("utf-8", "replace").splitlines():
        try:
            entry = json.loads(line)
        except ValueError:
            continue  # a line cut by the kill
        if isinstance(entry, dict) and isinstance(entry.get("name"), str):
            entries.append(entry)
    os.ftruncate(fd, 0)
    os.lseek(fd, 0, os.SEEK_SET)
    return entries


@contextmanager
def _locked(out: Path) -> Iterator[_Journal]:
    """Hold an exclusive lock on ``out`` (a hidden sibling lock file) or refuse at once;
    yield the lock file as the job's journal."""
    path = _sibling(out, "lock")
    while True:
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as exc:
            raise OutputPathError(f"cannot write {out}: cannot create the lock file {path}: "
                                  f"{exc.strerror}") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            raise OutputPathError(f"output {out} is being written by another hugsim process "
                                  f"(it holds the lock {path.name}); wait for it to finish or "
                                  "choose another output") from None
        try:  # the previous holder may have removed the file between our open and flock
            if os.stat(path).st_ino == os.fstat(fd).st_ino:
                break
        except FileNotFoundError:
            pass
        os.close(fd)
    try:
        yield _Journal(out, fd, _read_journal(fd))
    finally:
        try:
            os.unlink(path)  # still locked: a waiter that opened it retries on a new file
        finally:
            os.close(fd)


def _remove(path: Path) -> None:
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path, ignore_errors=True)
    else:
        path.unlink(missing_ok=True)


def _clean_leftovers(journal: _Journal) -> None:
    """Remove what a killed job's journal lists beside the output (only names of the
    output's own staging siblings); put back a result it had moved aside."""
    out = journal.out
    for entry in journal.previous:
        name = entry["name"]
        if "/" in name or not name.startswith(_tag(out) + "-"):
            continue  # not a staging name of this output: never touch it
        path = out.parent / name
        if entry.get("role") == "old" and path.is_dir() and not out.exists():
            os.rename(path, out)  # killed between the two renames of _place_directory
        elif path.exists() or path.is_symlink():
            _remove(path)


def _exchange(a: Path, b: Path) -> bool:
    """Swap two directories atomically (Linux renameat2); False where not available."""
    renameat2 = getattr(ctypes.CDLL(None, use_errno=True), "renameat2", None)
    if renameat2 is None:
        return False
    at_fdcwd, rename_exchange = -100, 2
    if renameat2(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.EINVAL, errno.ENOSYS, errno.ENOTSUP):
        return False
    raise OSError(err, os.strerror(err), str(b))


def _umask_mode(mode: int) -> int:
    umask = os.umask(0)
    os.umask(umask)
    return mode & ~umask


def _park(staged: Path, out: Path, reason: str, suffix: str = "") -> NoReturn:
    """The destination changed during the job: keep the new result under a visible name."""
    stamp = datetime.now(UTC).strftime("%Y%m%dT%H%M%SZ")
    stem = out.name[:len(out.name) - len(suffix)] if suffix else out.name
    new = out.with_name(f"{stem[:200]}.new-{stamp}{suffix}")
    os.rename(staged, new)
    raise OutputPathError(f"{reason}; the new result was kept as {new}")


def _place_directory(staged: Path, out: Path, journal: _Journal) -> None:
    try:
        os.rename(staged, out)  # out is absent or an empty directory
        return
    except OSError as exc:
        if exc.errno not in (errno.ENOTEMPTY, errno.EEXIST, errno.ENOTDIR, errno.EISDIR):
            raise
    try:  # the user may have put files there while the job ran
        _check_directory(out)
    except OutputPathError as exc:
        _park(staged, out, str(exc))
    if _exchange(staged, out):
        shutil.rmtree(staged, ignore_errors=True)  # staged now holds the old result
        return
    old = journal.new_name("old")
    os.rename(out, old)
    os.rename(staged, out)
    shutil.rmtree(old, ignore_errors=True)


def _write_marker(directory: Path, kind: str) -> None:
    files = {p.name: file_sha256(p) for p in sorted(directory.iterdir()) if p.is_file()}
    marker = {"written_by": "hugsim", "hugsim_version": __version__, "kind": kind,
              "created_utc": datetime.now(UTC).isoformat(timespec="seconds"),
              "files": files}
    (directory / MARKER).write_text(json.dumps(marker, indent=2) + "\n")


@contextmanager
def _folder_locked(folder: Path) -> Iterator[None]:
    """Hold the folder's own ``flock`` (blocking, briefly): one registry update at a time
    among the jobs writing different files in one folder."""
    fd = os.open(folder, os.O_RDONLY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)


def _register(out: Path, entry: dict, journal: _Journal) -> None:
    """Record ``entry`` (SHA-256, kind, ...) for ``out`` in its folder's :data:`REGISTRY`
    (entries of files that are gone are dropped); the record is replaced by a rename,
    never rewritten in place."""
    with _folder_locked(out.parent):
        files = {name: e for name, e in read_registry(out.parent).items()
                 if (out.parent / name).is_file()}
        files[out.name] = entry
        staged = journal.new_name("tmp", ".json")
        staged.write_text(json.dumps({"written_by": "hugsim", "files": files}, indent=1)
                          + "\n")
        os.replace(staged, out.parent / REGISTRY)


@contextmanager
def _staged(out: Path, check) -> Iterator[_Journal]:
    """Check, create the folders, lock, clean, check again (under the lock); undo the
    folders created if the job fails; an OSError about the output location becomes an
    OutputPathError (one about an input, or a UserError, passes as it is)."""
    try:
        check()
        created = _make_parent(out)
    except OSError as exc:
        raise OutputPathError(f"cannot write {out}: {exc.strerror or exc}") from None
    ok = False
    try:
        with _locked(out) as journal:
            _clean_leftovers(journal)
            check()
            yield journal
        ok = True
    except OSError as exc:
        name = getattr(exc, "filename", None)
        if isinstance(exc, UserError) or (name and not _beside(Path(name), out)):
            raise
        where = f" ({name})" if name else ""
        raise OutputPathError(f"cannot write {out}: {exc.strerror or exc}{where}") from None
    finally:
        if not ok:
            _remove_empty(created)


@contextmanager
def result_directory(out: str | Path, *, kind: str) -> Iterator[Path]:
    """Write a result directory safely (see the module docstring).

    Yields an empty staging directory; write every file of the result there. When the
    ``with`` block ends normally the marker is added and the staged directory replaces
    ``out``; if it raises, nothing at ``out`` changes and the staging directory is removed.

    Parameters
    ----------
    out
        The result directory (created, or replaced if it is an earlier hugsim result).
    kind
        What the result is (``"run"``, ``"mission"``), recorded in the marker.

    Raises
    ------
    OutputPathError
        Before the ``with`` block runs, if ``out`` must not or cannot be written; after it,
        if writing or placing the result failed (the new result is kept under a visible
        sibling name when only the destination changed meanwhile).
    """
    out = Path(out)
    with _staged(out, lambda: _check_directory(out)) as journal:
        staged = journal.new_name("tmp")
        staged.mkdir(0o700)
        try:
            yield staged
            _write_marker(staged, kind)
            staged.chmod(_umask_mode(0o777))  # private while staged; a result is not
            _place_directory(staged, out, journal)
        except BaseException:
            shutil.rmtree(staged, ignore_errors=True)
            raise


@contextmanager
def result_file(out: str | Path, *, kind: str, force: bool = False,
                source: str | None = None, source_label: str | None = None
                ) -> Iterator[Path]:
    """Write one result file safely (see the module docstring).

    Yields a hidden staging path beside ``out`` with the same suffix; write the file there.
    When the ``with`` block ends normally it is flushed to disk, renamed to ``out`` and
    recorded (SHA-256 and ``kind``) in the folder's :data:`REGISTRY`.

    Parameters
    ----------
    out
        The file to write.
    kind
        What the file is (``"trim point (JSON)"``), for messages and the record. An
        existing file is replaced only if the record lists it as this kind with its
        present SHA-256: hugsim wrote it, as such a file, and nobody changed it since.
    force
        Replace an existing regular file whatever it is (never a directory or a link).
    source, source_label
        For a name the output derived from its input (an export's default name): the
        input's identity (a hash), recorded; an existing file written from another source
        is refused, so that two inputs with the same derived name do not replace each
        other. ``source_label`` says which input it was, in the message.
    """
    out = Path(out)

    def check():
        return _check_file(out, kind, force, source)

    with _staged(out, check) as journal:
        staged = journal.new_name("tmp", out.suffix)
        os.close(os.open(staged, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o600))
        try:
            yield staged
            with open(staged, "rb+") as f:
                os.fsync(f.fileno())
            staged.chmod(_umask_mode(0o666))
            try:
                old = check()
            except OutputPathError as exc:
                _park(staged, out, str(exc), out.suffix)
            entry = {"sha256": file_sha256(staged), "kind": kind,
                     "hugsim_version": __version__,
                     "written_utc": datetime.now(UTC).isoformat(timespec="seconds")}
            if source is not None:
                entry.update(source=source, source_label=source_label)
            # recorded before the rename (with the old file's hash beside the new one if
            # the old one is hugsim's own) and after it alone: a kill between the two
            # leaves a record that accepts whichever of hugsim's files is in place
            _register(out, entry if old is None else {**entry, "replacing_sha256": old},
                      journal)
            os.replace(staged, out)
            _register(out, entry, journal)
        except BaseException:
            staged.unlink(missing_ok=True)
            raise


def write_file(out: str | Path, data: str | bytes, *, kind: str, force: bool = False) -> Path:
    """Write ``data`` (text as UTF-8) to ``out`` through :func:`result_file`."""
    with result_file(out, kind=kind, force=force) as staged:
        staged.write_bytes(data.encode() if isinstance(data, str) else data)
    return Path(out)


#: The file formats :func:`hugsim.plotting.save_figures` writes.
FIGURE_FORMATS = ("png", "pdf", "svg")
#: Resolution of PNG figures (and of anything rasterized in a PDF or SVG) [dots/in].
FIGURE_DPI = 200

__all__ = ["FIGURE_DPI", "FIGURE_FORMATS", "MARKER", "REGISTRY",
           "check_output_file", "file_name_part", "file_sha256", "read_marker", "read_registry",
           "result_directory", "result_file", "write_file"]
