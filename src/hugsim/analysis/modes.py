"""Modes of a linear model: eigenvalues, natural frequency, damping, time constant, the
states that take part (participation factors), and a stability verdict."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

_DOF = {"x": "north position", "y": "east position", "z": "depth", "psi": "heading",
        "u": "surge", "v": "sway", "w": "heave", "p": "roll", "phi": "roll", "q": "pitch",
        "theta": "pitch", "r": "yaw"}
# States no force depends on: their zero eigenvalues are neutral by symmetry.
NEUTRAL_STATES = ("x", "y", "z", "psi")


@dataclass(frozen=True)
class Mode:
    """One eigenvalue (or complex pair) of A."""

    eigenvalue: complex
    natural_frequency_rads: float
    damping_ratio: float
    time_constant_s: float
    period_s: float
    participation: dict
    label: str
    neutral: bool

    @property
    def stable(self) -> bool:
        return self.eigenvalue.real < 0 or self.neutral


def modes(linear, *, zero_tol: float = 1e-9) -> list[Mode]:
    """Modal table of a :class:`~hugsim.analysis.LinearModel`, one row per real eigenvalue
    or complex pair, slowest first. Participation factors |w_ki v_ik| (left and right
    eigenvectors, normalised per mode) are unit-free, so states of any unit compare."""
    A = linear.A
    lam, right = np.linalg.eig(A)
    left = np.linalg.inv(right).T
    scale = max(1.0, float(np.max(np.abs(A))))
    out, seen = [], set()
    for k in np.argsort(np.abs(lam)):
        if k in seen:
            continue
        ev = complex(lam[k])
        if ev.imag != 0:
            pair = int(np.argmin(np.abs(lam - ev.conjugate()) + (np.arange(lam.size) == k)))
            seen.add(pair)
        seen.add(k)
        part = np.abs(left[:, k] * right[:, k])
        part = part / part.sum() if part.sum() > 0 else part
        names = linear.state_names
        # Rounded, then in state order: an oscillation's two states share its participation
        # (0.5 each, to rounding), and their order must not depend on the platform's LAPACK.
        order = sorted(range(part.size), key=lambda i: (-round(float(part[i]), 4), i))
        ranked = [names[i] for i in order if part[i] >= 0.15 * part.max()][:3]
        wn = abs(ev)
        neutral = wn <= zero_tol * scale and all(s in NEUTRAL_STATES for s in ranked)
        zeta = -ev.real / wn if wn > 0 else 0.0
        tau = -1.0 / ev.real if ev.real != 0 else math.inf
        period = 2 * math.pi / abs(ev.imag) if ev.imag != 0 else math.inf
        out.append(Mode(ev if ev.imag >= 0 else ev.conjugate(), wn, zeta, tau, period,
                        {names[i]: float(part[i]) for i in order},
                        _label(ranked, ev, neutral), neutral))
    return out


def _dof(state: str) -> str:
    if state.endswith("_actual"):  # an actuator's position (actuator dynamics)
        return state.removesuffix("_actual").replace("_", " ") + " actuator"
    return _DOF.get(state, state)


def _label(states, ev, neutral) -> str:
    dofs = list(dict.fromkeys(_dof(s) for s in states))
    what = "-".join(dofs)
    if neutral:
        kind = "neutral (no force depends on it)"
    elif ev.imag != 0:
        kind = "oscillation"
    elif ev.real < 0:
        kind = "subsidence"
    elif ev.real > 0:
        kind = "divergence"
    else:
        kind = "neutral"
    return f"{what} {kind} ({', '.join(states)})"


def stability_verdict(table: list[Mode], *, zero_tol: float = 1e-6) -> str:
    """'stable', 'marginally stable (...)' or 'unstable (...)' from a modal table.

    A real part within ``zero_tol`` (1/s) of zero is marginal: central differences of
    terms like u|u| at u = 0 leave eigenvalues of order 1e-7 where the true one is 0.
    """
    unstable = [m for m in table if m.eigenvalue.real > zero_tol and not m.neutral]
    marginal = [m for m in table if abs(m.eigenvalue.real) <= zero_tol and not m.neutral]
    neutral = [m for m in table if m.neutral]
    note = (f"; {len(neutral)} neutral mode(s) of position/heading, on which no force "
            "depends" if neutral else "")
    if unstable:
        return "unstable: " + "; ".join(f"{m.label} at {m.eigenvalue:.4g}" for m in unstable)
    if marginal:
        return "marginally stable: " + "; ".join(m.label for m in marginal) + note
    return "stable" + note


def format_modes(table: list[Mode]) -> str:
    """The modal table as aligned text."""
    rows = [("eigenvalue [1/s]", "wn [rad/s]", "zeta", "tau [s]", "period [s]", "mode")]
    for m in table:
        ev = m.eigenvalue
        evs = f"{ev.real:+.5f}" + (f" +-{abs(ev.imag):.5f}j" if ev.imag else "")
        rows.append((evs, f"{m.natural_frequency_rads:.5f}", f"{m.damping_ratio:.4f}",
                     "inf" if math.isinf(m.time_constant_s) else f"{m.time_constant_s:.4g}",
                     "-" if math.isinf(m.period_s) else f"{m.period_s:.4g}", m.label))
    widths = [max(len(r[i]) for r in rows) for i in range(5)]
    return "\n".join("  ".join(c.rjust(w) for c, w in zip(r[:5], widths, strict=True))
                     + "  " + r[5] for r in rows)
