"""Rigid-body and added-mass inertia: M_RB (paper eq. 6) and M_A (eq. 11).

Fossen (2011) eq. 3.44 for M_RB about the body origin CO with the CG at r_g and the
inertia tensor I_o about CO (products with Fossen's sign, I_xy = int x y dm).
"""


from .jit import kernel
from .records import Wrench


@kernel
def fill_mass_matrix(m, xg, yg, zg, ixx, iyy, izz, ixy, ixz, iyz, added_mass, out):
    """Write M = M_RB + M_A (6x6, row-major) into ``out``.

    ``added_mass`` is M_A row-major, already in Fossen's sign (M_A = -[X_udot ...]).
    The rows of M_RB are the acceleration terms of eq. 6a-6f.
    """
    for k in range(36):
        out[k] = added_mass[k]
    mxg, myg, mzg = m * xg, m * yg, m * zg
    out[0] += m
    out[4] += mzg
    out[5] -= myg
    out[7] += m
    out[9] -= mzg
    out[11] += mxg
    out[14] += m
    out[15] += myg
    out[16] -= mxg
    out[19] -= mzg
    out[20] += myg
    out[21] += ixx
    out[22] -= ixy
    out[23] -= ixz
    out[24] += mzg
    out[26] -= mxg
    out[27] -= ixy
    out[28] += iyy
    out[29] -= iyz
    out[30] -= myg
    out[31] += mxg
    out[33] -= ixz
    out[34] -= iyz
    out[35] += izz


@kernel
def coriolis_forces(mass, u, v, w, p, q, r):
    """C(nu) nu for a symmetric mass matrix, in Kirchhoff's form.

    With the momenta [p1; p2] = M nu, C(nu) nu = [omega x p1; v x p1 + omega x p2]
    (Fossen 2011, Thm. 3.2 and eqs. 3.46, 6.43). Applied to M_RB it gives the Coriolis
    and centripetal terms of eq. 6; applied to M_A it gives C_A, including the Munk
    moment. Because the expression is linear in M, one call on M_RB + M_A gives both.
    nu^T C(nu) nu = 0 for every nu: it does no work.
    """
    p1x = _row_dot(mass, 0, u, v, w, p, q, r)
    p1y = _row_dot(mass, 1, u, v, w, p, q, r)
    p1z = _row_dot(mass, 2, u, v, w, p, q, r)
    p2x = _row_dot(mass, 3, u, v, w, p, q, r)
    p2y = _row_dot(mass, 4, u, v, w, p, q, r)
    p2z = _row_dot(mass, 5, u, v, w, p, q, r)
    cx = q * p1z - r * p1y
    cy = r * p1x - p * p1z
    cz = p * p1y - q * p1x
    ck = v * p1z - w * p1y + q * p2z - r * p2y
    cm = w * p1x - u * p1z + r * p2x - p * p2z
    cn = u * p1y - v * p1x + p * p2y - q * p2x
    return Wrench(cx, cy, cz, ck, cm, cn)


@kernel(inline="always")
def _row_dot(mass, i, u, v, w, p, q, r):
    k = 6 * i
    return (mass[k] * u + mass[k + 1] * v + mass[k + 2] * w
            + mass[k + 3] * p + mass[k + 4] * q + mass[k + 5] * r)
