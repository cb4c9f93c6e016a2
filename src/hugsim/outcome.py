"""How a run ended, as data: :class:`StopReason` and :class:`Outcome`.

Both integration paths (compiled and scipy), the sampled loops, the missions and the
ensembles describe a stop by an :class:`Outcome`; its :attr:`Outcome.message` is the one
place where a stop is put into words. Code that needs to know why a run stopped reads
``outcome.reason``, never the message.
"""

from __future__ import annotations

import dataclasses
import enum
import math
from dataclasses import dataclass

import numpy as np

from .core import integrate as K


class StopReason(enum.Enum):
    """Why a run stopped. The value is the short code written into ensemble Datasets
    (``reason``)."""

    COMPLETED = "none"
    DEPTH = "depth"  # the depth_reached event
    SURFACE = "surface"  # the surfaced event
    EVENT = "event"  # another terminal event function (scipy path)
    TIME_LIMIT = "time_limit"  # a mission's max_duration_s
    NONFINITE = "nonfinite"  # a non-finite state
    EULER = "euler"  # pitch at the Euler-angle singularity with out-of-plane motion
    SPEED = "speed"  # speed beyond the divergence guard
    RATE = "rate"  # angular rate beyond the divergence guard
    STEP = "step"  # step size below the floating-point spacing
    RHS = "rhs"  # non-finite derivative or singular mass matrix
    SOLVER = "solver"  # a scipy solver failure
    STEP_BUDGET = "step_budget"  # stopped: the budget of step attempts is spent
    TIME_BUDGET = "time_budget"  # stopped: the wall-time budget is spent
    INTERRUPTED = "interrupted"  # stopped: Ctrl-C (an ensemble's unfinished runs)
    INVALID = "invalid"  # not run: the parameter set or set-up is invalid (ensembles)
    FAILED = "failed"  # an ensemble's run raised an error, or its worker process died

    @property
    def status(self) -> str:
        """``"completed"``, ``"event"``, ``"stopped"`` (a budget or Ctrl-C; the result is
        partial), ``"invalid"``, ``"failed"`` or ``"diverged"``."""
        if self is StopReason.COMPLETED:
            return "completed"
        if self in _EVENTS:
            return "event"
        if self in _STOPPED:
            return "stopped"
        if self is StopReason.INVALID:
            return "invalid"
        if self is StopReason.FAILED:
            return "failed"
        return "diverged"


_EVENTS = (StopReason.DEPTH, StopReason.SURFACE, StopReason.EVENT, StopReason.TIME_LIMIT)
_STOPPED = (StopReason.STEP_BUDGET, StopReason.TIME_BUDGET, StopReason.INTERRUPTED)
REASON_CODES = tuple(r.value for r in StopReason)
STATUSES = ("completed", "event", "diverged", "stopped", "invalid", "failed")


@dataclass(frozen=True)
class Outcome:
    """How a run ended.

    Attributes
    ----------
    reason
        The :class:`StopReason`.
    t
        When: the end of a completed run, the event time, or for a divergence the time of
        the rejected state [s].
    t_valid
        The last valid state's time [s] (a diverged run's output stops there).
    state, value, bound
        The guard's finding: the state (``"u"`` for the speed), its value (SI, radians;
        the speed for SPEED) and the bound it crossed.
    names
        The non-finite states (NONFINITE).
    event
        The event's name (events).
    detail
        Words the reason needs: the solver's message, which right-hand-side failure, a
        time limit, why a parameter set is invalid.
    initial
        The initial state itself was rejected.
    where
        Context put before the message (a mission leg).
    """

    reason: StopReason
    t: float
    t_valid: float
    state: str = ""
    value: float = math.nan
    bound: float = math.nan
    names: tuple[str, ...] = ()
    event: str = ""
    detail: str = ""
    initial: bool = False
    where: str = ""

    @classmethod
    def completed(cls, t: float) -> Outcome:
        return cls(StopReason.COMPLETED, t, t)

    @classmethod
    def invalid(cls, why: str) -> Outcome:
        return cls(StopReason.INVALID, math.nan, math.nan, detail=why)

    @classmethod
    def failed(cls, why: str) -> Outcome:
        """An ensemble's run that raised ``why`` or whose worker process died."""
        return cls(StopReason.FAILED, math.nan, math.nan, detail=why)

    @classmethod
    def not_run(cls) -> Outcome:
        """An ensemble's run that Ctrl-C stopped before it started."""
        return cls(StopReason.INTERRUPTED, math.nan, math.nan, detail="not run")

    @property
    def status(self) -> str:
        """One of :data:`STATUSES` (see :attr:`StopReason.status`)."""
        return self.reason.status

    @property
    def diverged(self) -> bool:
        return self.status == "diverged"

    def shifted(self, dt: float, where: str | None = None) -> Outcome:
        """The same outcome with its times moved by ``dt`` (a hold interval's start) and,
        if given, the context ``where``."""
        return dataclasses.replace(self, t=self.t + dt, t_valid=self.t_valid + dt,
                                   where=self.where if where is None else where)

    @property
    def message(self) -> str:
        """The stop in words (the one place where stops are worded)."""
        r = self.reason
        if r is StopReason.COMPLETED:
            text = "completed"
        elif r is StopReason.TIME_LIMIT:
            text = self.detail
        elif r in _EVENTS:
            text = f"stopped by event '{self.event}' at t = {self.t:.6g} s"
        elif r is StopReason.INVALID:
            text = f"invalid: {self.detail}"
        elif r is StopReason.FAILED:
            text = f"failed: {self.detail}"
        elif r is StopReason.INTERRUPTED and self.detail == "not run":
            text = "not run: the ensemble was interrupted (Ctrl-C) before this run started"
        elif r in _STOPPED:
            text = f"stopped: {self._why()}; last valid state at t = {self.t_valid:.6g} s"
        elif self.initial:
            text = f"diverged: the initial state is invalid: {self._why()}"
        else:
            text = (f"diverged: {self._why()}; last valid state at t = {self.t_valid:.6g} s "
                    "(output stops there)")
        return f"{self.where}: {text}" if self.where else text

    def _why(self) -> str:
        r, at = self.reason, f"at t = {self.t:.6g} s"
        if r is StopReason.NONFINITE:
            return f"non-finite state ({', '.join(self.names)}) {at}"
        if r is StopReason.EULER:
            return (f"pitch theta = {math.degrees(self.value):.4g} deg reached the Euler-angle "
                    "singularity of J2 (eq. 4) at +-90 deg with motion out of the vertical "
                    f"plane, {at}")
        if r is StopReason.SPEED:
            return (f"speed V_B = {self.value:.4g} m/s exceeded the divergence bound "
                    f"{self.bound:g} m/s {at}")
        if r is StopReason.RATE:
            return (f"angular rate {self.state} = {self.value:.4g} rad/s exceeded the "
                    f"divergence bound {self.bound:.4g} rad/s {at}")
        if r is StopReason.STEP:
            return f"the step size fell below the spacing of floating-point numbers {at}"
        if r is StopReason.SOLVER:
            return f"solver failed {at}: {self.detail}"
        if r is StopReason.STEP_BUDGET:
            return (f"the step budget of {self.detail} step attempts ran out {at}. A run that "
                    "needs this many steps is usually stiff: try an implicit method "
                    "(--method Radau or BDF; hugsim.Scipy('Radau')), or raise the budget "
                    "(max_steps)")
        if r is StopReason.TIME_BUDGET:
            return (f"the wall-time budget of {self.detail} s ran out {at} (a stiff problem "
                    "is faster with --method Radau or BDF)")
        if r is StopReason.INTERRUPTED:
            return f"interrupted (Ctrl-C) {at}"
        return f"{self.detail} {at}"  # RHS


_RHS_FAILURE = {1: "singular mass matrix M_RB + M_A", 2: "non-finite derivative"}


def rhs_failure(status: int, t: float, t_valid: float) -> Outcome:
    """The outcome of a right-hand-side evaluation that returned ``status``
    (:data:`hugsim.core.rhs.STATUS_SINGULAR` or ``STATUS_NONFINITE``)."""
    return Outcome(StopReason.RHS, t, t_valid, detail=_RHS_FAILURE.get(int(status),
                                                                        _RHS_FAILURE[2]))


def guard_outcome(why: int, index: int, y, t: float, t_valid: float, state_names,
                  guard, *, initial: bool = False) -> Outcome:
    """The outcome of the divergence guard's finding (``why``, ``index`` from
    :func:`hugsim.core.integrate.check_state`) on state ``y`` at time ``t``."""
    y = np.asarray(y, dtype=float)
    names = tuple(state_names)
    common = dict(t=t, t_valid=t_valid, initial=initial)
    if why == K.WHY_NONFINITE:
        bad = tuple(names[i] for i in np.flatnonzero(~np.isfinite(y)))
        return Outcome(StopReason.NONFINITE, names=bad, **common)
    if why == K.WHY_SPEED:
        speed = math.sqrt(sum(y[names.index(k)] ** 2 for k in ("u", "v", "w") if k in names))
        return Outcome(StopReason.SPEED, state="u", value=speed, bound=guard.max_speed_ms,
                       **common)
    if why == K.WHY_RATE:
        return Outcome(StopReason.RATE, state=names[index], value=float(y[index]),
                       bound=guard.max_rate_rads, **common)
    if why == K.WHY_EULER:
        return Outcome(StopReason.EULER, state="theta", value=float(y[index]), **common)
    raise ValueError(f"not a guard finding: {why}")


def kernel_outcome(o, state_names, guard, event_names, solver=None) -> Outcome:
    """The :class:`Outcome` of a compiled integration's record
    (:class:`hugsim.core.records.Outcome`, or one run's row of a batch as a tuple of the
    same fields); ``event_names`` maps "depth"/"surface" to the events' names, and
    ``solver`` gives the budgets a halted run ran out of."""
    status, why, index, n_out = int(o.status), int(o.reason), int(o.index), int(o.n_out)
    t_final, t_event = float(o.t_final), float(o.t_event)
    if status == K.RUN_COMPLETED:
        return Outcome.completed(t_final)
    if status == K.RUN_EVENT:
        what = "depth" if why == K.EVENT_DEPTH else "surface"
        reason = StopReason.DEPTH if what == "depth" else StopReason.SURFACE
        return Outcome(reason, t_event, t_event, event=event_names.get(what, what))
    if status == K.RUN_HALTED:
        reason, detail = {
            K.WHY_STEP_BUDGET: (StopReason.STEP_BUDGET, f"{getattr(solver, 'max_steps', 0):,}"),
            K.WHY_WALL_TIME: (StopReason.TIME_BUDGET, f"{getattr(solver, 'max_wall_s', 0):g}"),
        }.get(why, (StopReason.INTERRUPTED, ""))
        return Outcome(reason, t_final, t_final, detail=detail)
    if why == K.WHY_STEP:
        return Outcome(StopReason.STEP, t_event, t_final)
    if why == K.WHY_RHS:
        return rhs_failure(index, t_event, t_final)
    return guard_outcome(why, index, o.y_bad, t_event, t_final, state_names, guard,
                         initial=n_out == 0)


__all__ = ["REASON_CODES", "STATUSES", "Outcome", "StopReason", "guard_outcome", "kernel_outcome",
           "rhs_failure"]
