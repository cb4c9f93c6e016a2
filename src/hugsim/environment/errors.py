"""The error of a bad environment: a water column, a current table or a place and time."""

from __future__ import annotations

from ..errors import UserError


class EnvironmentConfigError(UserError):
    """A bad water column, current, start time or start position: the message names the
    field, the value and what is allowed."""


__all__ = ["EnvironmentConfigError"]
