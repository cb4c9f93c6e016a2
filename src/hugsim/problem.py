"""A run to solve: :class:`Problem` (model, inputs, duration, initial state, output grid,
events, divergence guard), checked once when it is made, and :class:`DivergenceGuard`.

A problem says what to integrate; a solver (:mod:`hugsim.solvers`) says how;
:func:`hugsim.solve` does it. Both are frozen, so one problem can be solved by several
solvers, and an ensemble flies one problem with many vehicles (:meth:`Problem.with_model`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .core.records import Guard, Span
from .errors import UserError
from .events import builtin_stops
from .inputs import Inputs
from .limits import check, output_samples
from .model import ACTUATED_INPUT_NAMES, GliderModel


def _positive(name: str, value, *, finite: bool = True) -> float:
    """``value`` as a float > 0 (finite unless ``finite`` is False), or a UserError."""
    ok = isinstance(value, (int, float, np.floating, np.integer)) and not isinstance(value, bool)
    if not (ok and value > 0 and (math.isfinite(value) or not finite)):
        allowed = "a finite number > 0" if finite else "a number > 0"
        raise UserError(f"{name} = {value!r} must be {allowed}")
    return float(value)


@dataclass(frozen=True)
class DivergenceGuard:
    """Bounds beyond which a run is declared diverged (a glider never gets near them)."""

    max_speed_ms: float = 10.0
    max_rate_rads: float = 2 * math.pi

    def __post_init__(self):
        for name in ("max_speed_ms", "max_rate_rads"):
            object.__setattr__(self, name, _positive(name, getattr(self, name)))

    def record(self) -> Guard:
        """The guard as the kernels' record."""
        return Guard(self.max_speed_ms, self.max_rate_rads)


def output_grid(duration_s: float, dt_s: float) -> np.ndarray:
    """The uniform output times 0, dt, 2 dt, ... <= duration [s]."""
    grid = np.arange(0.0, duration_s + 0.5 * dt_s, dt_s)
    return grid[grid <= duration_s * (1 + 1e-12)]


@dataclass(frozen=True, eq=False)
class Problem:
    """One run: ``model`` flown under ``inputs`` for ``duration_s`` from ``x0``.

    Parameters
    ----------
    model
        The :class:`~hugsim.GliderModel`.
    inputs
        :class:`~hugsim.Inputs` schedules (checked against the actuator limits here), a
        callable ``u(t, x) -> array`` of the model's inputs in SI units (scipy solvers
        only; checked at every call), or None for all inputs zero.
    duration_s
        Length of the run [s].
    x0
        Initial state in the model's state order (SI, radians); default at rest at the
        origin (actuators, if any, at rest at zero).
    dt_s
        Spacing of the uniform output grid [s].
    events
        Terminal events: :func:`~hugsim.depth_reached`, :func:`~hugsim.surfaced`, or (for
        the scipy solvers) any callable ``g(t, x)`` as for ``scipy.integrate.solve_ivp``.
    guard
        The divergence bounds.
    """

    model: GliderModel
    inputs: Inputs | Callable | None = None
    duration_s: float = 100.0
    x0: np.ndarray | None = None
    dt_s: float = 0.1
    events: tuple = ()
    guard: DivergenceGuard = DivergenceGuard()

    def __post_init__(self):
        if not isinstance(self.model, GliderModel):
            raise UserError(f"model must be a hugsim.GliderModel, got {self.model!r}")
        set_ = object.__setattr__  # frozen: normalise once, here
        set_(self, "duration_s", _positive("duration_s", self.duration_s))
        set_(self, "dt_s", _positive("dt_s", self.dt_s))
        samples = output_samples(self.duration_s, self.dt_s)
        check("HUGSIM_MAX_OUTPUT_BYTES",
              samples * (self.model.n_states + len(self.model.input_names)) * 8,
              f"the output of a {self.duration_s:g} s run sampled every {self.dt_s:g} s "
              f"({samples:.3g} samples of {self.model.n_states} states and "
              f"{len(self.model.input_names)} inputs) in bytes")
        inputs = Inputs() if self.inputs is None else self.inputs
        if isinstance(inputs, Inputs):
            inputs.check_limits(self.model)
        elif not callable(inputs):
            raise UserError(f"inputs must be hugsim.Inputs or a callable u(t, x), got "
                            f"{inputs!r}")
        set_(self, "inputs", inputs)
        model, n = self.model, self.model.n_states
        if self.x0 is None:
            x0 = model.initial_state()
        else:
            try:
                x0 = np.array(self.x0, dtype=float)
            except (TypeError, ValueError):
                x0 = None
            if x0 is None or x0.shape != (n,) or not np.all(np.isfinite(x0)):
                raise UserError(f"x0 must be {n} finite numbers "
                                f"({', '.join(model.state_names)}), got {self.x0!r}")
        check_actuator_state(model, x0)
        x0.flags.writeable = False
        set_(self, "x0", x0)
        events = tuple(self.events)
        for ev in events:
            if not callable(ev):
                raise UserError(f"events: {ev!r} is not a callable g(t, x)")
        set_(self, "events", events)
        if not isinstance(self.guard, DivergenceGuard):
            raise UserError(f"guard must be a hugsim.DivergenceGuard, got {self.guard!r}")

    @property
    def grid(self) -> np.ndarray:
        """The output times [s]."""
        return output_grid(self.duration_s, self.dt_s)

    @property
    def cuts(self) -> np.ndarray:
        """Where the integration restarts: 0, every schedule knot inside the run, the end."""
        knots = self.inputs.breakpoints() if isinstance(self.inputs, Inputs) else []
        return np.array([0.0] + [b for b in knots if 0.0 < b < self.duration_s]
                        + [self.duration_s])

    def span(self) -> Span:
        """Restart times and output grid as the kernels' record."""
        return Span(self.cuts, self.grid)

    @property
    def compilable(self) -> bool:
        """Inputs are schedules and every event is a built-in one: the compiled solvers
        can run it."""
        return isinstance(self.inputs, Inputs) and builtin_stops(self.events) is not None

    def with_model(self, model: GliderModel) -> Problem:
        """The same run with another model (an ensemble's varied vehicle)."""
        return dataclasses.replace(self, model=model,
                                   x0=None if self.x0 is None else np.array(self.x0))


def check_actuator_state(model: GliderModel, x) -> None:
    """Refuse a start with an actuator beyond its travel (actuator dynamics only)."""
    if not model.actuators:
        return
    limits = model.input_limits()
    for k, name in enumerate(ACTUATED_INPUT_NAMES):
        lo, hi = limits[name]
        value = x[model.n_body_states + k]
        if not lo - 1e-12 <= value <= hi + 1e-12:
            raise UserError(f"x0: {name}_actual = {value:.6g} is outside the actuator's "
                            f"travel [{lo:.6g}, {hi:.6g}] (SI units, radians)")


__all__ = ["DivergenceGuard", "Problem", "check_actuator_state", "output_grid"]
