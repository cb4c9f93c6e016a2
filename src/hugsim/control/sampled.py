"""Sampled closed loop: controllers run every ``sample_s`` seconds and their commands are
held (zero-order hold) while the compiled integrator advances the model, as on a vehicle's
computer. The controllers' state lives in the controller objects, not in the ODE.

Each sample calls the compiled Dormand-Prince integrator once over one hold interval, with
the held commands as constant schedules (:class:`HoldStepper`): no per-step Python, and
little per sample.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping

import numpy as np

from ..core import integrate as K
from ..core.environment import current_times_count
from ..core.holds import Hold
from ..core.layout import N_INPUTS
from ..core.records import Forcing, Schedule, Scratch, Span, Stops
from ..errors import UserError
from ..halting import new_halt_flag
from ..inputs import Inputs
from ..outcome import Outcome, kernel_outcome
from ..problem import DivergenceGuard, Problem
from ..solve import solve
from ..solvers import Dopri5, Scipy

BACKENDS = ("compiled", "scipy")


class HoldStepper:
    """Advance a model over one hold interval with constant commands, in one call of the
    compiled Dormand-Prince integrator (the building block of every sampled loop)."""

    def __init__(self, model, *, rtol: float = 1e-6, atol: float = 1e-9,
                 guard: DivergenceGuard | None = None, backend: str = "compiled"):
        if backend not in BACKENDS:
            raise UserError(f"backend = {backend!r} is not one of {', '.join(BACKENDS)}")
        self.model = model
        self.backend = backend
        self.guard = guard or DivergenceGuard()
        self.solver = (Dopri5 if backend == "compiled" else Scipy)(rtol=rtol, atol=atol)
        limits = model.input_limits()
        self._lo = np.array([limits[k][0] for k in model.input_names]) - 1e-12
        self._hi = np.array([limits[k][1] for k in model.input_names]) + 1e-12
        # the kernel records that do not change from one hold to the next
        # a hold is short: Ctrl-C reaches the Python loop between holds, so no halt thread
        self._tableau, self._control = (self.solver.kernel(new_halt_flag())
                                        if backend == "compiled" else (None, None))
        self._guard = self.guard.record()
        self._stops = Stops(math.nan, False)
        # one knot per input channel: the held command
        self._times = np.zeros(N_INPUTS)
        self._offsets = np.arange(N_INPUTS + 1, dtype=np.int64)
        self._modes = np.zeros(N_INPUTS, dtype=np.int64)
        self._out = np.empty((2, model.n_states))
        self._span = np.zeros(2)
        self._scratch = (K.new_scratch(self._tableau, model.n_states)
                         if backend == "compiled" else None)

    @property
    def steady_water(self) -> bool:
        """Whether the water is steady in time: then each hold starts at t = 0 (the step
        sequence, and the numbers, of a run from 0), else at the run's time."""
        return current_times_count(self.model.water) <= 1

    def kernel_hold(self) -> tuple[Hold, Scratch]:
        """The compiled hold's record and working arrays, for a kernel that holds commands
        itself (:func:`hugsim.core.holds.hold_commands`)."""
        if self.backend != "compiled":
            raise UserError("a compiled hold needs backend = 'compiled'")
        return (Hold(self._tableau, self._control, self._guard, self._stops, self._times,
                     self._offsets, self._modes, self._span, self._out, self.steady_water),
                self._scratch)

    def command_vector(self, commands: Mapping[str, float]) -> np.ndarray:
        """The input vector of named commands (others zero), checked against the limits
        unless the model has actuator dynamics (then its actuators saturate)."""
        u = np.zeros(N_INPUTS)
        for name, value in commands.items():
            u[self.model.input_names.index(name)] = value
        if not self.model.actuators and (np.any(u < self._lo) or np.any(u > self._hi)):
            Inputs(dict(commands)).check_limits(self.model)  # raises, naming the input
        return u

    def advance(self, t: float, x: np.ndarray, u: np.ndarray,
                hold_s: float) -> tuple[np.ndarray | None, Outcome | None]:
        """(state at t + hold_s, None), or (None, the divergence's outcome, in the run's
        time)."""
        if self.backend == "scipy":
            if current_times_count(self.model.water) > 1:  # its runs start at t = 0
                raise UserError("a sampled controller on a scipy solver needs a current "
                                "that is steady in time; use a compiled solver")
            held = Inputs(dict(zip(self.model.input_names, u, strict=True)))
            res = solve(Problem(self.model, held, hold_s, x, dt_s=hold_s, guard=self.guard),
                        self.solver)
            if res.status == "diverged":
                return None, res.outcome.shifted(t)
            return np.array(res.x_final, dtype=float), None
        # the run's clock matters only to a current that varies in time; otherwise each
        # hold starts at 0, which keeps the step sequence (and the numbers) of steady water
        start = 0.0 if self.steady_water else t
        span = np.array([start, start + hold_s])
        o = K.integrate_outcome(self.model.kernel_kind, self.model.params,
                                np.ascontiguousarray(x, dtype=float), Span(span, span),
                                Forcing(Schedule(self._times, u, self._offsets, self._modes),
                                        self.model.water),
                                self._tableau, self._control, self._guard, self._stops,
                                self._out, self._scratch)
        if o.status != K.RUN_COMPLETED:
            return None, self.failure(o, t)
        return np.array(o.y_final, dtype=float), None

    def failure(self, o, t: float) -> Outcome:
        """The :class:`~hugsim.outcome.Outcome` of a hold from t that the kernel's Outcome
        ``o`` says diverged, in the run's time (a hold in steady water ran from 0)."""
        start = 0.0 if self.steady_water else t
        return kernel_outcome(o, self.model.state_names, self.guard, {},
                              self.solver).shifted(t - start)


def simulate_sampled(model, law: Callable[[float, np.ndarray, float], Mapping[str, float]],
                     duration_s: float, x0=None, *, sample_s: float = 0.2,
                     base: Mapping[str, float] | None = None, rtol: float = 1e-6,
                     atol: float = 1e-9, guard: DivergenceGuard | None = None,
                     backend: str = "compiled"):
    """Run ``model`` under a sampled control law.

    ``law(t, x, dt) -> {input name: command}`` is called at t = 0, sample_s, 2 sample_s, ...
    with the state at that instant; its commands (merged over ``base``, other inputs zero)
    are held for one sample and must lie within the actuator limits (clip them in the law)
    unless the model has actuator dynamics (then commands beyond the limits saturate).
    ``backend = "compiled"`` advances each hold interval in one compiled Dormand-Prince
    call, ``"scipy"`` with :func:`hugsim.simulate` on scipy's RK45 (slower; the same steps).

    Returns
    -------
    (t, states, inputs, outcome)
        The sample times, the states at them, the commands held from each of them, and
        the :class:`~hugsim.outcome.Outcome` (completed, or the divergence; the arrays
        then stop at the last valid sample).
    """
    if not (sample_s > 0 and duration_s > 0):
        raise UserError(f"sample_s = {sample_s} and duration_s = {duration_s} must be > 0")
    stepper = HoldStepper(model, rtol=rtol, atol=atol, guard=guard, backend=backend)
    n = int(round(duration_s / sample_s))
    x = model.initial_state() if x0 is None else np.array(x0, dtype=float)
    commands = dict(base or {})
    ts, xs, us = [0.0], [x.copy()], []
    u = np.zeros(N_INPUTS)
    for k in range(n):
        t = k * sample_s
        commands.update(law(t, x, sample_s))
        u = stepper.command_vector(commands)
        us.append(u)
        x, failure = stepper.advance(t, x, u, sample_s)
        if x is None:
            return np.array(ts), np.array(xs), np.array(us[:len(ts)]), failure
        ts.append(t + sample_s)
        xs.append(x)
    us.append(u.copy())
    return np.array(ts), np.array(xs), np.array(us), Outcome.completed(ts[-1])
