"""Restoring forces g(eta) of paper eq. 9 (Fossen 2011, eq. 4.6).

g(eta) is the left-hand-side vector: the force on the vehicle is -g(eta) (paper note 2).
"""

import numpy as np

from .jit import kernel
from .records import Wrench


@kernel
def restoring_vector(phi, theta, weight, buoyancy, xg, yg, zg, xb, yb, zb):
    """g(eta) of eq. 9 for weight W at r_g and buoyancy B at r_b (body frame, NED z down)."""
    cphi, sphi = np.cos(phi), np.sin(phi)
    cth, sth = np.cos(theta), np.sin(theta)
    wb = weight - buoyancy
    mx = xg * weight - xb * buoyancy
    my = yg * weight - yb * buoyancy
    mz = zg * weight - zb * buoyancy
    return Wrench(
        wb * sth,
        -wb * cth * sphi,
        -wb * cth * cphi,
        -my * cth * cphi + mz * cth * sphi,
        mz * sth + mx * cth * cphi,
        -mx * cth * sphi - my * sth,
    )
