"""Lift, drag and moment in angle-of-attack form (Leonard and Graver 2001; Graver 2005).

    alpha = atan2(w, u),  beta = asin(v / V),  V^2 = u^2 + v^2 + w^2
    D = (K_D0 + K_D alpha^2) V^2    along -velocity
    L = (K_L0 + K_L alpha) V^2      normal to the velocity in the body x-z plane
    SF = K_beta beta V^2            along body y
    K = K_MR beta V^2,  M = (K_M0 + K_M alpha) V^2,  N = K_MY beta V^2

In the body frame (Graver 2005, the current-to-body rotation), with the lift along
(sin alpha, 0, -cos alpha): X = -D u/V + L sin alpha, Y = -D v/V + SF,
Z = -D w/V - L cos alpha. Rotational damping is not part of this form; it comes from the
vehicle's [damping] table (e.g. M_q). In the vertical plane (v = 0) this is exactly
X = -D cos alpha + L sin alpha, Z = -D sin alpha - L cos alpha.
"""

from math import asin, atan2, cos, sin, sqrt

from . import layout as L
from .jit import kernel
from .records import Wrench


@kernel
def lift_drag_forces(u, v, w, prm):
    """[X, Y, Z, K, M, N] of the angle-of-attack model (zero at rest)."""
    v2 = u * u + v * v + w * w
    if v2 == 0.0:
        return Wrench(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    speed = sqrt(v2)
    alpha = atan2(w, u)
    beta = asin(max(-1.0, min(1.0, v / speed)))
    drag = (prm[L.P_KD0] + prm[L.P_KD] * alpha * alpha) * v2
    lift = (prm[L.P_KL0] + prm[L.P_KL] * alpha) * v2
    x = -drag * u / speed + lift * sin(alpha)
    y = -drag * v / speed + prm[L.P_KBETA] * beta * v2
    z = -drag * w / speed - lift * cos(alpha)
    k = prm[L.P_KMR] * beta * v2
    m = (prm[L.P_KM0] + prm[L.P_KM] * alpha) * v2
    n = prm[L.P_KMY] * beta * v2
    return Wrench(x, y, z, k, m, n)
