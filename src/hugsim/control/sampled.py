"""Sampled closed loop: controllers run every ``sample_s`` seconds and their commands are
held (zero-order hold) while the compiled integrator advances the model, as on a vehicle's
computer. The controllers' state lives in the controller objects, not in the ODE.

Each sample calls the compiled Dormand-Prince integrator once over one hold interval, with
the held commands as constant schedules: no per-step Python, and little per sample.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping

import numpy as np

from ..compiled import _TABLEAU, run_outcome
from ..core import integrate as I
from ..core.layout import N_INPUTS
from ..core.rhs import KIND_6DOF, KIND_LONGITUDINAL
from ..inputs import Inputs
from ..simulate import DivergenceGuard


def simulate_sampled(model, law: Callable[[float, np.ndarray, float], Mapping[str, float]],
                     duration_s: float, x0=None, *, sample_s: float = 0.2,
                     base: Mapping[str, float] | None = None, rtol: float = 1e-6,
                     atol: float = 1e-9, guard: DivergenceGuard | None = None):
    """Run ``model`` under a sampled control law.

    ``law(t, x, dt) -> {input name: command}`` is called at t = 0, sample_s, 2 sample_s, ...
    with the state at that instant; its commands (merged over ``base``, other inputs zero)
    are held for one sample and must lie within the actuator limits (clip them in the law).

    Returns
    -------
    (t, states, inputs, message)
        The sample times, the states at them, the commands held from each of them, and
        ``"completed"`` or the divergence message (the arrays then stop at the last valid
        sample).
    """
    if not (sample_s > 0 and duration_s > 0):
        raise ValueError(f"sample_s = {sample_s} and duration_s = {duration_s} must be > 0")
    guard = guard or DivergenceGuard()
    n = int(round(duration_s / sample_s))
    x = np.zeros(model.n_states) if x0 is None else np.array(x0, dtype=float)
    kind = KIND_6DOF if model.kind == "6dof" else KIND_LONGITUDINAL
    limits = model.input_limits()
    lo = np.array([limits[k][0] for k in model.input_names]) - 1e-12
    hi = np.array([limits[k][1] for k in model.input_names]) + 1e-12
    # one knot per input channel: the held command
    times = np.zeros(N_INPUTS)
    offsets = np.arange(N_INPUTS + 1, dtype=np.int64)
    modes = np.zeros(N_INPUTS, dtype=np.int64)
    span = np.array([0.0, sample_s])
    out = np.empty((2, model.n_states))
    A, B, C, E, P = _TABLEAU
    commands = dict(base or {})
    ts, xs, us = [0.0], [x.copy()], []
    u = np.zeros(N_INPUTS)
    for k in range(n):
        t = k * sample_s
        commands.update(law(t, x, sample_s))
        u = np.zeros(N_INPUTS)
        for name, value in commands.items():
            u[model.input_names.index(name)] = value
        if not model.actuators and (np.any(u < lo) or np.any(u > hi)):
            Inputs(commands).check_limits(model)  # raises, naming the input and its limit
        (status, why, _, n_out, t_final, y_final, t_event, _, _, _,
         y_bad) = I.integrate_dp54(kind, x, span, span, times, u, offsets, modes,
                                   model.params, rtol, atol, 1e300, guard.max_speed_ms,
                                   guard.max_rate_rads, math.nan, False, A, B, C, E, P, out)
        us.append(u.copy())
        if status != I.RUN_COMPLETED:
            _, message = run_outcome(status, why, n_out, t + t_final, t + t_event, y_bad,
                                     model.state_names, guard, {})
            return np.array(ts), np.array(xs), np.array(us[:len(ts)]), message
        x = np.array(y_final, dtype=float)
        ts.append(t + sample_s)
        xs.append(x.copy())
    us.append(u.copy())
    return np.array(ts), np.array(xs), np.array(us), "completed"
