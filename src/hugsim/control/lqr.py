"""LQR state feedback designed on a linearization, for the sampled loop.

u = u_trim - K (x_sel - x_trim_sel), with K from the continuous algebraic Riccati equation
(scipy.linalg.solve_continuous_are) of the selected states and inputs of a
:class:`~hugsim.analysis.LinearModel`, and the commands clipped to the actuator limits.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import UserError


@dataclass
class LQR:
    """Linear-quadratic regulator about an operating point (see :meth:`design`)."""

    K: np.ndarray
    states: tuple[str, ...]
    inputs: tuple[str, ...]
    x_trim: np.ndarray  # the full trim state of the model
    u_trim: np.ndarray  # the full trim input vector
    state_index: tuple[int, ...]
    input_index: tuple[int, ...]
    limits: tuple[tuple[float, float], ...]
    closed_loop_eigenvalues: np.ndarray

    @classmethod
    def design(cls, linear, states: Sequence[str], inputs: Sequence[str],
               max_deviation: Mapping[str, float], max_command: Mapping[str, float]) -> LQR:
        """Bryson's rule: Q_ii = 1 / max_deviation_i^2, R_jj = 1 / max_command_j^2.

        ``linear`` is a :class:`~hugsim.analysis.LinearModel` with its operating point.
        """
        from scipy.linalg import solve_continuous_are

        op = linear.operating_point
        if op is None:
            raise UserError("the linear model has no operating point (linearize an "
                             "OperatingPoint)")
        for name in states:
            if name not in max_deviation:
                raise UserError(f"max_deviation has no entry for state {name!r}")
        for name in inputs:
            if name not in max_command:
                raise UserError(f"max_command has no entry for input {name!r}")
        sub = linear.subsystem(states=list(states), inputs=list(inputs), outputs=[])
        Q = np.diag([1.0 / max_deviation[s] ** 2 for s in states])
        R = np.diag([1.0 / max_command[u] ** 2 for u in inputs])
        P = solve_continuous_are(sub.A, sub.B, Q, R)
        K = np.linalg.solve(R, sub.B.T @ P)
        model = op.model
        lim = model.input_limits()
        return cls(K, tuple(states), tuple(inputs), op.x.copy(), op.u.copy(),
                   tuple(model.state_names.index(s) for s in states),
                   tuple(model.input_names.index(u) for u in inputs),
                   tuple(lim[u] for u in inputs), np.linalg.eigvals(sub.A - sub.B @ K))

    def commands(self, x, setpoint: Mapping[str, float] | None = None) -> dict[str, float]:
        """The clipped commands for state x (model order); ``setpoint`` shifts the
        reference of some selected states (e.g. {"z": 5.0})."""
        ref = self.x_trim[list(self.state_index)].copy()
        for name, value in (setpoint or {}).items():
            ref[self.states.index(name)] = value
        dx = np.asarray(x, dtype=float)[list(self.state_index)] - ref
        u = self.u_trim[list(self.input_index)] - self.K @ dx
        return {name: float(min(max(v, lo), hi))
                for name, v, (lo, hi) in zip(self.inputs, u, self.limits, strict=True)}
