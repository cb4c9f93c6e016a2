"""Restoring forces g(eta) of paper eq. 9 (Fossen 2011, eq. 4.6).

g(eta) is the left-hand-side vector: the force on the vehicle is -g(eta) (paper note 2).
"""

import numpy as np

from .jit import kernel
from .records import Wrench


@kernel(inline="always")  # into the right-hand side: the sines and cosines shared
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


@kernel(inline="always")  # into the right-hand side: the sines and cosines shared
def engine_moment(phi, theta, delta_b, arm):
    """Pitch and yaw moments [N m] of the buoyancy change delta_b [N, up] applied at the
    bladder, ``arm`` forward of the CB on body x, rather than at the CB (which the
    restoring vector puts it at): r x R^T (0, 0, -delta_b) with r = (arm, 0, 0) gives
    (0, arm delta_b cos(theta) cos(phi), -arm delta_b cos(theta) sin(phi)) (Fossen 2011,
    eq. 4.6, for a force at a point other than the CB)."""
    m = arm * delta_b * np.cos(theta)
    return m * np.cos(phi), -m * np.sin(phi)
