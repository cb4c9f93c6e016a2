"""Hydrodynamic damping and lift forces (paper eq. 10, Table 4, and the terms of eq. 13).

Each coefficient is a Fossen-style derivative, and the force on the vehicle is the
coefficient times its term (so dissipative coefficients are negative):

- linear:     X_u u, Y_v v, Z_w w, K_p p, M_q q, N_r r
- quadratic:  X_uu u|u|, Y_vv v|v|, Z_ww w|w|, K_pp p|p|, M_ww w|w|, M_qq q|q|,
              Z_qq q|q|, Y_rr r|r|, N_vv v|v|, N_rr r|r|
- lift:       Y_uv |u| v, Z_uw |u| w, M_uw |u| w, N_uv |u| v   (Table 4's "-360 uw"; |u|
              keeps a lift that opposes cross-flow dissipative when the vehicle drifts
              backwards, and equals u w in forward flight)
- |u|-scaled: Z_uq |u| q, M_uq |u| q, Y_ur |u| r, N_ur |u| r, K_up |u| p
              (eq. 13 multiplies its "Z_q|q|", "M_q|q|", "K_p|p|" ... by |u| times the rate)
"""


from . import layout as L
from .jit import kernel
from .records import Wrench


@kernel
def damping_forces(u, v, w, p, q, r, prm):
    """Damping and lift forces and moments [X, Y, Z, K, M, N] on the vehicle."""
    au, av, aw = abs(u), abs(v), abs(w)
    ap, aq, ar = abs(p), abs(q), abs(r)
    x = prm[L.D_X_U] * u + prm[L.D_X_UU] * u * au
    y = (prm[L.D_Y_V] * v + prm[L.D_Y_VV] * v * av + prm[L.D_Y_RR] * r * ar
         + prm[L.D_Y_UV] * au * v + prm[L.D_Y_UR] * au * r)
    z = (prm[L.D_Z_W] * w + prm[L.D_Z_WW] * w * aw + prm[L.D_Z_QQ] * q * aq
         + prm[L.D_Z_UW] * au * w + prm[L.D_Z_UQ] * au * q)
    k = prm[L.D_K_P] * p + prm[L.D_K_PP] * p * ap + prm[L.D_K_UP] * au * p
    m = (prm[L.D_M_Q] * q + prm[L.D_M_WW] * w * aw + prm[L.D_M_QQ] * q * aq
         + prm[L.D_M_UW] * au * w + prm[L.D_M_UQ] * au * q)
    n = (prm[L.D_N_R] * r + prm[L.D_N_VV] * v * av + prm[L.D_N_RR] * r * ar
         + prm[L.D_N_UV] * au * v + prm[L.D_N_UR] * au * r)
    return Wrench(x, y, z, k, m, n)
