"""Vertical-plane flight with the pitch imposed: the dynamic flight model of Merckelbach
et al. (2019, gliderflight's dynamic model) written with hugsim's right-hand side.

The pitch theta(t) (and its rate q and acceleration q_dot) is the measured one; the
surge and heave velocities (u, w) and the depth z follow from the surge and heave rows of
M nu_dot = tau (:func:`hugsim.core.rhs.generalized_forces`, with its added masses,
Coriolis and Munk terms, hydrodynamics, restoring forces and engine), the pitch row
replaced by the constraint:

    M_uu u_dot + M_uw w_dot = tau_X - M_uq q_dot
    M_wu u_dot + M_ww w_dot = tau_Z - M_wq q_dot
    z_dot = -u sin(theta) + w cos(theta)

integrated by the classical RK4 between the samples (``substeps`` per interval), every
forcing (theta, q, q_dot, the inputs and the sample's water) linear in time between them.
"""

import numpy as np

from . import layout as L
from .environment import sea_at
from .jit import allocating_kernel, kernel
from .rhs import generalized_forces
from .steady import set_water_level

# the 6-DOF indices of surge, heave and pitch
_U, _W, _Q = 0, 2, 4


@kernel
def _blend(a, b, f, out):
    for k in range(out.size):
        out[k] = a[k] + f * (b[k] - a[k])


@kernel
def _rates(z, u, w, theta, q, qdot, inputs, prm, water, work, x):
    """(z_dot, u_dot, w_dot) of the pitch-imposed model at one instant."""
    for k in range(12):
        x[k] = 0.0
    x[L.X_Z], x[L.X_THETA], x[L.X_U], x[L.X_W], x[L.X_Q] = z, theta, u, w, q
    generalized_forces(x, inputs, prm, sea_at(0.0, x[L.X_Z], water, prm), work)
    m = L.WORK_MASS
    a, b = work[m + 6 * _U + _U], work[m + 6 * _U + _W]
    c, d = work[m + 6 * _W + _U], work[m + 6 * _W + _W]
    fx = work[L.WORK_TAU + _U] - work[m + 6 * _U + _Q] * qdot
    fz = work[L.WORK_TAU + _W] - work[m + 6 * _W + _Q] * qdot
    det = a * d - b * c
    return (-u * np.sin(theta) + w * np.cos(theta), (fx * d - b * fz) / det,
            (a * fz - c * fx) / det)


@allocating_kernel
def slaved_glide(t, samples, pitch, inputs, prm, water, work, state, substeps, out):
    """Integrate the pitch-imposed model over the samples' times t [s].

    ``samples[i]`` is the water of sample i (z, density, temperature, pressure: see
    :mod:`hugsim.core.steady`; its z is not used, the model's own depth is), ``pitch[i]``
    (theta, q, q_dot) [rad, rad/s, rad/s^2], ``inputs[i]`` the input vector; ``state`` =
    (z, u, w) at t[0] on entry. Writes (z, u, w, z_dot) at each t[i] into out[i]; returns
    False if the state stopped being finite (out is NaN from there)."""
    x = np.zeros(12)
    here, there = np.zeros(samples.shape[1]), np.zeros(inputs.shape[1])
    p, k = np.zeros(3), np.zeros((4, 3))
    z, u, w = state[0], state[1], state[2]
    n = t.size
    for i in range(n):
        if i > 0:
            h = (t[i] - t[i - 1]) / substeps
            for s in range(substeps):
                for stage in range(4):
                    f = (s + (0.0, 0.5, 0.5, 1.0)[stage]) / substeps
                    _blend(samples[i - 1], samples[i], f, here)
                    _blend(inputs[i - 1], inputs[i], f, there)
                    _blend(pitch[i - 1], pitch[i], f, p)
                    set_water_level(here, water)
                    c = (0.0, 0.5, 0.5, 1.0)[stage] * h
                    zz = z + c * (k[stage - 1, 0] if stage > 0 else 0.0)
                    uu = u + c * (k[stage - 1, 1] if stage > 0 else 0.0)
                    ww = w + c * (k[stage - 1, 2] if stage > 0 else 0.0)
                    k[stage, 0], k[stage, 1], k[stage, 2] = _rates(
                        zz, uu, ww, p[0], p[1], p[2], there, prm, water, work, x)
                z += h * (k[0, 0] + 2 * k[1, 0] + 2 * k[2, 0] + k[3, 0]) / 6
                u += h * (k[0, 1] + 2 * k[1, 1] + 2 * k[2, 1] + k[3, 1]) / 6
                w += h * (k[0, 2] + 2 * k[1, 2] + 2 * k[2, 2] + k[3, 2]) / 6
        set_water_level(samples[i], water)
        zdot, _, _ = _rates(z, u, w, pitch[i, 0], pitch[i, 1], pitch[i, 2], inputs[i], prm,
                            water, work, x)
        out[i, 0], out[i, 1], out[i, 2], out[i, 3] = z, u, w, zdot
        if not (np.isfinite(z) and np.isfinite(u) and np.isfinite(w)):
            for j in range(i, n):
                for c in range(4):
                    out[j, c] = np.nan
            return False
    return True
