"""``solve(problem, solver) -> SimResult``: one problem, one solver, one outcome.

The compiled solvers (:class:`~hugsim.solvers.Dopri5`, :class:`~hugsim.solvers.RK4`) run
the whole integration in one call of :func:`hugsim.core.integrate.integrate`; the scipy
solvers step scipy's ODE solvers (:mod:`hugsim.scipy_loop`). Both restart at every schedule
breakpoint, sample the uniform output grid, locate the events, apply the same divergence
guard (:func:`hugsim.core.integrate.check_state`) and say how the run ended as an
:class:`~hugsim.outcome.Outcome`.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .core import integrate as K
from .core.records import Forcing, Guard, Span, StepControl, Stops, Tableau
from .errors import UserError
from .events import builtin_stops
from .halting import new_halt_flag, run_halting
from .inputs import Inputs
from .outcome import kernel_outcome
from .problem import Problem
from .results import SimResult
from .solvers import RK4, Dopri5, Scipy


def kernel_stops(problem: Problem) -> tuple[Stops, dict[str, str]]:
    """The problem's built-in events as the kernels' record, and their names; a UserError
    if it has any other event."""
    found = builtin_stops(problem.events)
    if found is None:
        raise UserError("the compiled solvers (Dopri5, RK4) and the ensembles take only the "
                        "events depth_reached (at most one) and surfaced; solve other "
                        "events with hugsim.solvers.Scipy")
    depth, surface, names = found
    return Stops(depth, surface), names


class KernelSetup(NamedTuple):
    """What the compiled driver needs of a problem and a solver besides the model's
    parameters, the initial state and the output buffer."""

    span: Span
    forcing: Forcing
    tableau: Tableau
    control: StepControl
    guard: Guard
    stops: Stops
    event_names: dict


# Step attempts a compiled run may take in the calling thread (about half a second): a
# run that needs more is run again in a worker thread, so that Ctrl-C and a wall-time
# budget can halt it (hugsim.halting); a short run pays no thread.
QUICK_STEPS = 100_000


def check_budget(problem: Problem, solver) -> None:
    """Refuse before the work a run that cannot finish within ``solver.max_steps``: its
    duration over its step length (``max_step``, RK4's ``step_s``) is more steps."""
    need = solver.expected_steps(problem.duration_s)
    if need > solver.max_steps:
        step = getattr(solver, "step_s", getattr(solver, "max_step", None))
        raise UserError(f"a {problem.duration_s:g} s run with steps of at most {step:g} s "
                        f"takes at least {need:.3g} steps, beyond the step budget max_steps "
                        f"= {solver.max_steps:,}: use a longer step or a larger max_steps")


def kernel_setup(problem: Problem, solver: Dopri5 | RK4,
                 halt: np.ndarray | None = None) -> KernelSetup:
    """The kernel records of ``problem`` and ``solver`` (a UserError if the compiled
    solvers cannot run the problem): the one set-up of every compiled integration.
    ``halt`` is the flag the kernel reads (:mod:`hugsim.halting`); default a new one."""
    if not isinstance(solver, (Dopri5, RK4)):
        raise UserError(f"solver = {solver!r}: the compiled path needs a compiled solver "
                        "(hugsim.solvers.Dopri5 or RK4)")
    if not isinstance(problem.inputs, Inputs):
        raise UserError("the compiled solvers (Dopri5, RK4) need hugsim.Inputs schedules; "
                        "solve a callable input u(t, x) with hugsim.solvers.Scipy")
    stops, names = kernel_stops(problem)
    check_budget(problem, solver)
    tableau, control = solver.kernel(new_halt_flag() if halt is None else halt)
    return KernelSetup(problem.span(), Forcing(problem.inputs.pack(), problem.model.water),
                       tableau, control,
                       problem.guard.record(), stops, names)


def solve(problem: Problem, solver: Dopri5 | RK4 | Scipy = Dopri5()) -> SimResult:
    """Integrate ``problem`` with ``solver``.

    Returns
    -------
    SimResult
        With ``outcome`` (and ``status``: ``"completed"``, ``"event"`` when a terminal
        event stopped it, ``"diverged"``), output up to the stop.
    """
    if isinstance(solver, Scipy):
        from .scipy_loop import solve_scipy
        check_budget(problem, solver)
        return solve_scipy(problem, solver)
    halt = new_halt_flag()
    setup = kernel_setup(problem, solver, halt)
    model, span = problem.model, setup.span
    out = np.full((span.grid.size, model.n_states), np.nan)
    x0 = np.array(problem.x0)

    def run(control):
        return K.integrate_outcome(model.kernel_kind, model.params, x0, *setup[:3], control,
                                   *setup[4:6], out)

    o = None
    if math.isinf(solver.max_wall_s):  # most runs are short: run them here, as they are
        o = run(setup.control._replace(max_steps=min(solver.max_steps, QUICK_STEPS)))
        if o.status == K.RUN_HALTED and solver.max_steps > QUICK_STEPS:
            o = None  # a long run: run it again where Ctrl-C and a time budget can stop it
    if o is None:
        o, interrupted = run_halting(lambda: run(setup.control), halt, solver.max_wall_s)
        if interrupted:
            raise KeyboardInterrupt
    t_out = span.grid[:o.n_out]
    outcome = kernel_outcome(o, model.state_names, problem.guard, setup.event_names, solver)
    return SimResult(
        t=t_out, states=out[:o.n_out], inputs=problem.inputs.evaluate(t_out), model=model,
        outcome=outcome, t_final=float(o.t_final), x_final=np.array(o.y_final, dtype=float),
        event_times={outcome.event: [outcome.t]} if outcome.status == "event" else {},
        solver=dict(solver.options(), nfev=int(o.nfev), njev=0, nlu=0,
                    n_steps=int(o.nsteps), n_rejected=int(o.nrejected),
                    n_segments=int(span.cuts.size - 1)))

__all__ = ["KernelSetup", "check_budget", "kernel_setup", "kernel_stops", "solve"]
