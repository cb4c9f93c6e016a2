"""Kinematics: body-to-NED rotation J1 (paper eq. 2) and Euler-rate transform J2 (eq. 4).

Fossen (2011), *Handbook of Marine Craft Hydrodynamics and Motion Control*, eqs. 2.18
and 2.28 (zyx convention). The paper labels its eq. 4 "J1"; it is the Euler-rate
transform, here ``euler_rate_matrix`` (paper note 17).
"""

import numpy as np

from . import layout as L
from .jit import allocating_kernel, kernel


@allocating_kernel
def rotation_matrix(phi, theta, psi):
    """J1(eta_2) of eq. 2: body-fixed linear velocity to NED position rates."""
    cphi, sphi = np.cos(phi), np.sin(phi)
    cth, sth = np.cos(theta), np.sin(theta)
    cpsi, spsi = np.cos(psi), np.sin(psi)
    out = np.empty((3, 3))
    out[0, 0] = cpsi * cth
    out[0, 1] = -spsi * cphi + cpsi * sth * sphi
    out[0, 2] = spsi * sphi + cpsi * cphi * sth
    out[1, 0] = spsi * cth
    out[1, 1] = cpsi * cphi + sphi * sth * spsi
    out[1, 2] = -cpsi * sphi + sth * spsi * cphi
    out[2, 0] = -sth
    out[2, 1] = cth * sphi
    out[2, 2] = cth * cphi
    return out


@allocating_kernel
def euler_rate_matrix(phi, theta):
    """J2(eta_2) of eq. 4: body angular velocity [p, q, r] to Euler-angle rates.

    Singular at theta = +-90 deg (cos theta = 0).
    """
    cphi, sphi = np.cos(phi), np.sin(phi)
    cth, tth = np.cos(theta), np.tan(theta)
    out = np.empty((3, 3))
    out[0, 0] = 1.0
    out[0, 1] = sphi * tth
    out[0, 2] = cphi * tth
    out[1, 0] = 0.0
    out[1, 1] = cphi
    out[1, 2] = -sphi
    out[2, 0] = 0.0
    out[2, 1] = sphi / cth
    out[2, 2] = cphi / cth
    return out


@kernel(inline="always")  # into the right-hand side: the sines and cosines shared
def position_rates(phi, theta, psi, u, v, w):
    """[x_dot, y_dot, z_dot] = J1(eta_2) [u, v, w] (eq. 2), without building the matrix."""
    cphi, sphi = np.cos(phi), np.sin(phi)
    cth, sth = np.cos(theta), np.sin(theta)
    cpsi, spsi = np.cos(psi), np.sin(psi)
    xd = cpsi * cth * u + (-spsi * cphi + cpsi * sth * sphi) * v + (spsi * sphi + cpsi * cphi * sth) * w
    yd = spsi * cth * u + (cpsi * cphi + sphi * sth * spsi) * v + (-cpsi * sphi + sth * spsi * cphi) * w
    zd = -sth * u + cth * sphi * v + cth * cphi * w
    return xd, yd, zd


@kernel(inline="always")  # into the right-hand side: the sines and cosines shared
def body_components(phi, theta, psi, n, e, d):
    """The body-axis components J1(eta_2)^T [n, e, d] of a NED vector, without the matrix."""
    cphi, sphi = np.cos(phi), np.sin(phi)
    cth, sth = np.cos(theta), np.sin(theta)
    cpsi, spsi = np.cos(psi), np.sin(psi)
    bx = cpsi * cth * n + spsi * cth * e - sth * d
    by = (-spsi * cphi + cpsi * sth * sphi) * n + (cpsi * cphi + sphi * sth * spsi) * e + cth * sphi * d
    bz = (spsi * sphi + cpsi * cphi * sth) * n + (-cpsi * sphi + sth * spsi * cphi) * e + cth * cphi * d
    return bx, by, bz


@kernel(inline="always")  # into the right-hand side: the sines and cosines shared
def attitude_rates(phi, theta, p, q, r):
    """[phi_dot, theta_dot, psi_dot] = J2(eta_2) [p, q, r] (eq. 4), without the matrix."""
    cphi, sphi = np.cos(phi), np.sin(phi)
    cth = np.cos(theta)
    sq_cr = sphi * q + cphi * r
    phid = p + sq_cr * np.sin(theta) / cth
    thetad = cphi * q - sphi * r
    psid = sq_cr / cth
    return phid, thetad, psid


@allocating_kernel
def ned_velocities(states):
    """NED velocities [x_dot, y_dot, z_dot] for each row of a (n, 12) 6-DOF state array."""
    n = states.shape[0]
    out = np.empty((n, 3))
    for i in range(n):
        s = states[i]
        out[i, 0], out[i, 1], out[i, 2] = position_rates(s[L.X_PHI], s[L.X_THETA], s[L.X_PSI],
                                                         s[L.X_U], s[L.X_V], s[L.X_W])
    return out
