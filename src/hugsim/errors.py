"""The base of every error that means "the user's input is wrong" (exit status 2 at the
command line). Imports nothing else of hugsim, so every layer may use it.

Subclasses of :class:`UserError` are raised for bad files, bad values and unusable output
paths; anything else that escapes the library is a bug. :class:`UserError` is a
``ValueError`` so that code written against the earlier, plainer errors keeps working.
"""

from __future__ import annotations


class UserError(ValueError):
    """Bad input: a file, a value, a name or an output path the user can fix."""


class MissingFileError(UserError, FileNotFoundError):
    """An input file (vehicle, scenario, mission, sweep, calibration, series) that does not
    exist."""


class OutputPathError(UserError):
    """An output location hugsim will not write: it holds what hugsim did not write, it is
    a symbolic link, its folder cannot be written, or another hugsim process is writing it."""


def failure_text(exc: BaseException) -> str:
    """An error that one run (of an ensemble, of a calibration's evaluations) is recorded
    with: a user error's own message, or the type and message of anything else (an
    overflow, a division by zero)."""
    return str(exc) if isinstance(exc, UserError) else f"{type(exc).__name__}: {exc}"


__all__ = ["MissingFileError", "OutputPathError", "UserError", "failure_text"]
