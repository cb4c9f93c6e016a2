"""How to integrate a :class:`~hugsim.Problem`: frozen solver objects.

- :class:`Dopri5`: Dormand-Prince 5(4) with adaptive steps, compiled (the whole run in
  numba; the same steps as scipy's RK45).
- :class:`RK4`: the classical Runge-Kutta method with a fixed step, compiled.
- :class:`Scipy`: any ``scipy.integrate`` solver (RK45, RK23, DOP853, Radau, BDF, LSODA)
  stepping the compiled right-hand side; takes callable inputs and any events.

The compiled ones are tableaus (:mod:`hugsim.core.tableaus`) for one driver
(:func:`hugsim.core.integrate.integrate`); adding an explicit method is adding a tableau
and a class here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .core import tableaus
from .core.records import StepControl, Tableau
from .errors import UserError

SCIPY_METHODS = ("RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA")
# Step attempts per run before a run is stopped (about a minute of a 6-DOF run on the
# development machine; a glider run of 1000 s takes about 1,200).
DEFAULT_MAX_STEPS = 10_000_000
# The smallest relative tolerance float64 can honour (scipy raises smaller ones to it).
MIN_RTOL = 100 * float(np.finfo(float).eps)


def _number(name: str, value, *, allow_inf: bool = False) -> float:
    ok = isinstance(value, (int, float)) and not isinstance(value, bool)
    if not (ok and value > 0 and (math.isfinite(value) or (allow_inf and value == math.inf))):
        allowed = "a number > 0 (inf for no limit)" if allow_inf else "a finite number > 0"
        raise UserError(f"{name} = {value!r} must be {allowed}")
    return float(value)


@dataclass(frozen=True, kw_only=True)
class _Budget:
    """How much one run may take: ``max_steps`` step attempts (accepted and rejected) and
    ``max_wall_s`` seconds of wall time. A run that reaches either stops with the
    outcome ``step_budget`` or ``time_budget`` (not diverged, not valid) and a message
    that says how to go on; a problem that needs millions of steps is usually stiff."""

    max_steps: int = DEFAULT_MAX_STEPS
    max_wall_s: float = math.inf

    def __post_init__(self):
        if isinstance(self.max_steps, bool) or not isinstance(self.max_steps, int) \
                or self.max_steps < 1:
            raise UserError(f"max_steps = {self.max_steps!r} must be a whole number >= 1")
        object.__setattr__(self, "max_wall_s", _number("max_wall_s", self.max_wall_s,
                                                       allow_inf=True))

    def control(self, rtol: float, atol: float, max_step: float, step: float,
                halt: np.ndarray) -> StepControl:
        return StepControl(rtol, atol, min(max_step, 1e300), step, self.max_steps, halt)

    def expected_steps(self, duration_s: float) -> float:
        """The fewest steps the run can take (its duration over the step length)."""
        return 0.0


@dataclass(frozen=True, kw_only=True)
class _Adaptive(_Budget):
    """Relative and absolute tolerances and the largest step [s] of an adaptive method."""

    rtol: float = 1e-6
    atol: float = 1e-9
    max_step: float = math.inf

    def __post_init__(self):
        super().__post_init__()
        object.__setattr__(self, "rtol", _number("rtol", self.rtol))
        if self.rtol < MIN_RTOL:
            raise UserError(f"rtol = {self.rtol!r} is below what float64 arithmetic can "
                            f"resolve: use rtol >= {MIN_RTOL:.3g}")
        object.__setattr__(self, "atol", _number("atol", self.atol))
        object.__setattr__(self, "max_step", _number("max_step", self.max_step,
                                                     allow_inf=True))

    def expected_steps(self, duration_s: float) -> float:
        return duration_s / self.max_step


@dataclass(frozen=True, kw_only=True)
class Dopri5(_Adaptive):
    """Dormand-Prince 5(4), adaptive, compiled (scipy RK45's step control and steps)."""

    method = "RK45"

    def kernel(self, halt: np.ndarray) -> tuple[Tableau, StepControl]:
        """The tableau and step control for the compiled driver (``halt``: the flag the
        caller may set while it runs)."""
        return tableaus.DORMAND_PRINCE_54, self.control(self.rtol, self.atol, self.max_step,
                                                        0.0, halt)

    def options(self) -> dict:
        """What ``SimResult.solver`` records of it."""
        return dict(method=self.method, backend="compiled", rtol=self.rtol, atol=self.atol,
                    max_step=self.max_step)


@dataclass(frozen=True)
class RK4(_Budget):
    """Classical fourth-order Runge-Kutta, fixed step, compiled: each interval between
    restarts is divided into equal steps no longer than ``step_s`` [s]; the output grid
    is sampled from the cubic Hermite interpolant."""

    step_s: float

    method = "RK4"

    def __post_init__(self):
        super().__post_init__()
        object.__setattr__(self, "step_s", _number("step_s", self.step_s))

    def kernel(self, halt: np.ndarray) -> tuple[Tableau, StepControl]:
        return tableaus.RK4, self.control(0.0, 0.0, self.step_s, self.step_s, halt)

    def expected_steps(self, duration_s: float) -> float:
        return duration_s / self.step_s

    def options(self) -> dict:
        return dict(method=self.method, backend="compiled", rtol=None, atol=None,
                    max_step=self.step_s)


@dataclass(frozen=True)
class Scipy(_Adaptive):
    """A ``scipy.integrate`` ODE solver (``method``: one of :data:`SCIPY_METHODS`) stepped
    one step at a time over the compiled right-hand side, with hugsim's restarts, grid,
    events and guard: ``Scipy("Radau", rtol=1e-8)``."""

    method: str = "RK45"

    def __post_init__(self):
        super().__post_init__()
        if self.method not in SCIPY_METHODS:
            raise UserError(f"method = {self.method!r} is not one of "
                            f"{', '.join(SCIPY_METHODS)}")

    def options(self) -> dict:
        return dict(method=self.method, backend="scipy", rtol=self.rtol, atol=self.atol,
                    max_step=self.max_step)


Solver = Dopri5 | RK4 | Scipy

__all__ = ["DEFAULT_MAX_STEPS", "MIN_RTOL", "RK4", "SCIPY_METHODS", "Dopri5", "Scipy",
           "Solver"]
