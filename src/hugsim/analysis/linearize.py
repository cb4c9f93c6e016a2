"""Linearization: A, B, C, D about an operating point by central differences.

Central differences D(h) with h_j = eps^(1/3) max(1, |z_j|) are combined as
(8 D(h) - 6 D(2h) + D(4h)) / 3, which cancels both the O(h^2) error of a smooth function
and the O(h) error at a kink of the quadratic damping terms a|a| (whose central difference
at a = 0 is h instead of 0: a steady trim sits exactly there in w and q). The same
combination from steps 2h, 4h, 8h, plus a rounding bound 4 eps |f| / h, gives the error
estimate ``LinearModel.step_error`` (an upper bound: for a smooth function the coarser
combination errs 16 times more).
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import UserError
from ..model import GliderModel
from ..outputs import result_file

_EPS_CBRT = np.finfo(float).eps ** (1 / 3)
#: The file types :meth:`LinearModel.save` writes, and the kind of file it is.
MATRIX_SUFFIXES = (".npz", ".json", ".mat")
LINEAR_MODEL_FILE = "linear model file"

# Outputs beyond the states: name -> (unit, function of (model, x) -> value)
def _state(model, x, name):
    return x[model.state_names.index(name)] if name in model.state_names else 0.0


EXTRA_OUTPUTS: dict[str, tuple[str, Callable]] = {
    "depth": ("m", lambda m, x: _state(m, x, "z")),
    "speed": ("m/s", lambda m, x: math.sqrt(_state(m, x, "u") ** 2 + _state(m, x, "v") ** 2
                                            + _state(m, x, "w") ** 2)),
    "angle_of_attack": ("rad", lambda m, x: math.atan2(_state(m, x, "w"), _state(m, x, "u"))),
}


def _jacobian(fun, z0: np.ndarray, h: np.ndarray) -> np.ndarray:
    cols = []
    for j in range(z0.size):
        dz = np.zeros_like(z0)
        dz[j] = h[j]
        cols.append((fun(z0 + dz) - fun(z0 - dz)) / (2 * h[j]))
    return np.column_stack(cols) if cols else np.zeros((fun(z0).size, 0))


def linearize_function(f: Callable, x0, u0, *, step: float | None = None):
    """Jacobians of f(x, u) about (x0, u0) by extrapolated central differences.

    Returns ``(A, B, error)``: A = df/dx, B = df/du and an error estimate (the largest
    difference against the same extrapolation from steps twice as large).
    """
    x0, u0 = np.asarray(x0, dtype=float), np.asarray(u0, dtype=float)
    rel = _EPS_CBRT if step is None else step
    z0 = np.concatenate([x0, u0])
    nx = x0.size

    def fz(z):
        return np.asarray(f(z[:nx], z[nx:]), dtype=float)

    h = rel * np.maximum(1.0, np.abs(z0))
    d1, d2, d4, d8 = (_jacobian(fz, z0, k * h) for k in (1, 2, 4, 8))
    jac = (8 * d1 - 6 * d2 + d4) / 3
    jac_coarse = (8 * d2 - 6 * d4 + d8) / 3
    if not jac.size:
        return jac[:, :nx], jac[:, nx:], 0.0
    # truncation (the coarser extrapolation's difference) plus a rounding bound: each
    # central difference errs by ~eps |f| / h, the combination amplifies it (8 + 3 + 1/4)/3
    f0 = fz(z0)
    rounding = 4 * np.finfo(float).eps * float(np.max(np.abs(f0), initial=0.0)) / float(np.min(h))
    error = float(np.max(np.abs(jac - jac_coarse))) + rounding
    return jac[:, :nx], jac[:, nx:], error


@dataclass(frozen=True)
class LinearModel:
    """dx = A dx + B du, dy = C dx + D du about an operating point (deviations, SI)."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    state_names: tuple[str, ...]
    input_names: tuple[str, ...]
    output_names: tuple[str, ...]
    state_units: tuple[str, ...]
    input_units: tuple[str, ...]
    output_units: tuple[str, ...]
    step_error: float = 0.0
    operating_point: object = field(default=None, compare=False)

    def eigenvalues(self) -> np.ndarray:
        return np.linalg.eigvals(self.A)

    def modes(self):
        """Modal table (see :func:`hugsim.analysis.modes`)."""
        from .modes import modes
        return modes(self)

    def stability(self) -> str:
        from .modes import stability_verdict
        return stability_verdict(self.modes())

    def subsystem(self, states: Sequence[str] | None = None,
                  inputs: Sequence[str] | None = None,
                  outputs: Sequence[str] | None = None) -> LinearModel:
        """The model restricted to some states, inputs and outputs (by name)."""
        si = [self.state_names.index(s) for s in (self.state_names if states is None else states)]
        ui = [self.input_names.index(s) for s in (self.input_names if inputs is None else inputs)]
        oi = [self.output_names.index(s)
              for s in (self.output_names if outputs is None else outputs)]
        return LinearModel(
            self.A[np.ix_(si, si)], self.B[np.ix_(si, ui)], self.C[np.ix_(oi, si)],
            self.D[np.ix_(oi, ui)], tuple(self.state_names[i] for i in si),
            tuple(self.input_names[i] for i in ui), tuple(self.output_names[i] for i in oi),
            tuple(self.state_units[i] for i in si), tuple(self.input_units[i] for i in ui),
            tuple(self.output_units[i] for i in oi), self.step_error, self.operating_point)

    def to_scipy(self):
        """``scipy.signal.StateSpace(A, B, C, D)``."""
        from scipy.signal import StateSpace
        return StateSpace(self.A, self.B, self.C, self.D)

    def to_statespace(self):
        """A python-control ``StateSpace`` with named states, inputs and outputs."""
        control = _control()
        return control.ss(self.A, self.B, self.C, self.D, states=list(self.state_names),
                          inputs=list(self.input_names), outputs=list(self.output_names))

    def to_dict(self) -> dict:
        return {
            "A": self.A.tolist(), "B": self.B.tolist(), "C": self.C.tolist(),
            "D": self.D.tolist(), "state_names": list(self.state_names),
            "input_names": list(self.input_names), "output_names": list(self.output_names),
            "state_units": list(self.state_units), "input_units": list(self.input_units),
            "output_units": list(self.output_units), "step_error": self.step_error,
            "operating_point": (self.operating_point.summary()
                                if self.operating_point is not None else None),
        }

    def save(self, path: str | Path, *, force: bool = False) -> Path:
        """Write the matrices and names as .npz, .json or MATLAB .mat (by the suffix).

        An existing file is replaced only if hugsim wrote it as a linear model and nobody
        changed it since, or with ``force``; the file appears whole or not at all
        (:func:`hugsim.outputs.result_file`).
        """
        path = Path(path)
        if path.suffix not in MATRIX_SUFFIXES:
            raise UserError(f"{path}: unknown matrix file type {path.suffix!r} (use "
                            f"{', '.join(MATRIX_SUFFIXES)})")
        data = self.to_dict()
        with result_file(path, kind=LINEAR_MODEL_FILE, force=force) as staged:
            if path.suffix == ".json":
                staged.write_text(json.dumps(data, indent=2) + "\n")
            elif path.suffix == ".npz":
                np.savez(staged, **{k: np.asarray(v) for k, v in data.items()
                                    if k != "operating_point"},
                         operating_point=json.dumps(data["operating_point"]))
            else:
                from scipy.io import savemat
                mat = {k: (np.asarray(v, dtype=object) if k.endswith(("names", "units"))
                           else v) for k, v in data.items() if k != "operating_point"}
                mat["operating_point"] = json.dumps(data["operating_point"])
                savemat(staged, mat)
        return path


def _control():
    try:
        import control
    except ImportError as exc:
        raise ImportError("python-control is needed for this: pip install 'hugsim[control]' "
                          "(or pip install control)") from exc
    return control


def linearize(point, *, u=None, outputs: Sequence[str] | None = None,
              step: float | None = None) -> LinearModel:
    """Linearize a model about an operating point.

    Parameters
    ----------
    point
        An :class:`~hugsim.analysis.OperatingPoint`, or a
        :class:`~hugsim.model.GliderModel` with ``x`` given as ``point=(model, x)``
        and ``u``.
    u
        Inputs when ``point`` is a ``(model, x)`` pair.
    outputs
        Output names: any state, or ``depth``, ``speed``, ``angle_of_attack``; default
        every state.
    step
        Relative finite-difference step (default eps^(1/3)).
    """
    if isinstance(point, tuple):
        model, x0 = point
        u0, op = np.asarray(u, dtype=float), None
    else:
        model, x0, u0, op = point.model, point.x, point.u, point
    if not isinstance(model, GliderModel):
        raise TypeError("linearize needs an OperatingPoint or a (GliderModel, x) pair")
    x0 = np.asarray(x0, dtype=float)
    A, B, err = linearize_function(lambda x, uu: model.dynamics(0.0, x, uu), x0, u0,
                                   step=step)
    outputs = tuple(outputs or model.state_names)
    units = []
    for name in outputs:
        if name in model.state_names:
            units.append(model.state_units[model.state_names.index(name)])
        elif name in EXTRA_OUTPUTS:
            units.append(EXTRA_OUTPUTS[name][0])
        else:
            raise UserError(f"unknown output {name!r} (states, or {', '.join(EXTRA_OUTPUTS)})")

    extra = [n for n in outputs if n not in model.state_names]

    def g(x, uu):
        return np.array([EXTRA_OUTPUTS[n][1](model, x) for n in extra])

    C = np.zeros((len(outputs), model.n_states))
    D = np.zeros((len(outputs), model.n_inputs))
    err_out = 0.0
    for i, name in enumerate(outputs):  # states are outputs exactly
        if name in model.state_names:
            C[i, model.state_names.index(name)] = 1.0
    if extra:
        C_extra, D_extra, err_out = linearize_function(g, x0, u0, step=step)
        rows = [outputs.index(n) for n in extra]
        C[rows], D[rows] = C_extra, D_extra
    return LinearModel(A, B, C, D, model.state_names, model.input_names, outputs,
                       model.state_units, model.input_units, tuple(units),
                       max(err, err_out), op)


def to_nlsys(model: GliderModel, *, name: str | None = None):
    """The full nonlinear model as a python-control ``NonlinearIOSystem`` (all states out)."""
    control = _control()

    def update(t, x, u, params):
        return model.dynamics(t, x, u)

    def output(t, x, u, params):
        return x

    return control.nlsys(update, output, states=list(model.state_names),
                         inputs=list(model.input_names), outputs=list(model.state_names),
                         name=name or f"{model.vehicle.name}-{model.kind}")
