"""Steady vertical-plane flight, sample by sample, from the one right-hand side.

A glider in steady flight (nu_dot = 0, q = 0, wings level) has zero total generalized
force in surge, heave and pitch: tau_X = tau_Z = tau_M = 0 with tau from
:func:`hugsim.core.rhs.generalized_forces` (rigid-body and added-mass Coriolis terms, the
Munk moment among them, hydrodynamics, restoring forces and the buoyancy engine's moment).
Two reductions of it, solved by Newton's method with a finite-difference Jacobian for each
sample of a flight:

* :func:`steady_glide`: the pitch theta is given (measured): (u, w) from tau_X = tau_Z = 0,
  the flight model of Merckelbach et al. (2019, gliderflight's steady state) written with
  hugsim's forces;
* :func:`steady_attitude`: the commands alone: (theta, u, w) from all three, the static
  moment balance that predicts pitch from the battery position and the pumped volume.

Each sample is flown in its own water: ``samples[i]`` = (depth z [m], in-situ density
[kg/m^3], temperature [deg C], sea pressure [Pa]) is written into the one level of the
packed ``water`` (:func:`hugsim.core.environment.pack_water` with one level), so the buoyancy is
the measured density's and the hull volume the measured pressure's and temperature's.
Each sample starts from the solution of the one before (a flight changes slowly) or from
the guess given; a sample that does not converge gets NaN.
"""

import numpy as np

from . import layout as L
from .environment import W_HEADER, sea_at
from .jit import allocating_kernel, kernel
from .rhs import generalized_forces

# Newton iterations and tolerances: a residual below TOLERANCE_N [N, N m] is converged
MAX_ITERATIONS = 60
TOLERANCE_N = 1e-10
_STEP = 1e-7  # finite-difference step of the Jacobian [m/s, rad]
_MAX_MOVE = 0.2  # largest Newton step per iteration [m/s, rad], against overshoot

# the residual components: surge, heave, pitch
_AXES = (0, 2, 4)


@kernel
def _residual(z, theta, u, w, inputs, prm, water, work, x, out):
    """tau_X, tau_Z, tau_M into out[0:3] for the vertical-plane state (z, theta, u, w)."""
    x[L.X_Z], x[L.X_THETA], x[L.X_U], x[L.X_W] = z, theta, u, w
    generalized_forces(x, inputs, prm, sea_at(0.0, x[L.X_Z], water, prm), work)
    for k in range(3):
        out[k] = work[L.WORK_TAU + _AXES[k]]


@kernel
def set_water_level(sample, water):
    """The one level of the packed ``water`` (one level, no current table) at the
    sample's (z, density, temperature, pressure)."""
    for k in range(4):  # depth, density, temperature, pressure: one slot each
        water[W_HEADER + k] = sample[k]


@kernel
def _solve(n, z, guess, inputs, prm, water, work, scratch):
    """Newton's method on the first n of (u, w, theta) for the residual's first n
    components, theta fixed at guess[2] when n = 2. Writes the solution into guess and
    returns True when converged."""
    x, r, rp, jac = scratch[0:12], scratch[12:15], scratch[15:18], scratch[18:27]
    for k in range(12):
        x[k] = 0.0
    for _ in range(MAX_ITERATIONS):
        _residual(z, guess[2], guess[0], guess[1], inputs, prm, water, work, x, r)
        big = 0.0
        for k in range(n):
            big = max(big, abs(r[k]))
        if big < TOLERANCE_N:
            return True
        for j in range(n):
            saved = guess[j]
            guess[j] = saved + _STEP
            _residual(z, guess[2], guess[0], guess[1], inputs, prm, water, work, x, rp)
            guess[j] = saved
            for k in range(n):
                jac[3 * k + j] = (rp[k] - r[k]) / _STEP
        # solve jac d = -r (2x2 or 3x3) by Cramer's rule
        if n == 2:
            det = jac[0] * jac[4] - jac[1] * jac[3]
            if det == 0.0 or not np.isfinite(det):
                return False
            d0 = (-r[0] * jac[4] + r[1] * jac[1]) / det
            d1 = (-r[1] * jac[0] + r[0] * jac[3]) / det
            d2 = 0.0
        else:
            a, b, c = jac[0], jac[1], jac[2]
            d, e, f = jac[3], jac[4], jac[5]
            g, h, i = jac[6], jac[7], jac[8]
            det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
            if det == 0.0 or not np.isfinite(det):
                return False
            r0, r1, r2 = -r[0], -r[1], -r[2]
            d0 = (r0 * (e * i - f * h) - b * (r1 * i - f * r2) + c * (r1 * h - e * r2)) / det
            d1 = (a * (r1 * i - f * r2) - r0 * (d * i - f * g) + c * (d * r2 - r1 * g)) / det
            d2 = (a * (e * r2 - r1 * h) - b * (d * r2 - r1 * g) + r0 * (d * h - e * g)) / det
        scale = max(abs(d0), abs(d1), abs(d2)) / _MAX_MOVE
        if scale > 1.0:
            d0, d1, d2 = d0 / scale, d1 / scale, d2 / scale
        guess[0] += d0
        guess[1] += d1
        guess[2] += d2
    return False


@allocating_kernel
def steady_glide(samples, theta, inputs, prm, water, work, out):
    """(u, w) [m/s] of steady flight in each sample's water (``samples[i]``, see the
    module) at pitch theta[i] [rad] under inputs[i] (the model's input vector), into
    out[i, 0:2]; out[i, 2] is 1 where Newton converged (else 0, and NaN in out[i, 0:2]).
    out[0, 0:2] on entry is the first guess; each later sample starts from the one before."""
    scratch = np.zeros(27)
    guess = np.array([out[0, 0], out[0, 1], 0.0])
    for i in range(samples.shape[0]):
        guess[2] = theta[i]
        set_water_level(samples[i], water)
        ok = _solve(2, samples[i, 0], guess, inputs[i], prm, water, work, scratch)
        out[i, 0] = guess[0] if ok else np.nan
        out[i, 1] = guess[1] if ok else np.nan
        out[i, 2] = 1.0 if ok else 0.0
        if not ok:
            guess[0], guess[1] = out[0, 0], out[0, 1]


@allocating_kernel
def steady_attitude(samples, inputs, prm, water, work, out):
    """(u, w, theta) of steady flight under each sample's inputs in its water
    (``samples[i]``), into out[i, 0:3] (NaN where Newton did not converge). out[i, 0:3] on
    entry is the guess of sample i (the caller chooses the branch: diving or climbing)."""
    scratch = np.zeros(27)
    guess = np.zeros(3)
    for i in range(samples.shape[0]):
        for k in range(3):
            guess[k] = out[i, k]
        set_water_level(samples[i], water)
        ok = _solve(3, samples[i, 0], guess, inputs[i], prm, water, work, scratch)
        for k in range(3):
            out[i, k] = guess[k] if ok else np.nan
