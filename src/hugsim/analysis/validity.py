"""How small is small: a linear model's step responses against the nonlinear model's.

A linearization about a trim holds for deviations small enough that the terms it drops do
not matter. How small that is depends on the vehicle: quadratic damping a|a| has no slope
at a straight trim (a = 0) but grows with the response, and a state that the inputs move
only at second order (the along-track position x when the path tilts) has no linear
response at all. :func:`compare_step` measures the agreement for one step,
:func:`linear_range` searches the largest step of an input (as a fraction of its travel)
for which each state agrees within a tolerance, so that a control design can say where
its linear model is to be trusted.

The linear response is the exact step response of dx' = A dx + B du (a matrix exponential
of the augmented system [[A, B], [0, 0]] over each output interval); the nonlinear one is
the difference of two simulations from the trim, stepped input minus trim input, which
cancels what integration error they share.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

from ..errors import UserError
from ..inputs import Inputs
from ..simulate import simulate
from .linearize import LinearModel, linearize

# Responses below this (SI: m, rad, m/s, rad/s) in both models count as none at all: the
# states of the other plane in a 6-DOF model, which a straight trim's inputs do not move.
NO_RESPONSE = 1e-9
_SIM_OPTIONS = dict(rtol=1e-10, atol=1e-12)


class StepRunStopped(RuntimeError):
    """The nonlinear run after a step diverged (or stopped) before the horizon."""


@dataclass(frozen=True)
class StepComparison:
    """Linear and nonlinear deviations from a trim after a step of one input at t = 0."""

    input_name: str
    step: float
    t: np.ndarray
    linear: np.ndarray
    nonlinear: np.ndarray
    state_names: tuple[str, ...]

    def mismatch(self) -> dict[str, float | None]:
        """max_t |linear - nonlinear| / max_t |nonlinear| of each state; None for a state
        that neither model moves (both below :data:`NO_RESPONSE`)."""
        out: dict[str, float | None] = {}
        for k, name in enumerate(self.state_names):
            lin, nl = self.linear[:, k], self.nonlinear[:, k]
            peak = float(np.max(np.abs(nl)))
            if peak < NO_RESPONSE and float(np.max(np.abs(lin))) < NO_RESPONSE:
                out[name] = None
            else:
                out[name] = float(np.max(np.abs(lin - nl))) / peak if peak else math.inf
        return out


def _check_horizon(t_end_s: float, dt_s: float) -> None:
    if not (math.isfinite(t_end_s) and t_end_s > 0):
        raise UserError(f"t_end_s = {t_end_s!r}: must be a positive number of seconds")
    if not (math.isfinite(dt_s) and 0 < dt_s <= t_end_s):
        raise UserError(f"dt_s = {dt_s!r}: must be positive and at most t_end_s = {t_end_s}")


def _input_index(model, input_name: str) -> int:
    if input_name not in model.input_names:
        raise UserError(f"input {input_name!r} is not one of the model's inputs: "
                         f"{', '.join(model.input_names)}")
    return model.input_names.index(input_name)


class _StepResponses:
    """Linear unit-step response and the trim's own run, computed once per (point, input),
    so that many steps of one input cost two simulations each."""

    def __init__(self, point, input_name: str, t_end_s: float, dt_s: float,
                 linear_model: LinearModel | None):
        _check_horizon(t_end_s, dt_s)
        model = point.model
        self.point, self.k = point, _input_index(model, input_name)
        self.input_name = input_name
        self.t_end_s, self.dt_s = t_end_s, dt_s
        lin = linear_model if linear_model is not None else linearize(point)
        n = model.n_states
        aug = np.zeros((n + 1, n + 1))
        aug[:n, :n], aug[:n, n] = lin.A, lin.B[:, self.k]
        phi = expm(aug * dt_s)
        steady = simulate(model, point.inputs(), t_end_s, point.x, dt_s=dt_s, **_SIM_OPTIONS)
        if steady.status != "completed":
            raise RuntimeError(f"the run at the operating point itself stopped: "
                               f"{steady.message}")
        self.t, self.steady = steady.t, steady.states
        z = np.zeros(n + 1)
        z[n] = 1.0
        self.unit = np.empty((self.t.size, n))
        for i in range(self.t.size):
            self.unit[i] = z[:n]
            z = phi @ z

    def compare(self, step: float) -> StepComparison:
        model, point = self.point.model, self.point
        lo, hi = model.input_limits()[self.input_name]
        u0 = point.u[self.k]
        if not (math.isfinite(step) and step != 0 and lo <= u0 + step <= hi):
            raise UserError(
                f"step {step!r} of {self.input_name}: must be nonzero and keep the input "
                f"within its travel [{lo:g}, {hi:g}] {model.input_units[self.k]} from the "
                f"trim's {u0:g}, i.e. in [{lo - u0:g}, {hi - u0:g}]")
        u = point.u.copy()
        u[self.k] += step
        stepped = simulate(model, Inputs(dict(zip(model.input_names, u, strict=True))),
                           self.t_end_s, point.x, dt_s=self.dt_s, **_SIM_OPTIONS)
        if stepped.status != "completed":
            raise StepRunStopped(f"the run after a step {step:g} of {self.input_name} "
                                 f"stopped: {stepped.message}")
        return StepComparison(self.input_name, float(step), self.t, self.unit * step,
                              stepped.states - self.steady, model.state_names)


def compare_step(point, input_name: str, step: float, *, t_end_s: float = 200.0,
                 dt_s: float = 1.0, linear_model: LinearModel | None = None
                 ) -> StepComparison:
    """Linear against nonlinear response to a step of ``input_name`` (SI units) at t = 0
    about an :class:`~hugsim.analysis.OperatingPoint`, sampled every ``dt_s`` to
    ``t_end_s``. ``linear_model`` defaults to ``linearize(point)``."""
    return _StepResponses(point, input_name, t_end_s, dt_s, linear_model).compare(step)


@dataclass(frozen=True)
class LinearRange:
    """The largest steps of one input for which each state's linear and nonlinear
    responses agree within ``tolerance`` (see :func:`linear_range`)."""

    input_name: str
    input_unit: str
    input_range: float
    tolerance: float
    t_end_s: float
    min_fraction: float
    max_fraction: float
    fractions: dict[str, float | None]

    def step(self, state: str) -> float | None:
        """The largest agreeing step for ``state`` in the input's SI unit."""
        f = self.fractions[state]
        return None if f is None else f * self.input_range

    def overall(self, states: Sequence[str] | None = None) -> float:
        """The largest fraction for which all ``states`` (default: all that respond)
        agree."""
        names = self.fractions if states is None else states
        values = [self.fractions[s] for s in names if self.fractions[s] is not None]
        return min(values) if values else self.max_fraction


def linear_range(point, input_name: str, *, tolerance: float = 0.02,
                 t_end_s: float = 200.0, dt_s: float = 1.0, min_fraction: float = 1e-5,
                 linear_model: LinearModel | None = None) -> LinearRange:
    """Largest step of ``input_name`` about ``point``, as a fraction of the input's travel
    (max - min), for which each state's linear and nonlinear responses agree:
    max_t |y_lin - y_nl| / max_t |y_nl| <= ``tolerance`` over ``t_end_s``.

    Steps are taken both ways (up and down) where the travel allows, and a fraction
    agrees when both do. The fractions are scanned from ``min_fraction`` upwards by
    factors of sqrt(2) up to the travel left from the trim, and the first failure is
    bracketed by bisection (relative width 1 %): the result is the largest fraction below
    which every step tried agreed. A state agreeing at every step up to the travel gets
    ``max_fraction``; one failing already at ``min_fraction`` gets 0; one that neither
    model moves, None. A step after which the nonlinear run diverges fails every state.
    """
    if not (0 < tolerance < 1):
        raise UserError(f"tolerance = {tolerance!r}: must be a fraction in (0, 1), "
                         "e.g. 0.02 for 2 %")
    if not (0 < min_fraction < 1):
        raise UserError(f"min_fraction = {min_fraction!r}: must be in (0, 1)")
    model = point.model
    k = _input_index(model, input_name)
    lo, hi = model.input_limits()[input_name]
    span = hi - lo
    if span <= 0:
        raise UserError(f"input {input_name!r} has no travel on vehicle "
                         f"{model.vehicle.name!r} (limits [{lo:g}, {hi:g}])")
    u0 = point.u[k]
    room = {hi - u0: (hi - u0) / span, lo - u0: (u0 - lo) / span}  # largest step: fraction
    max_fraction = max(room.values())
    responses = _StepResponses(point, input_name, t_end_s, dt_s, linear_model)
    responding: set[str] = set()  # states that moved in some step so far

    def worst(fraction: float) -> dict[str, float | None]:
        out: dict[str, float | None] = {}
        for largest, left in room.items():
            if left > 0 and fraction <= left * (1 + 1e-12):
                step = largest if fraction >= left else math.copysign(fraction * span, largest)
                try:
                    mismatch = responses.compare(step).mismatch()
                except StepRunStopped:  # a step the model does not survive is not small
                    mismatch = {name: math.inf if name in responding else None
                                for name in model.state_names}
                for name, e in mismatch.items():
                    if e is not None:
                        out[name] = max(e, out.get(name) or 0.0)
                    else:
                        out.setdefault(name, None)
        return out

    fractions = [min_fraction * math.sqrt(2) ** i
                 for i in range(int(math.log(max_fraction / min_fraction, math.sqrt(2))) + 1)]
    fractions.append(max_fraction)
    passed: dict[str, float] = {}
    failed: dict[str, float] = {}
    for f in fractions:
        for name, e in worst(f).items():
            if e is None or name in failed:
                continue
            responding.add(name)
            if e <= tolerance:
                passed[name] = f
            else:
                failed[name] = f
        if len(failed) == len(responding) and responding:
            break
    for name, f_bad in failed.items():
        low = passed.get(name)
        if low is None:
            continue  # fails already at the smallest step tried: 0
        while f_bad / low > 1.01:
            mid = math.sqrt(low * f_bad)
            if worst(mid)[name] <= tolerance:
                low = mid
            else:
                f_bad = mid
        passed[name] = low
    result = {name: (passed.get(name, 0.0) if name in responding else None)
              for name in model.state_names}
    return LinearRange(input_name, model.input_units[k], span, tolerance, t_end_s,
                       min_fraction, max_fraction, result)


def linear_ranges(point, **options) -> list[LinearRange]:
    """:func:`linear_range` of every input that has travel on the point's model (the
    longitudinal model's lateral inputs, a finless vehicle's fins have none)."""
    return [linear_range(point, name, **options)
            for name, (lo, hi) in point.model.input_limits().items() if hi > lo]


def format_linear_ranges(ranges: Sequence[LinearRange]) -> str:
    """A table: inputs as rows, states as columns, the agreeing fraction of each input's
    travel in per cent ("-" where the state does not respond, ">=" where it agrees up to
    the travel left from the trim, "<" where it fails at the smallest step tried)."""
    if not ranges:
        return ""
    states = [s for s in ranges[0].fractions
              if any(r.fractions[s] is not None for r in ranges)]
    r0 = ranges[0]
    widths = [max(10, len(s) + 2) for s in states]
    lines = [f"linear range: largest step (% of the input's travel) for which the linear and "
             f"nonlinear responses agree within {100 * r0.tolerance:g} % over "
             f"{r0.t_end_s:g} s (max |y_lin - y_nl| / max |y_nl| per state)",
             f"{'input':<16}{'travel':>12}" + "".join(f"{s:>{w}}"
                                                     for s, w in zip(states, widths, strict=True))]
    for r in ranges:
        travel = (f"{math.degrees(r.input_range):.4g} deg" if r.input_unit == "rad"
                  else f"{r.input_range:.4g} {r.input_unit}".removesuffix(" 1"))
        cells = []
        for s in states:
            f = r.fractions[s]
            if f is None:
                cells.append("-")
            elif f == 0:
                cells.append(f"<{100 * r.min_fraction:.2g}")
            elif f >= r.max_fraction:
                cells.append(f">={100 * f:.3g}")
            else:
                cells.append(f"{100 * f:.2g}")
        lines.append(f"{r.input_name:<16}{travel:>12}"
                     + "".join(f"{c:>{w}}" for c, w in zip(cells, widths, strict=True)))
    return "\n".join(lines)
