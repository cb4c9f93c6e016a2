"""simulate(): integrate a GliderModel under scheduled or callable inputs.

Two paths share one compiled right-hand side. The compiled path (:mod:`hugsim.compiled`,
the default for schedule inputs) runs the whole integration in numba. The scipy path drives
scipy's ODE solvers (``scipy.integrate.RK45`` and the other methods of ``solve_ivp``) one
step at a time; it takes callable inputs and any events. Both restart at every schedule
breakpoint (so no step straddles a jump in a command), sample the dense output on a
uniform grid, locate events, and stop with status ``"diverged"`` when the state becomes
non-finite, the mass matrix singular, a speed or rate exceeds the divergence guard, or the
solver fails: they never return such numbers as a result.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from .core.layout import N_INPUTS
from .core.rhs import (
    STATUS_NONFINITE,
    STATUS_OK,
    model_rhs,
    scheduled_rhs,
)
from .inputs import InputLimitError, Inputs
from .model import ACTUATED_INPUT_NAMES, GliderModel
from .results import SimResult

# scipy.integrate's solvers, imported when the scipy path runs (importing scipy.integrate
# costs about 0.4 s, which the compiled path does not need)
METHODS = ("RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA")


def _solver_class(name: str):
    import scipy.integrate
    return getattr(scipy.integrate, name)
InputFunction = Callable[[float, np.ndarray], np.ndarray]


@dataclass(frozen=True)
class DivergenceGuard:
    """Bounds beyond which a run is declared diverged (a glider never gets near them)."""

    max_speed_ms: float = 10.0
    max_rate_rads: float = 2 * math.pi

    def __post_init__(self):
        for name in ("max_speed_ms", "max_rate_rads"):
            value = getattr(self, name)
            if not value > 0:
                raise ValueError(f"{name} = {value!r} must be > 0")


@dataclass
class _Failure(Exception):
    t: float
    reason: str


def _builtin_event(name: str, direction: float, spec: tuple) -> Callable:
    """A terminal event that simulate() and simulate_many() bind to the model
    (:func:`bind_event`); unbound it only says so."""
    def event(t, x):
        raise TypeError("depth_reached() and surfaced() describe events for simulate() and "
                        "simulate_many(), which bind them to the model; to use one "
                        "elsewhere, bind it: hugsim.simulate.bind_event(event, model)")
    event.terminal, event.direction, event.__name__, event.hugsim_event = (
        True, direction, name, spec)
    return event


def depth_reached(depth_m: float) -> Callable:
    """Terminal event: the depth z [m, positive down] reaches ``depth_m`` going down."""
    return _builtin_event(f"depth {depth_m:.10g} m reached", 1.0, ("depth", depth_m))


def surfaced() -> Callable:
    """Terminal event: the vehicle reaches the surface from below. Without a free surface
    that is its centre rising through z = 0; with one (``free_surface=True``), the top
    of the hull breaking the surface, z = diameter / 2, where the buoyancy starts to
    fall (so that a buoyant vehicle, which floats with its centre below z = 0, fires it)."""
    return _builtin_event("surfaced", -1.0, ("surface", None))


def bind_event(event: Callable, model: GliderModel) -> Callable:
    """``event`` as a function g(t, x) of ``model``'s state (a root g = 0 is the event):
    the built-in events read the model's depth and surface level; any other callable is
    returned as it is."""
    spec = getattr(event, "hugsim_event", None)
    if spec is None:
        return event
    iz = model.state_names.index("z")
    level = float(spec[1]) if spec[0] == "depth" else model.surfacing_depth_m

    def bound(t, x):
        return x[iz] - level
    bound.terminal, bound.direction, bound.__name__ = (event.terminal, event.direction,
                                                       event.__name__)
    bound.hugsim_event = spec
    return bound


def simulate(
    model: GliderModel,
    inputs: Inputs | InputFunction | None = None,
    duration_s: float = 100.0,
    x0: Sequence[float] | None = None,
    *,
    dt_s: float = 0.1,
    events: Sequence[Callable] = (),
    method: str = "RK45",
    rtol: float = 1e-6,
    atol: float = 1e-9,
    max_step: float = math.inf,
    guard: DivergenceGuard = DivergenceGuard(),
    scenario=None,
    backend: str = "auto",
) -> SimResult:
    """Integrate ``model`` from ``x0`` for ``duration_s`` seconds.

    Parameters
    ----------
    model
        The vehicle as a :class:`~hugsim.model.GliderModel` (6-DOF or longitudinal).
    inputs
        :class:`~hugsim.inputs.Inputs` (schedules; checked against the actuator limits
        before the run), or a callable ``u(t, x) -> array`` of the model's inputs in SI
        units (checked at every call), or None for all inputs zero.
    duration_s
        Length of the run [s].
    x0
        Initial state in the model's state order (SI, radians); default at rest at the
        origin.
    dt_s
        Spacing of the uniform output grid [s].
    events
        Callables ``g(t, x)`` as for ``scipy.integrate.solve_ivp``; optional attributes
        ``terminal`` (default True) and ``direction``. See :func:`depth_reached`,
        :func:`surfaced`.
    method, rtol, atol, max_step
        Any ``solve_ivp`` method and its tolerances; or ``"RK4"``, classical fixed-step
        Runge-Kutta 4 with step ``max_step`` (compiled backend only; rtol, atol unused).
    guard
        Divergence bounds on the speed V_B and the angular rates.
    scenario
        The :class:`~hugsim.scenario.Scenario` this run comes from, kept in the result.
    backend
        ``"scipy"``: scipy's solver stepping the compiled right-hand side (any method,
        any events and inputs). ``"compiled"``: the whole integration in compiled code
        (Dormand-Prince 5(4), the same steps as scipy's RK45, or RK4; needs
        :class:`Inputs` schedules, method ``"RK45"`` or ``"RK4"`` and only
        :func:`depth_reached` / :func:`surfaced` events). ``"auto"`` (default): compiled
        where allowed, else scipy.

    Returns
    -------
    SimResult
        With ``status`` ``"completed"``, ``"event"`` (a terminal event stopped it) or
        ``"diverged"`` (see ``message``); output up to the stop.
    """
    if method not in METHODS and method != "RK4":
        raise ValueError(f"method = {method!r} is not one of {', '.join(METHODS)}, RK4")
    if method == "RK4" and not math.isfinite(max_step):
        raise ValueError("method = 'RK4' is fixed-step: give its step as max_step [s]")
    for name, value in (("duration_s", duration_s), ("dt_s", dt_s), ("rtol", rtol),
                        ("atol", atol), ("max_step", max_step)):
        if not value > 0:
            raise ValueError(f"{name} = {value!r} must be > 0")
    n = model.n_states
    y0 = np.zeros(n) if x0 is None else np.array(x0, dtype=float)
    if y0.shape != (n,) or not np.all(np.isfinite(y0)):
        raise ValueError(f"x0 must be {n} finite numbers ({', '.join(model.state_names)}), "
                         f"got {x0!r}")
    check_actuator_state(model, y0)
    inputs = Inputs() if inputs is None else inputs
    t_end = float(duration_s)
    grid = np.arange(0.0, t_end + 0.5 * dt_s, dt_s)
    grid = grid[grid <= t_end * (1 + 1e-12)]
    cuts = schedule_cuts(inputs, t_end)
    if backend not in ("scipy", "compiled", "auto"):
        raise ValueError(f"backend = {backend!r} is not one of scipy, compiled, auto")
    compilable = (isinstance(inputs, Inputs) and method in ("RK45", "RK4")
                  and all(hasattr(ev, "hugsim_event") for ev in events)
                  and sum(ev.hugsim_event[0] == "depth" for ev in events) <= 1)
    if backend == "compiled" and not compilable:
        raise ValueError("backend = 'compiled' needs Inputs schedules (not a callable), method "
                         "'RK45' or 'RK4' and only the events depth_reached (at most one) "
                         "and surfaced")
    if method == "RK4" and backend == "scipy":
        raise ValueError("method = 'RK4' exists only on the compiled backend")
    if backend == "compiled" or (backend == "auto" and compilable):
        from .compiled import simulate_compiled
        return simulate_compiled(model, inputs, y0, cuts, grid, events, rtol, atol,
                                 max_step, guard, scenario, method=method)
    fun, hold, input_history = _rhs(model, inputs)

    loop = _Loop(fun, hold, y0, grid, [bind_event(ev, model) for ev in events],
                 _solver_class(method),
                 dict(rtol=rtol, atol=atol, max_step=max_step), guard, model.state_names)
    for a, b in zip(cuts[:-1], cuts[1:], strict=True):
        if not loop.run_segment(a, b):
            break
    k = loop.n_out
    t_out = grid[:k]
    x_out = loop.x_out[:k]
    u_out = input_history(t_out, x_out)
    return SimResult(
        t=t_out, states=x_out, inputs=u_out, model=model, status=loop.status,
        message=loop.message, t_final=loop.t, x_final=loop.y.copy(),
        event_times=loop.event_times,
        solver=dict(method=method, backend="scipy", rtol=rtol, atol=atol, max_step=max_step,
                    nfev=loop.nfev, njev=loop.njev, nlu=loop.nlu, n_steps=loop.n_steps,
                    n_segments=len(cuts) - 1),
        scenario=scenario,
    )


def check_actuator_state(model: GliderModel, x) -> None:
    """Refuse a start with an actuator beyond its travel (actuator dynamics only)."""
    if not model.actuators:
        return
    limits = model.input_limits()
    for k, name in enumerate(ACTUATED_INPUT_NAMES):
        lo, hi = limits[name]
        value = x[model.n_body_states + k]
        if not lo - 1e-12 <= value <= hi + 1e-12:
            raise ValueError(f"x0: {name}_actual = {value:.6g} is outside the actuator's "
                             f"travel [{lo:.6g}, {hi:.6g}] (SI units, radians)")


def schedule_cuts(inputs, duration_s: float) -> np.ndarray:
    """Where the integration restarts: 0, every schedule knot inside the run, the end."""
    t_end = float(duration_s)
    knots = inputs.breakpoints() if isinstance(inputs, Inputs) else []
    return np.array([0.0] + [b for b in knots if 0.0 < b < t_end] + [t_end])


def _rhs(model: GliderModel, inputs):
    """The solver's f(t, x), the hold-time cell, and the recorder of the inputs."""
    kind = model.kernel_kind
    prm, work = model.params, np.zeros_like(model.work)
    ubuf = np.zeros(N_INPUTS)
    hold = np.zeros(1)
    n = model.n_states

    def fail(status, t):
        what = "non-finite derivative" if status == STATUS_NONFINITE else \
            "singular mass matrix M_RB + M_A"
        raise _Failure(t, f"{what} at t = {t:.6g} s")

    if isinstance(inputs, Inputs):
        inputs.check_limits(model)
        times, values, offsets, modes = inputs.pack()

        def fun(t, x):
            dx = np.empty(n)
            status = scheduled_rhs(kind, t, hold[0], x, times, values, offsets, modes,
                                   prm, work, ubuf, dx)
            if status != STATUS_OK:
                fail(status, t)
            return dx

        def history(t, x):
            return inputs.evaluate(t)
        return fun, hold, history

    if not callable(inputs):
        raise TypeError(f"inputs must be hugsim.Inputs or a callable u(t, x), got {inputs!r}")
    limits = model.input_limits()
    lo = np.array([limits[k][0] for k in model.input_names]) - 1e-12
    hi = np.array([limits[k][1] for k in model.input_names]) + 1e-12

    def command(t, x):
        u = np.asarray(inputs(t, x), dtype=float)
        if u.shape != (N_INPUTS,) or not np.all(np.isfinite(u)):
            raise ValueError(f"the input function must return {N_INPUTS} finite numbers "
                             f"({', '.join(model.input_names)}), got {u!r} at t = {t:g} s")
        bad = np.flatnonzero((u < lo) | (u > hi)) if not model.actuators else ()
        if len(bad):
            name = model.input_names[bad[0]]
            raise InputLimitError(f"input function: {name} = {u[bad[0]]:.6g} at t = {t:g} s "
                                  f"is outside the limits {limits[name]}")
        return u

    def fun(t, x):
        dx = np.empty(n)
        status = model_rhs(kind, x, command(t, x), prm, work, dx)
        if status != STATUS_OK:
            fail(status, t)
        return dx

    def history(t, x):
        rows = [command(ti, xi) for ti, xi in zip(t, x, strict=True)]
        return np.array(rows).reshape(len(t), N_INPUTS)
    return fun, hold, history


class GuardCheck:
    """The divergence guard for a model's state layout (indices looked up once)."""

    def __init__(self, names, guard: DivergenceGuard):
        self.names, self.guard = tuple(names), guard
        index = {n: i for i, n in enumerate(self.names)}
        self.speed = [index[k] for k in ("u", "v", "w") if k in index]
        self.rates = [(k, index[k]) for k in ("p", "q", "r") if k in index]
        # J2 (eq. 4) is singular at theta = +-90 deg; only motion out of the vertical
        # plane makes it bite (phi_dot, psi_dot ~ 1/cos theta), and only in the 6-DOF model.
        self.euler = ((index["theta"], [index[k] for k in ("phi", "p", "r")])
                      if "phi" in index else None)

    def __call__(self, t: float, y) -> str:
        """Why the guard rejects state y at time t ("" if it does not)."""
        if not np.all(np.isfinite(y)):
            bad = [self.names[i] for i in np.flatnonzero(~np.isfinite(y))]
            return f"non-finite state ({', '.join(bad)}) at t = {t:.6g} s"
        if self.euler is not None:
            i_theta, lateral = self.euler
            if abs(math.cos(y[i_theta])) < 1e-3 and any(y[i] != 0.0 for i in lateral):
                return (f"pitch theta = {math.degrees(y[i_theta]):.4g} deg reached the "
                        "Euler-angle singularity of J2 (eq. 4) at +-90 deg with motion out "
                        f"of the vertical plane, at t = {t:.6g} s")
        speed = math.sqrt(sum(y[i] ** 2 for i in self.speed))
        if speed > self.guard.max_speed_ms:
            return (f"speed V_B = {speed:.4g} m/s exceeded the divergence bound "
                    f"{self.guard.max_speed_ms:g} m/s at t = {t:.6g} s")
        for k, i in self.rates:
            if abs(y[i]) > self.guard.max_rate_rads:
                return (f"angular rate {k} = {y[i]:.4g} rad/s exceeded the divergence bound "
                        f"{self.guard.max_rate_rads:.4g} rad/s at t = {t:.6g} s")
        return ""


def guard_message(names, guard: DivergenceGuard, t: float, y) -> str:
    """Why the divergence guard rejects state y at time t ("" if it does not)."""
    return GuardCheck(names, guard)(t, y)


class _Loop:
    """Step-by-step integration with grid sampling, events and divergence checks."""

    def __init__(self, fun, hold, y0, grid, events, solver_cls, options, guard, names):
        self.fun, self.hold, self.grid = fun, hold, grid
        self.events, self.solver_cls, self.options, self.guard = events, solver_cls, options, guard
        self.names = names
        self.check = GuardCheck(names, guard)
        self.x_out = np.full((grid.size, y0.size), np.nan)
        self.n_out = 0
        self.t, self.y = 0.0, y0.copy()
        self.status, self.message = "completed", "completed"
        self.event_times: dict[str, list[float]] = {}
        self.nfev = self.njev = self.nlu = self.n_steps = 0
        problem = self._check(0.0, self.y)
        if problem:
            self.status = "diverged"
            self.message = f"diverged: the initial state is invalid: {problem}"
        else:
            self._sample_until(0.0, lambda t: self.y)
        self._g_old = [float(ev(0.0, self.y)) for ev in events]

    def run_segment(self, a: float, b: float) -> bool:
        """Integrate over [a, b]; False when the run has stopped."""
        if self.status != "completed":
            return False
        self.hold[0] = 0.5 * (a + b)
        try:
            solver = self.solver_cls(self.fun, a, self.y, b, **self.options)
        except _Failure as exc:
            return self._diverge(exc.reason)
        try:
            while solver.status == "running":
                msg = solver.step()
                self.n_steps += 1
                if solver.status == "failed":
                    return self._diverge(f"solver failed at t = {solver.t:.6g} s: {msg}")
                problem = self._check(solver.t, solver.y)
                if problem:
                    return self._diverge(problem)
                dense = solver.dense_output()
                t_stop = self._events(solver.t_old, solver.t, solver.y, dense)
                if t_stop is not None:
                    self._sample_until(t_stop, dense)
                    self.t, self.y = t_stop, np.asarray(dense(t_stop), dtype=float)
                    return False
                self._sample_until(solver.t, dense)
                self.t, self.y = solver.t, solver.y.copy()
        except _Failure as exc:
            return self._diverge(exc.reason)
        finally:
            self.nfev += int(solver.nfev)
            self.njev += int(getattr(solver, "njev", 0) or 0)
            self.nlu += int(getattr(solver, "nlu", 0) or 0)
        return True

    def _check(self, t, y) -> str:
        return self.check(t, y)

    def _diverge(self, reason: str) -> bool:
        self.status = "diverged"
        self.message = (f"diverged: {reason}; last valid state at t = {self.t:.6g} s "
                        "(output stops there)")
        return False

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
                          getattr(ev, "terminal", True)))
        found.sort()
        for t_root, name, terminal in found:  # in time order, up to the first terminal one
            self.event_times.setdefault(name, []).append(t_root)
            if terminal:
                self.status = "event"
                self.message = f"stopped by event '{name}' at t = {t_root:.6g} s"
                return t_root
        return None
