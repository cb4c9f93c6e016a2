"""Writing results without destroying anything that hugsim did not write.

:func:`result_directory` (a run's or a mission's folder) and :func:`result_file` (a sweep's
netCDF file, a calibrated vehicle file) are context managers: they check the destination
before any work is done, hold a lock on it for the whole job, hand out a hidden staging
location beside it, and only when the job succeeded put the staged result in place by a
rename. The guarantees (``docs/reliability.md``):

* A result directory is recognised by its marker file :data:`MARKER` (JSON: what wrote it,
  and the name and SHA-256 of every file it wrote), never by what its files contain. A
  directory holding anything else, or a file changed since hugsim wrote it, is refused; so
  is an existing file that ``recognise`` does not accept as hugsim's, a symbolic link, and
  the working directory or one of its parents.
* The old result is replaced in one step: an atomic exchange of the two directories
  (Linux ``renameat2(RENAME_EXCHANGE)``), or else rename aside, rename into place; a file by
  ``os.replace``. A process killed at any moment leaves the old result whole or the new one.
* One writer per location: an exclusive ``flock`` on a hidden sibling lock file; a second
  writer is refused at once (:class:`~hugsim.errors.OutputPathError`), before its work.
* Staging folders and files left by a killed job are removed by the next job writing the
  same location; folders created for an output are removed again if the job fails.

Every file-system problem (an unwritable folder, a file where a folder is expected, a name
too long, a full disk) is raised as :class:`~hugsim.errors.OutputPathError` naming the path.
"""

from __future__ import annotations

import ctypes
import errno
import hashlib
import json
import os
import shutil
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from datetime import UTC, datetime
from pathlib import Path

from ._version import __version__
from .errors import OutputPathError, UserError

MARKER = ".hugsim-result"
NAME_MAX = 255  # bytes in one path component (Linux, macOS, Windows)


def _tag(out: Path) -> str:
    """The hidden siblings' stem: a readable prefix of the name and a hash of all of it, so
    that siblings of a 255-byte name still fit in 255 bytes."""
    digest = hashlib.sha1(out.name.encode()).hexdigest()[:8]
    return f".{out.name[:48]}.{digest}.hugsim"


def _sibling(out: Path, role: str) -> Path:
    return out.parent / f"{_tag(out)}-{role}"


def _sha256(path: Path) -> str:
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
                    or _sha256(out / name) != digest)]
    if changed:
        return "holds files changed since hugsim wrote them: " + _few(changed)
    return None


def _few(names: list[str]) -> str:
    return ", ".join(names[:5]) + (f" and {len(names) - 5} more" if len(names) > 5 else "")


def _check_path(out: Path) -> None:
    """Problems of the path itself, whatever is (or is not) there."""
    if len(os.fsencode(out.name)) > NAME_MAX:
        raise OutputPathError(f"output name {out.name[:40]}... is {len(os.fsencode(out.name))}"
                              f" bytes long; file systems allow at most {NAME_MAX}")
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


def _check_file(out: Path, recognise: Callable[[Path], bool], what: str) -> None:
    _check_path(out)
    if out.is_dir():
        raise OutputPathError(f"output path {out} is a directory; give a file name")
    if out.exists() and not recognise(out):
        raise OutputPathError(f"output file {out} exists and is not a {what} written by "
                              "hugsim; refusing to replace it (choose a new name, or remove "
                              "it yourself)")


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


@contextmanager
def _locked(out: Path) -> Iterator[None]:
    """Hold an exclusive lock on ``out`` (a hidden sibling lock file) or refuse at once."""
    import fcntl  # POSIX; hugsim's supported platforms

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
        yield
    finally:
        try:
            os.unlink(path)  # still locked: a waiter that opened it retries on a new file
        finally:
            os.close(fd)


def _clean_leftovers(out: Path) -> None:
    """Remove what killed jobs left beside ``out``; restore a result moved aside."""
    tag = _tag(out)
    aside = sorted(out.parent.glob(f"{tag}-old-*"), key=lambda p: p.stat().st_mtime)
    if aside and not out.exists():
        os.rename(aside.pop(), out)  # killed between the two renames of _place_directory
    for path in [*out.parent.glob(f"{tag}-tmp-*"), *aside]:
        if path.is_dir() and not path.is_symlink():
            shutil.rmtree(path, ignore_errors=True)
        else:
            path.unlink(missing_ok=True)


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


def _park(staged: Path, out: Path, reason: str, suffix: str = "") -> None:
    """The destination changed during the job: keep the new result under a visible name."""
    stamp = datetime.now(UTC).strftime("%Y%m%dT%H%M%SZ")
    stem = out.name[:len(out.name) - len(suffix)] if suffix else out.name
    new = out.with_name(f"{stem[:200]}.new-{stamp}{suffix}")
    os.rename(staged, new)
    raise OutputPathError(f"{reason}; the new result was kept as {new}")


def _place_directory(staged: Path, out: Path) -> None:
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
    old = Path(tempfile.mkdtemp(prefix=f"{_tag(out)}-old-", dir=out.parent))
    os.rename(out, old)
    os.rename(staged, out)
    shutil.rmtree(old, ignore_errors=True)


def _write_marker(directory: Path, kind: str) -> None:
    files = {p.name: _sha256(p) for p in sorted(directory.iterdir()) if p.is_file()}
    marker = {"written_by": "hugsim", "hugsim_version": __version__, "kind": kind,
              "created_utc": datetime.now(UTC).isoformat(timespec="seconds"),
              "files": files}
    (directory / MARKER).write_text(json.dumps(marker, indent=2) + "\n")


@contextmanager
def _staged(out: Path, check: Callable[[], None]) -> Iterator[None]:
    """Check, create the folders, lock, clean, check again (under the lock); undo the
    folders created if the job fails; an OSError about the output location becomes an
    OutputPathError (one about an input, or a UserError, passes as it is)."""
    check()
    try:
        created = _make_parent(out)
    except OSError as exc:
        raise OutputPathError(f"cannot write {out}: {exc.strerror or exc}") from None
    ok = False
    try:
        with _locked(out):
            _clean_leftovers(out)
            check()
            yield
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
    with _staged(out, lambda: _check_directory(out)):
        staged = Path(tempfile.mkdtemp(prefix=f"{_tag(out)}-tmp-", dir=out.parent))
        try:
            yield staged
            _write_marker(staged, kind)
            staged.chmod(_umask_mode(0o777))  # mkdtemp makes it private; a result is not
            _place_directory(staged, out)
        except BaseException:
            shutil.rmtree(staged, ignore_errors=True)
            raise


@contextmanager
def result_file(out: str | Path, *, recognise: Callable[[Path], bool],
                what: str) -> Iterator[Path]:
    """Write one result file safely (see the module docstring).

    Yields a hidden staging path beside ``out`` with the same suffix; write the file there.
    When the ``with`` block ends normally it is flushed to disk and renamed to ``out``.

    Parameters
    ----------
    out
        The file to write.
    recognise
        ``recognise(path)`` is True if an existing file at ``out`` was written by hugsim
        (and so may be replaced).
    what
        What the file is, for messages (``"sweep netCDF file"``).
    """
    out = Path(out)
    check = lambda: _check_file(out, recognise, what)  # noqa: E731
    with _staged(out, check):
        fd, name = tempfile.mkstemp(prefix=f"{_tag(out)}-tmp-", suffix=out.suffix,
                                    dir=out.parent)
        os.close(fd)
        staged = Path(name)
        try:
            yield staged
            with open(staged, "rb+") as f:
                os.fsync(f.fileno())
            staged.chmod(_umask_mode(0o666))
            try:
                check()
            except OutputPathError as exc:
                _park(staged, out, str(exc), out.suffix)
            os.replace(staged, out)
        except BaseException:
            staged.unlink(missing_ok=True)
            raise


#: The file formats :func:`hugsim.plotting.save_figures` writes.
FIGURE_FORMATS = ("png", "pdf", "svg")
#: Resolution of PNG figures (and of anything rasterized in a PDF or SVG) [dots/in].
FIGURE_DPI = 200

__all__ = ["FIGURE_DPI", "FIGURE_FORMATS", "MARKER", "read_marker", "result_directory",
           "result_file"]
