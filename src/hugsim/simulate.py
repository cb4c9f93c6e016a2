"""simulate(): the convenience over :class:`~hugsim.Problem` and :func:`~hugsim.solve`.

``simulate(model, inputs, duration_s, x0, method=..., backend=...)`` builds the problem
and picks the solver: the compiled Dormand-Prince (or RK4) path where the inputs are
schedules and the events built-in ones, else scipy's ``method``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

from .errors import UserError
from .problem import DivergenceGuard, Problem
from .results import SimResult
from .solve import solve
from .solvers import RK4, SCIPY_METHODS, Dopri5, Scipy

METHODS = SCIPY_METHODS
BACKENDS = ("auto", "compiled", "scipy")


def simulate(model, inputs=None, duration_s: float = 100.0, x0: Sequence[float] | None = None,
             *, dt_s: float = 0.1, events: Sequence[Callable] = (), method: str = "RK45",
             rtol: float = 1e-6, atol: float = 1e-9, max_step: float = math.inf,
             guard: DivergenceGuard = DivergenceGuard(), backend: str = "auto") -> SimResult:
    """Integrate ``model`` from ``x0`` for ``duration_s`` seconds.

    Parameters
    ----------
    model, inputs, duration_s, x0, dt_s, events, guard
        The run, as for :class:`~hugsim.Problem`: the
        :class:`~hugsim.model.GliderModel`, :class:`~hugsim.inputs.Inputs` (or a callable
        ``u(t, x)``, scipy backend), the length [s], the initial state (default at rest),
        the output spacing [s], terminal events (:func:`~hugsim.depth_reached`,
        :func:`~hugsim.surfaced`, or any ``g(t, x)`` on the scipy backend) and the
        divergence bounds.
    method, rtol, atol, max_step
        Any ``solve_ivp`` method and its tolerances; or ``"RK4"``, classical fixed-step
        Runge-Kutta 4 with step ``max_step`` (compiled backend only; rtol, atol unused).
    backend
        ``"scipy"``: scipy's solver stepping the compiled right-hand side
        (:class:`~hugsim.solvers.Scipy`). ``"compiled"``: the whole integration in compiled
        code (:class:`~hugsim.solvers.Dopri5`, the same steps as scipy's RK45, or
        :class:`~hugsim.solvers.RK4`). ``"auto"`` (default): compiled where it can run the
        problem, else scipy.

    Returns
    -------
    SimResult
        With ``outcome`` and ``status`` ``"completed"``, ``"event"`` (a terminal event
        stopped it) or ``"diverged"`` (see ``message``); output up to the stop.
    """
    problem = Problem(model, inputs, duration_s, x0, dt_s=dt_s, events=tuple(events),
                      guard=guard)
    return solve(problem, choose_solver(problem, method, rtol, atol, max_step, backend))


def choose_solver(problem: Problem, method: str = "RK45", rtol: float = 1e-6,
                  atol: float = 1e-9, max_step: float = math.inf, backend: str = "auto"):
    """The solver object that ``simulate(..., method, rtol, atol, max_step, backend)``
    uses for ``problem``."""
    if method not in METHODS and method != "RK4":
        raise UserError(f"method = {method!r} is not one of {', '.join(METHODS)}, RK4")
    if backend not in BACKENDS:
        raise UserError(f"backend = {backend!r} is not one of {', '.join(BACKENDS)}")
    if method == "RK4":
        if backend == "scipy":
            raise UserError("method = 'RK4' exists only on the compiled backend")
        if not (isinstance(max_step, (int, float)) and math.isfinite(max_step)):
            raise UserError("method = 'RK4' is fixed-step: give its step as max_step [s]")
        return RK4(max_step)
    compilable = problem.compilable and method == "RK45"
    if backend == "compiled" and not compilable:
        raise UserError("backend = 'compiled' needs Inputs schedules (not a callable), "
                        "method 'RK45' or 'RK4' and only the events depth_reached (at most "
                        "one) and surfaced")
    if backend == "compiled" or (backend == "auto" and compilable):
        return Dopri5(rtol=rtol, atol=atol, max_step=max_step)
    return Scipy(method, rtol=rtol, atol=atol, max_step=max_step)


__all__ = ["BACKENDS", "METHODS", "choose_solver", "simulate"]
