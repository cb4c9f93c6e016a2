"""The equations of motion: one right-hand side for the 6-DOF model (paper eq. 13a-13f).

    eta_dot = J(eta) nu                                        (eqs. 2, 4)
    M(Delta_l) nu_dot = -s_C C(nu) nu + tau_D(nu) - s_g g(eta) + tau_C(nu, inputs)

with M = M_RB + M_A (eqs. 6, 11), C = C_RB + C_A in Kirchhoff form, tau_D the damping and
lift terms (eq. 10), g(eta) the restoring vector (eq. 9) with B = rho g V + Delta_B, and
tau_C the actuators (eq. 12). With actuator dynamics on (``layout.P_ACTUATORS``) the
state carries the actuators' positions after the body states, the body feels those
positions, and the commands drive them (``core.actuator_dynamics``). With a free surface
(``layout.P_SURFACE_HEIGHT`` > 0) the buoyancy falls linearly from full to none as the hull
height crosses z = 0 (a wall-sided hull; no wave making, no change of added mass). A vehicle with the angle-of-attack hydrodynamic model
(``core.lift_drag``) adds its lift, drag and moments to tau_D. The moving mass's shift moves
the CG (eq. 14) and its roll angle moves the CG and the inertia (``core.actuators``). s_C = s_g = +1 are Fossen's signs; -1 reproduces the sign
structure printed in eq. 13 (paper notes 1 and 2).

With a constant, irrotational ocean current v_c (NED; ``layout.P_CURRENT_*``), nu is the
velocity relative to the water, nu_r, and the equations above hold unchanged in it, with
eta_dot = J(eta) nu_r + [v_c; 0]: the rigid-body terms satisfy
M_RB nu_dot + C_RB(nu) nu = M_RB nu_r_dot + C_RB(nu_r) nu_r when the current is constant
in NED (Fossen 2012, "How to incorporate wind, waves and ocean currents in the marine craft
equations of motion", IFAC MCMC; checked against the absolute-velocity form in
tests/core/test_current.py), and the hydrodynamic ones depend on nu_r anyway.

M and its inverse are rebuilt only when the moving mass's shift or roll changes
(``layout.WORK_*``).

The longitudinal model (eqs. 13a, 13c, 13e) is this same right-hand side evaluated on the
vertical plane (y = phi = psi = v = p = r = 0) and solved for the surge/heave/pitch block.
That restriction is exact when the vertical plane is invariant (y_G = y_B = 0, I_xy = I_yz
= 0 and no added-mass coupling between the planes), which ``hugsim.model`` checks.
"""

from math import isfinite

from . import layout as L
from .actuator_dynamics import (
    actuator_positions,
    actuator_rates,
    pump_power_limit,
    pump_power_rate_limit,
)
from .actuators import control_forces, moving_mass_cg, moving_mass_inertia
from .damping import damping_forces
from .environment import hull_volume, sea_at_cells
from .hydrostatics import engine_moment, restoring_vector
from .jit import kernel
from .kinematics import attitude_rates, body_components, position_rates
from .lift_drag import lift_drag_forces
from .linalg import invert_into
from .records import Wrench
from .rigid_body import coriolis_forces, fill_mass_matrix
from .schedule import evaluate_schedules


@kernel(inline="always")
def _cached(work, ok, key, inputs):
    """Whether a cache slot holds what was built for this moving-mass shift and roll."""
    return (work[ok] == 1.0 and work[key] == inputs[L.U_MASS_SHIFT]
            and work[key + 1] == inputs[L.U_MASS_ROLL])


@kernel(inline="always")
def _keep(work, ok, key, inputs):
    """Mark a cache slot as built for this moving-mass shift and roll."""
    work[key], work[key + 1] = inputs[L.U_MASS_SHIFT], inputs[L.U_MASS_ROLL]
    work[ok] = 1.0


@kernel(inline="always")
def submerged_fraction(z, prm):
    """Fraction of the displaced volume under water at depth z (1 without a free surface)."""
    h = prm[L.P_SURFACE_HEIGHT]
    if h <= 0.0:
        return 1.0
    return min(max(0.5 + z / h, 0.0), 1.0)


@kernel
def surfacing_depth(prm):
    """Depth z of the centre at which the vehicle reaches the surface: the hull's top
    breaking it (h/2, where submerged_fraction starts to fall) with a free surface of
    height h, the centre crossing z = 0 without one."""
    return 0.5 * max(prm[L.P_SURFACE_HEIGHT], 0.0)


@kernel
def hydrodynamic_forces(u, v, w, p, q, r, prm):
    """Damping and lift (eq. 10), plus the angle-of-attack model when the vehicle has it."""
    d0, d1, d2, d3, d4, d5 = damping_forces(u, v, w, p, q, r, prm)
    if prm[L.P_AOA] != 0.0:
        h0, h1, h2, h3, h4, h5 = lift_drag_forces(u, v, w, p, q, r, prm)
        d0, d1, d2, d3, d4, d5 = d0 + h0, d1 + h1, d2 + h2, d3 + h3, d4 + h4, d5 + h5
    return Wrench(d0, d1, d2, d3, d4, d5)


@kernel(inline="always")
def current_acceleration_forces(eta, nu, sea, buoyancy, g, xg, yg, zg, prm, work):
    """The current at the vehicle into work[WORK_CURRENT:], and the forces of its change
    along the path (the module docstring): -[(m - B/g) a_c; (m r_g - (B/g) r_b) x a_c]
    with a_c = R^T (dv_c/dt + dv_c/dz z_dot), zero for a constant current. ``eta`` =
    (phi, theta, psi), ``nu`` = (u, v, w): the values the caller has loaded, so that the
    compiler shares their sines and cosines with the other terms."""
    cur = L.WORK_CURRENT
    vc, rate, shear = sea.current, sea.rate, sea.shear
    work[cur], work[cur + 1], work[cur + 2] = vc
    if not sea.tabulated:
        return Wrench(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    phi, theta, psi = eta
    _, _, zd = position_rates(phi, theta, psi, nu[0], nu[1], nu[2])
    zd += vc[2]  # the vehicle's vertical speed over ground
    an, ae, ad = (rate[0] + shear[0] * zd, rate[1] + shear[1] * zd, rate[2] + shear[2] * zd)
    # body axes: R^T a (the rows of R^T are the columns of R, eq. 2)
    ax, ay, az = body_components(phi, theta, psi, an, ae, ad)
    m, mw = prm[L.P_MASS], buoyancy / g  # the vehicle's mass and the displaced water's
    excess = m - mw
    mx, my, mz = m * xg - mw * prm[L.P_XB], m * yg - mw * prm[L.P_YB], m * zg - mw * prm[L.P_ZB]
    return Wrench(-excess * ax, -excess * ay, -excess * az,
                  -(my * az - mz * ay), -(mz * ax - mx * az), -(mx * ay - my * ax))


@kernel(inline="always")  # into rhs_in_sea: one call per evaluation
def generalized_forces(x, inputs, prm, sea, work):
    """Assemble M (work[WORK_MASS:]) and the total force tau (work[WORK_TAU:]) at state x
    in the ``sea`` at the vehicle (:func:`hugsim.core.environment.sea_at` at its depth),
    and the current there (work[WORK_CURRENT:])."""
    u, v, w = x[L.X_U], x[L.X_V], x[L.X_W]
    p, q, r = x[L.X_P], x[L.X_Q], x[L.X_R]
    phi, theta = x[L.X_PHI], x[L.X_THETA]
    m = prm[L.P_MASS]
    xg, yg, zg = moving_mass_cg(inputs[L.U_MASS_SHIFT], inputs[L.U_MASS_ROLL], prm)
    mass = work[L.WORK_MASS:L.WORK_MASS + 36]
    if not _cached(work, L.WORK_OK_MASS, L.WORK_KEY_MASS, inputs):
        # M depends on the state only through the moving mass's shift and roll
        inertia = work[L.WORK_INERTIA:L.WORK_INERTIA + 6]
        moving_mass_inertia(inputs[L.U_MASS_SHIFT], inputs[L.U_MASS_ROLL], prm, inertia)
        fill_mass_matrix(m, xg, yg, zg, inertia[0], inertia[1], inertia[2], inertia[3],
                         inertia[4], inertia[5], prm[L.P_ADDED_MASS:L.P_ADDED_MASS + 36],
                         mass)
        _keep(work, L.WORK_OK_MASS, L.WORK_KEY_MASS, inputs)
        work[L.WORK_OK_INV] = work[L.WORK_OK_SUB_INV] = 0.0
    c0, c1, c2, c3, c4, c5 = coriolis_forces(mass, u, v, w, p, q, r)
    d0, d1, d2, d3, d4, d5 = hydrodynamic_forces(u, v, w, p, q, r, prm)
    g = prm[L.P_G]
    weight = m * g
    buoyancy = (sea.density * g * hull_volume(sea.pressure, sea.temperature, prm)
                + inputs[L.U_BUOYANCY]) \
        * submerged_fraction(x[L.X_Z], prm)
    g0, g1, g2, g3, g4, g5 = restoring_vector(phi, theta, weight, buoyancy, xg, yg, zg,
                                              prm[L.P_XB], prm[L.P_YB], prm[L.P_ZB])
    e4, e5 = engine_moment(phi, theta, inputs[L.U_BUOYANCY] * submerged_fraction(
        x[L.X_Z], prm), prm[L.P_ENGINE_ARM])
    t0, t1, t2, t3, t4, t5 = control_forces(u, v, w, inputs, prm)
    a0, a1, a2, a3, a4, a5 = current_acceleration_forces(
        (phi, theta, x[L.X_PSI]), (u, v, w), sea, buoyancy, g, xg, yg, zg, prm, work)
    sc, sg = prm[L.P_CORIOLIS_SIGN], prm[L.P_RESTORING_SIGN]
    tau = L.WORK_TAU
    work[tau + 0] = -sc * c0 + d0 - sg * g0 + t0 + a0
    work[tau + 1] = -sc * c1 + d1 - sg * g1 + t1 + a1
    work[tau + 2] = -sc * c2 + d2 - sg * g2 + t2 + a2
    work[tau + 3] = -sc * c3 + d3 - sg * g3 + t3 + a3
    work[tau + 4] = -sc * c4 + d4 - sg * g4 + t4 + a4 + sg * e4
    work[tau + 5] = -sc * c5 + d5 - sg * g5 + t5 + a5 + sg * e5


@kernel(inline="always")  # into rhs_in_sea: one call per evaluation
def rhs_6dof(x, inputs, prm, sea, work, dx):
    """dx = f(x, inputs) for the 12-state 6-DOF model in the ``sea`` at its depth (time
    enters through the sea and the inputs). Returns False if M is singular."""
    generalized_forces(x, inputs, prm, sea, work)
    if not _cached(work, L.WORK_OK_INV, L.WORK_KEY_INV, inputs):
        if not invert_into(work, L.WORK_MASS, 6, work, L.WORK_INV, work, L.WORK_SCRATCH):
            return False
        _keep(work, L.WORK_OK_INV, L.WORK_KEY_INV, inputs)
    phi, theta, psi = x[L.X_PHI], x[L.X_THETA], x[L.X_PSI]
    u, v, w = x[L.X_U], x[L.X_V], x[L.X_W]
    p, q, r = x[L.X_P], x[L.X_Q], x[L.X_R]
    xd, yd, zd = position_rates(phi, theta, psi, u, v, w)
    dx[L.X_X] = xd + work[L.WORK_CURRENT]
    dx[L.X_Y] = yd + work[L.WORK_CURRENT + 1]
    dx[L.X_Z] = zd + work[L.WORK_CURRENT + 2]
    dx[L.X_PHI], dx[L.X_THETA], dx[L.X_PSI] = attitude_rates(phi, theta, p, q, r)
    for i in range(6):  # nu_dot = M^-1 tau
        acc = 0.0
        for k in range(6):
            acc += work[L.WORK_INV + 6 * i + k] * work[L.WORK_TAU + k]
        dx[L.X_U + i] = acc
    return True


@kernel(inline="always")  # into rhs_in_sea: one call per evaluation
def rhs_longitudinal(x, inputs, prm, sea, work, dx):
    """dx = f(x, inputs) for the longitudinal state (x, z, theta, u, w, q) in the ``sea``
    at its depth.

    The 6-DOF right-hand side restricted to the vertical plane (eqs. 13a, 13c, 13e).
    """
    full = work[L.WORK_STATE:L.WORK_STATE + 12]
    for k in range(12):
        full[k] = 0.0
    for k in range(6):
        full[L.LONG_TO_6DOF[k]] = x[k]
    generalized_forces(full, inputs, prm, sea, work)
    if not _cached(work, L.WORK_OK_SUB_INV, L.WORK_KEY_SUB_INV, inputs):
        for i in range(3):
            di = L.LONG_DOFS[i]
            for j in range(3):
                work[L.WORK_SUB + 3 * i + j] = work[L.WORK_MASS + 6 * di + L.LONG_DOFS[j]]
        if not invert_into(work, L.WORK_SUB, 3, work, L.WORK_SUB_INV, work, L.WORK_SCRATCH):
            return False
        _keep(work, L.WORK_OK_SUB_INV, L.WORK_KEY_SUB_INV, inputs)
    theta, u, w = x[L.XL_THETA], x[L.XL_U], x[L.XL_W]
    xd, _, zd = position_rates(0.0, theta, 0.0, u, 0.0, w)
    dx[L.XL_X] = xd + work[L.WORK_CURRENT]  # the plane's current has no east component (model.py)
    dx[L.XL_Z] = zd + work[L.WORK_CURRENT + 2]
    dx[L.XL_THETA] = x[L.XL_Q]
    for i in range(3):  # (u, w, q)_dot = M_long^-1 tau_long
        acc = 0.0
        for k in range(3):
            acc += work[L.WORK_SUB_INV + 3 * i + k] * work[L.WORK_TAU + L.LONG_DOFS[k]]
        dx[L.XL_U + i] = acc
    return True


KIND_6DOF = 0
KIND_LONGITUDINAL = 1
STATUS_OK = 0
STATUS_SINGULAR = 1
STATUS_NONFINITE = 2


@kernel(inline="always")
def _body_rhs(kind, x, inputs, prm, sea, work, dx):
    # the body kernels read and write only the first 12 (6) slots of x and dx
    if kind == KIND_6DOF:
        return rhs_6dof(x, inputs, prm, sea, work, dx)
    return rhs_longitudinal(x, inputs, prm, sea, work, dx)


@kernel
def rhs_in_sea(kind, x, inputs, prm, sea, pump_limit, work, dx):
    """:func:`model_rhs` once the sea at the vehicle is known: ``sea`` at its depth, and
    the pump's power limit ``pump_limit`` [N/s] (used with actuator dynamics)."""
    felt = inputs
    if prm[L.P_ACTUATORS] != 0.0:
        n_body = L.N_STATES_6DOF if kind == KIND_6DOF else L.N_STATES_LONG
        felt = work[L.WORK_ACT_INPUTS:L.WORK_ACT_INPUTS + L.N_INPUTS]
        actuator_positions(x, n_body, inputs, prm, felt)
        actuator_rates(x, n_body, pump_limit, inputs, prm, dx)
    if not _body_rhs(kind, x, felt, prm, sea, work, dx):  # one copy of each body kernel
        return STATUS_SINGULAR
    for k in range(dx.shape[0]):
        if not isfinite(dx[k]):
            return STATUS_NONFINITE
    return STATUS_OK


@kernel(inline="always")  # where the water array is: one look-up per evaluation
def model_rhs(kind, t, x, inputs, prm, water, work, dx):
    """The model's right-hand side at time t with a status: STATUS_OK, _SINGULAR or
    _NONFINITE. The sea at the vehicle's depth is looked up once (``sea_at_cells``) and
    shared by the forces and, with actuator dynamics, the pump's power limit (taken at
    max(depth, 0), as the energy budget takes it).

    With actuator dynamics, ``inputs`` are the commands and x ends with the actuators.
    """
    depth = x[L.X_Z] if kind == KIND_6DOF else x[L.XL_Z]
    sea = sea_at_cells(t, depth, water, prm, work)
    pump_limit = 0.0
    if prm[L.P_ACTUATORS] != 0.0:  # under water the forces' look-up serves the pump too
        pump_limit = pump_power_limit(sea.density, sea.pressure, prm) if depth >= 0.0 \
            else pump_power_rate_limit(depth, prm, water)  # the water at the surface
    return rhs_in_sea(kind, x, inputs, prm, sea, pump_limit, work, dx)


@kernel(inline="always")  # no call boundary: the schedule record costs nothing
def scheduled_rhs(kind, t, t_hold, x, forcing, prm, work, inputs, dx):
    """Evaluate the input schedules of ``forcing`` (a
    :class:`~hugsim.core.records.Forcing`) at t (into ``inputs``), then the right-hand
    side in its water."""
    evaluate_schedules(t, t_hold, forcing.schedule, inputs)
    return model_rhs(kind, t, x, inputs, prm, forcing.water, work, dx)
