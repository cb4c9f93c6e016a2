"""The scipy path of :func:`hugsim.solve`: scipy's ODE solvers (``scipy.integrate.RK45``
and the other methods of ``solve_ivp``) stepped one step at a time over the compiled
right-hand side.

An own stepping loop instead of ``solve_ivp``, so that a diverging run keeps its output up
to the divergence, schedule breakpoints restart the solver, the guard is the compiled
path's (:func:`hugsim.core.integrate.check_state`), and a failure inside the right-hand
side stops with an :class:`~hugsim.outcome.Outcome` instead of a traceback.
"""

from __future__ import annotations

import time

import numpy as np

from .core import integrate as K
from .core.layout import N_INPUTS
from .core.records import Forcing
from .core.rhs import STATUS_OK, model_rhs, scheduled_rhs
from .errors import UserError
from .events import bind_event
from .inputs import InputLimitError, Inputs
from .outcome import Outcome, StopReason, guard_outcome, rhs_failure
from .problem import Problem
from .results import SimResult
from .solvers import Scipy


class _Failure(Exception):
    """A right-hand-side failure inside a scipy solver's call, carried out of it."""

    def __init__(self, outcome_at):
        self.outcome_at = outcome_at  # t_valid -> Outcome


def solve_scipy(problem: Problem, solver: Scipy) -> SimResult:
    """Integrate ``problem`` with scipy's ``solver.method`` (see :func:`hugsim.solve`)."""
    import scipy.integrate  # 0.4 s to import; the compiled path does not need it

    model = problem.model
    fun, hold, input_history = _rhs(model, problem.inputs)
    loop = _Loop(problem, fun, hold, getattr(scipy.integrate, solver.method),
                 dict(rtol=solver.rtol, atol=solver.atol, max_step=solver.max_step), solver)
    cuts = problem.cuts
    for a, b in zip(cuts[:-1], cuts[1:], strict=True):
        if not loop.run_segment(a, b):
            break
    k = loop.n_out
    t_out = problem.grid[:k]
    x_out = loop.x_out[:k]
    return SimResult(
        t=t_out, states=x_out, inputs=input_history(t_out, x_out), model=model,
        outcome=loop.finish(), t_final=loop.t, x_final=loop.y.copy(),
        event_times=loop.event_times,
        solver=dict(solver.options(), nfev=loop.nfev, njev=loop.njev, nlu=loop.nlu,
                    n_steps=loop.n_steps, n_segments=len(cuts) - 1))


def _rhs(model, inputs):
    """The solver's f(t, x), the hold-time cell, and the recorder of the inputs."""
    kind = model.kernel_kind
    prm, water, work = model.params, model.water, np.zeros_like(model.work)
    ubuf = np.zeros(N_INPUTS)
    hold = np.zeros(1)
    n = model.n_states

    def fail(status, t):
        raise _Failure(lambda t_valid: rhs_failure(status, t, t_valid))

    if isinstance(inputs, Inputs):
        forcing = Forcing(inputs.pack(), water)

        def fun(t, x):
            dx = np.empty(n)
            status = scheduled_rhs(kind, t, hold[0], x, forcing, prm, work, ubuf, dx)
            if status != STATUS_OK:
                fail(status, t)
            return dx

        def history(t, x):
            return inputs.evaluate(t)
        return fun, hold, history

    limits = model.input_limits()
    lo = np.array([limits[k][0] for k in model.input_names]) - 1e-12
    hi = np.array([limits[k][1] for k in model.input_names]) + 1e-12

    def command(t, x):
        u = np.asarray(inputs(t, x), dtype=float)
        if u.shape != (N_INPUTS,) or not np.all(np.isfinite(u)):
            raise UserError(f"the input function must return {N_INPUTS} finite numbers "
                            f"({', '.join(model.input_names)}), got {u!r} at t = {t:g} s")
        bad = np.flatnonzero((u < lo) | (u > hi)) if not model.actuators else ()
        if len(bad):
            name = model.input_names[bad[0]]
            raise InputLimitError(f"input function: {name} = {u[bad[0]]:.6g} at t = {t:g} s "
                                  f"is outside the limits {limits[name]}")
        return u

    def fun(t, x):
        dx = np.empty(n)
        status = model_rhs(kind, t, x, command(t, x), prm, water, work, dx)
        if status != STATUS_OK:
            fail(status, t)
        return dx

    def history(t, x):
        rows = [command(ti, xi) for ti, xi in zip(t, x, strict=True)]
        return np.array(rows).reshape(len(t), N_INPUTS)
    return fun, hold, history


class _Loop:
    """Step-by-step integration with grid sampling, events and the divergence guard."""

    def __init__(self, problem: Problem, fun, hold, solver_cls, options, budget: Scipy):
        self.fun, self.hold, self.grid = fun, hold, problem.grid
        self.solver_cls, self.options = solver_cls, options
        self.budget = budget
        self.deadline = time.monotonic() + budget.max_wall_s
        self.kind, self.names = problem.model.kernel_kind, problem.model.state_names
        self.guard = problem.guard
        self._guard = problem.guard.record()
        self.events = [bind_event(ev, problem.model) for ev in problem.events]
        y0 = np.array(problem.x0)
        self.x_out = np.full((self.grid.size, y0.size), np.nan)
        self.n_out = 0
        self.t, self.y = 0.0, y0
        self.outcome = None
        self.event_times: dict[str, list[float]] = {}
        self.nfev = self.njev = self.nlu = self.n_steps = 0
        if not self._stop_if_rejected(0.0, self.y, initial=True):
            self._sample_until(0.0, lambda t: self.y)
        self._g_old = [float(ev(0.0, self.y)) for ev in self.events]

    def run_segment(self, a: float, b: float) -> bool:
        """Integrate over [a, b]; False when the run has stopped."""
        if self.outcome is not None:
            return False
        self.hold[0] = 0.5 * (a + b)
        try:
            solver = self.solver_cls(self.fun, a, self.y, b, **self.options)
        except _Failure as exc:
            self.outcome = exc.outcome_at(self.t)
            return False
        try:
            while solver.status == "running":
                if self.n_steps >= self.budget.max_steps:
                    self.outcome = Outcome(StopReason.STEP_BUDGET, self.t, self.t,
                                           detail=f"{self.budget.max_steps:,}")
                    return False
                if time.monotonic() > self.deadline:
                    self.outcome = Outcome(StopReason.TIME_BUDGET, self.t, self.t,
                                           detail=f"{self.budget.max_wall_s:g}")
                    return False
                msg = solver.step()
                self.n_steps += 1
                if solver.status == "failed":
                    self.outcome = Outcome(StopReason.SOLVER, solver.t, self.t, detail=msg)
                    return False
                if self._stop_if_rejected(solver.t, solver.y):
                    return False
                dense = solver.dense_output()
                t_stop = self._events(solver.t_old, solver.t, solver.y, dense)
                if t_stop is not None:
                    self._sample_until(t_stop, dense)
                    self.t, self.y = t_stop, np.asarray(dense(t_stop), dtype=float)
                    return False
                self._sample_until(solver.t, dense)
                self.t, self.y = solver.t, solver.y.copy()
        except _Failure as exc:
            self.outcome = exc.outcome_at(self.t)
            return False
        finally:
            self.nfev += int(solver.nfev)
            self.njev += int(getattr(solver, "njev", 0) or 0)
            self.nlu += int(getattr(solver, "nlu", 0) or 0)
        return True

    def finish(self) -> Outcome:
        """How the run ended (completed if nothing stopped it)."""
        return self.outcome or Outcome.completed(self.t)

    def _stop_if_rejected(self, t, y, *, initial: bool = False) -> bool:
        why, index = K.check_state(self.kind, np.asarray(y, dtype=float), self._guard)
        if why == K.WHY_NONE:
            return False
        self.outcome = guard_outcome(why, index, y, t, self.t, self.names, self.guard,
                                     initial=initial)
        return True

    def _sample_until(self, t_new, dense):
        while self.n_out < self.grid.size and self.grid[self.n_out] <= t_new * (1 + 1e-14):
            self.x_out[self.n_out] = dense(self.grid[self.n_out])
            self.n_out += 1

    def _events(self, t_old, t_new, y_new, dense):
        """Record events between t_old and t_new; the time of a terminal one, else None."""
        found = []
        for i, ev in enumerate(self.events):
            g_old, g_new = self._g_old[i], float(ev(t_new, y_new))
            self._g_old[i] = g_new
            direction = getattr(ev, "direction", 0.0)
            up, down = g_old < 0 <= g_new, g_old > 0 >= g_new
            if not ((up and direction >= 0) or (down and direction <= 0)):
                continue
            from scipy.optimize import brentq
            t_root = brentq(lambda s, ev=ev: ev(s, dense(s)), t_old, t_new, xtol=1e-10)
            found.append((t_root, getattr(ev, "__name__", f"event {i}"),
                          getattr(ev, "terminal", True), getattr(ev, "hugsim_event", None)))
        found.sort(key=lambda item: item[0])
        for t_root, name, terminal, spec in found:  # in time order, to the first terminal
            self.event_times.setdefault(name, []).append(t_root)
            if terminal:
                reason = {"depth": StopReason.DEPTH, "surface": StopReason.SURFACE}.get(
                    spec[0] if spec else None, StopReason.EVENT)
                self.outcome = Outcome(reason, t_root, t_root, event=name)
                return t_root
        return None
