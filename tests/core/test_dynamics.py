"""Whole right-hand side (GliderModel.dynamics / rhs kernels) against analytic results,
invariants and the other model kind, integrated with scipy's solve_ivp directly."""

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp
from scipy.spatial.transform import Rotation

from hugsim.core import layout as L
from hugsim.core.environment import sea_at
from hugsim.core.rhs import (
    KIND_6DOF,
    KIND_LONGITUDINAL,
    STATUS_NONFINITE,
    STATUS_OK,
    STATUS_SINGULAR,
    model_rhs,
    rhs_6dof,
    rhs_longitudinal,
)
from hugsim.core.rigid_body import fill_mass_matrix
from hugsim.environment import UNIFORM
from hugsim.model import GliderModel, pack_parameters
from hugsim.params import Damping, Equations

LONG = list(L.LONG_TO_6DOF)
WATER = UNIFORM.pack()  # the vehicle's own uniform water, no current table
LATERAL = [L.X_Y, L.X_PHI, L.X_PSI, L.X_V, L.X_P, L.X_R]


def inputs(buoyancy=0.0, shift=0.0, elevator=0.0, rudder=0.0, thrust=0.0, stern=0.0,
           bow=0.0):
    u = np.zeros(L.N_INPUTS)
    u[L.U_BUOYANCY], u[L.U_MASS_SHIFT], u[L.U_ELEVATOR] = buoyancy, shift, elevator
    u[L.U_RUDDER], u[L.U_THRUST], u[L.U_STERN], u[L.U_BOW] = rudder, thrust, stern, bow
    return u


def simulate(model, x0, u, t_end, t_eval=None, **kw):
    opts = dict(method="DOP853", rtol=1e-10, atol=1e-12)
    opts.update(kw)
    sol = solve_ivp(lambda t, x: model.dynamics(t, x, u), (0.0, t_end),
                    np.asarray(x0, dtype=float), t_eval=t_eval, **opts)
    assert sol.success, sol.message
    return sol


def x_g(vehicle, shift):
    """Eq. 14 in the neutral-point reading: the moving mass m_mm, part of m, moves the CG
    by (m_mm / m) * shift."""
    rb = vehicle.rigid_body
    return rb.cg_m[0] + vehicle.moving_mass.mass_kg / rb.mass_kg * shift


# --- mass matrix -------------------------------------------------------------------------


@pytest.mark.parametrize("where", ["min", "zero", "max"])
def test_mass_matrix_is_symmetric_positive_definite(hug, where):
    mm = hug.moving_mass
    shift = {"min": mm.stroke_min_m, "zero": 0.0, "max": mm.stroke_max_m}[where]
    m = hug.mass_matrix(shift)
    assert np.array_equal(m, m.T)
    assert np.linalg.eigvalsh(m).min() > 0
    # the compiled kernel assembles the same matrix from the packed parameters
    p = pack_parameters(hug)
    out = np.empty(36)
    fill_mass_matrix(p[L.P_MASS], x_g(hug, shift), p[L.P_YG0], p[L.P_ZG0], p[L.P_IXX],
                     p[L.P_IYY], p[L.P_IZZ], p[L.P_IXY], p[L.P_IXZ], p[L.P_IYZ],
                     p[L.P_ADDED_MASS:L.P_ADDED_MASS + 36], out)
    assert_allclose(out.reshape(6, 6), m, rtol=0, atol=1e-12)
    assert hug.cg_m(shift)[0] == pytest.approx(x_g(hug, shift), abs=1e-15)


# --- rest and initial accelerations ----------------------------------------------------------


@pytest.mark.parametrize("kind", ["6dof", "longitudinal"])
def test_neutral_vehicle_at_rest_stays_at_rest(hug, kind):
    assert hug.weight_N == hug.buoyancy_N  # premise: neutral at buoyancy_change 0
    assert hug.rigid_body.cg_m[2] > hug.hydrostatics.cb_m[2]  # CG below CB
    assert hug.rigid_body.cg_m[0] == hug.hydrostatics.cb_m[0]
    model = GliderModel(hug, kind)
    x0 = np.zeros(model.n_states)
    assert np.all(model.dynamics(0.0, x0, inputs()) == 0.0)
    # anywhere, at any heading: no force depends on position or heading
    if kind == "6dof":
        moved = np.zeros(12)
        moved[[L.X_X, L.X_Y, L.X_Z, L.X_PSI]] = 120.0, -35.0, 80.0, 2.1
        assert np.all(model.dynamics(0.0, moved, inputs()) == 0.0)
    sol = simulate(model, x0, inputs(), 200.0, t_eval=np.linspace(0, 200, 101))
    assert np.abs(sol.y).max() < 1e-9


@pytest.mark.parametrize("theta", [0.0, 0.3])
def test_initial_acceleration_at_rest_is_inverse_mass_times_forces(hug_6dof, hug, theta):
    """At rest there is no Coriolis, damping or fin force: nu_dot = M^-1 (tau_thrust - g)
    with tau and g computed here from the vehicle's numbers."""
    shift, db, thrust = 0.05, -1.0, 0.5
    x = np.zeros(12)
    x[L.X_THETA] = theta
    m = hug.mass_matrix(shift)
    w, b = hug.weight_N, hug.buoyancy_N + db
    rg, rb = hug.cg_m(shift), np.array(hug.hydrostatics.cb_m)
    down = np.array([-np.sin(theta), 0.0, np.cos(theta)])  # R^T e_z at phi = psi = 0
    hydro = np.concatenate([(w - b) * down, np.cross(rg, w * down) - np.cross(rb, b * down)])
    rt = np.array(hug.thruster.position_m)
    ft = np.array([thrust * hug.thruster.max_thrust_N, 0.0, 0.0])
    tau = hydro + np.concatenate([ft, np.cross(rt, ft)])
    dx = hug_6dof.dynamics(0.0, x, inputs(buoyancy=db, shift=shift, elevator=0.2,
                                          thrust=thrust))
    assert_allclose(dx[6:], np.linalg.solve(m, tau), rtol=1e-10, atol=1e-14)
    assert np.all(dx[:6] == 0.0)
    # a heavy vehicle accelerates downwards (+z) at level trim
    if theta == 0.0:
        assert dx[L.X_W] > 0


def test_lateral_cg_offset_rolls_the_vehicle_and_is_refused_by_the_longitudinal_model(hug):
    rb = dataclasses.replace(hug.rigid_body, cg_m=(0.087, 0.01, 0.0113))
    heeled = dataclasses.replace(hug, rigid_body=rb)
    with pytest.raises(ValueError, match=r"y_G"):
        GliderModel(heeled, kind="longitudinal")
    # the reason: a starboard CG offset rolls the vehicle starboard-down (p_dot > 0)
    dx = GliderModel(heeled).dynamics(0.0, np.zeros(12), inputs())
    assert dx[L.X_P] > 0


@pytest.mark.parametrize("kind", [KIND_6DOF, KIND_LONGITUDINAL])
def test_model_rhs_reports_singular_mass_and_non_finite_rates(hug, kind):
    n = 12 if kind == KIND_6DOF else 6
    prm = pack_parameters(hug)
    x = np.full(n, 0.1)
    dx = np.empty(n)
    work = np.zeros(L.N_WORK)
    assert model_rhs(kind, 0.0, x, inputs(thrust=0.5), prm, WATER, work, dx) == STATUS_OK
    expected = np.empty(n)
    kernel = rhs_6dof if kind == KIND_6DOF else rhs_longitudinal
    kernel(x, inputs(thrust=0.5), prm, sea_at(0.0, 0.1, WATER, prm), np.zeros(L.N_WORK),
           expected)
    assert np.array_equal(dx, expected)
    # no mass, no inertia, no added mass: M = 0 cannot be inverted
    empty = prm.copy()
    empty[[L.P_MASS, L.P_IXX, L.P_IYY, L.P_IZZ, L.P_IXZ]] = 0.0
    empty[L.P_ADDED_MASS:L.P_ADDED_MASS + 36] = 0.0
    work = np.zeros(L.N_WORK)
    assert model_rhs(kind, 0.0, x, inputs(), empty, WATER, work, dx) == STATUS_SINGULAR
    x[-2] = np.nan
    work = np.zeros(L.N_WORK)
    assert model_rhs(kind, 0.0, x, inputs(), prm, WATER, work, dx) == STATUS_NONFINITE


# --- hydrostatic pitch equilibrium ---------------------------------------------------------


def pitch_equilibrium(vehicle, shift):
    """tan(theta*) = -(x_G W - x_B B) / (z_G W - z_B B): zero pitch moment of g(eta)."""
    w, b = vehicle.weight_N, vehicle.buoyancy_N
    xb, _, zb = vehicle.hydrostatics.cb_m
    zg = vehicle.rigid_body.cg_m[2]
    return np.arctan(-(x_g(vehicle, shift) * w - xb * b) / (zg * w - zb * b))


@pytest.mark.parametrize("shift", [0.1, -0.1])
def test_pitch_acceleration_vanishes_at_the_hydrostatic_equilibrium(hug, hug_long, hug_6dof,
                                                                    shift):
    th = pitch_equilibrium(hug, shift)
    assert np.sign(th) == -np.sign(shift)  # mass forward: nose down
    u = inputs(shift=shift)
    level = hug_long.dynamics(0.0, np.zeros(6), u)
    at_eq = hug_long.dynamics(0.0, np.array([0.0, 0.0, th, 0.0, 0.0, 0.0]), u)
    assert abs(level[5]) > 1e-3
    assert np.abs(at_eq).max() <= 1e-12 * abs(level[5])
    x6 = np.zeros(12)
    x6[L.X_THETA] = th
    assert np.abs(hug_6dof.dynamics(0.0, x6, u)).max() <= 1e-12 * abs(level[5])


@pytest.mark.parametrize("shift", [0.1, -0.1])
def test_damped_motion_settles_at_the_hydrostatic_equilibrium(hug, shift):
    """From level trim at rest the vehicle pitches to theta*. hug-consistent damps pitch
    only quadratically (M_qq q|q|, M_uq |u| q with u ~ 0), so its oscillation decays like
    1/t; linear damping, which vanishes at rest and so leaves theta* unchanged, is added."""
    coefficients = {**hug.damping.coefficients, "X_u": -10.0, "Z_w": -10.0, "M_q": -20.0}
    damped = dataclasses.replace(hug, damping=Damping(coefficients))
    model = GliderModel(damped, "longitudinal")
    sol = simulate(model, np.zeros(6), inputs(shift=shift), 2000.0, t_eval=[2000.0])
    assert abs(sol.y[2, -1] - pitch_equilibrium(hug, shift)) < 1e-4
    assert np.abs(sol.y[3:, -1]).max() < 1e-8


# --- energy ------------------------------------------------------------------------------


def total_energy(vehicle, states, shift=0.0, buoyancy_change=0.0):
    """E = 1/2 nu^T M nu + U. Gravity pulls +z (down, NED) with W at the CG and buoyancy
    pushes -z with B at the CB; F = -grad U gives U = -W z_CG + B z_CB, with
    z_CG = z + (R r_g)_z and z_CB = z + (R r_b)_z."""
    m = vehicle.mass_matrix(shift)
    w, b = vehicle.weight_N, vehicle.buoyancy_N + buoyancy_change
    rg, rb = vehicle.cg_m(shift), np.array(vehicle.hydrostatics.cb_m)
    out = []
    for x in np.atleast_2d(states.T):
        r = Rotation.from_euler("ZYX", [x[5], x[4], x[3]]).as_matrix()
        nu = x[6:]
        potential = -w * (x[2] + (r @ rg)[2]) + b * (x[2] + (r @ rb)[2])
        out.append(0.5 * nu @ m @ nu + potential)
    return np.array(out)


X0_MOVING = np.array([0.0, 0.0, 0.0, 0.3, -0.4, 0.5, 0.5, 0.2, -0.1, 0.1, 0.05, -0.08])


def test_energy_is_conserved_without_damping(hug):
    undamped = dataclasses.replace(hug, damping=Damping({}))
    model = GliderModel(undamped)
    t = np.linspace(0.0, 100.0, 1001)
    sol = simulate(model, X0_MOVING, inputs(), 100.0, t_eval=t, rtol=1e-11, atol=1e-11)
    assert np.abs(sol.y[L.X_THETA]).max() < np.radians(60.0)
    e = total_energy(undamped, sol.y)
    kinetic0 = 0.5 * X0_MOVING[6:] @ hug.mass_matrix() @ X0_MOVING[6:]
    assert np.abs(e - e[0]).max() <= 1e-6 * max(abs(e[0]), kinetic0)
    # the motion is not trivial: kinetic and potential energy are exchanged
    assert np.ptp(sol.y[L.X_THETA]) > 0.1


def test_energy_decreases_with_damping(hug_6dof, hug):
    t = np.linspace(0.0, 100.0, 1001)
    sol = simulate(hug_6dof, X0_MOVING, inputs(), 100.0, t_eval=t, rtol=1e-11, atol=1e-11)
    assert sol.y[L.X_U].min() > 0  # forward motion throughout (see the astern test)
    e = total_energy(hug, sol.y)
    assert np.diff(e).max() <= 1e-9 * abs(e[0])
    assert e[-1] < e[0] - 0.1 * (0.5 * X0_MOVING[6:] @ hug.mass_matrix() @ X0_MOVING[6:])


def test_energy_decreases_with_damping_when_moving_astern(hug_6dof, hug):
    x0 = np.zeros(12)
    x0[L.X_U], x0[L.X_W] = -0.5, 0.3
    t = np.linspace(0.0, 5.0, 101)
    sol = simulate(hug_6dof, x0, inputs(), 5.0, t_eval=t, rtol=1e-11, atol=1e-11)
    e = total_energy(hug, sol.y)
    assert np.diff(e).max() <= 1e-9 * abs(e[0])


def impulse(vehicle, states):
    """Kirchhoff's impulse of body + fluid in NED: P = R p1, L = R p2 + x_ned x P, with
    [p1; p2] = M nu. With no external force (W = B at one point, no damping) both are
    constant: Newton's laws, which a sign error in C(nu) nu breaks without any energy
    change (nu^T C(nu) nu = 0 for either sign)."""
    m = vehicle.mass_matrix()
    lin, ang = [], []
    for x in states.T:
        r = Rotation.from_euler("ZYX", [x[5], x[4], x[3]]).as_matrix()
        p = m @ x[6:]
        lin.append(r @ p[:3])
        ang.append(r @ p[3:] + np.cross(x[:3], r @ p[:3]))
    return np.array(lin), np.array(ang)


@pytest.mark.parametrize("coriolis", ["fossen", "eq13-printed"])
def test_free_body_conserves_impulse_only_with_fossen_coriolis_signs(hug, coriolis):
    free = dataclasses.replace(
        hug, damping=Damping({}), equations=Equations(coriolis=coriolis),
        hydrostatics=dataclasses.replace(hug.hydrostatics, cb_m=tuple(hug.rigid_body.cg_m)))
    t = np.linspace(0.0, 100.0, 501)
    sol = simulate(GliderModel(free), X0_MOVING, inputs(), 100.0, t_eval=t, rtol=1e-11,
                   atol=1e-11)
    lin, ang = impulse(free, sol.y)
    e = total_energy(free, sol.y)
    scale_lin = np.linalg.norm(lin[0])
    scale_ang = np.linalg.norm(ang[0]) + np.abs(sol.y[:3]).max() * scale_lin
    drift_lin = np.abs(lin - lin[0]).max() / scale_lin
    drift_ang = np.abs(ang - ang[0]).max() / scale_ang
    assert np.abs(e - e[0]).max() <= 1e-8 * abs(e[0])  # either sign does no work
    if coriolis == "fossen":
        assert drift_lin < 1e-8 and drift_ang < 1e-8
    else:
        assert drift_lin > 0.1 and drift_ang > 0.01


# --- 6-DOF restricted to the vertical plane vs the longitudinal model -------------------------


def test_6dof_in_the_vertical_plane_matches_the_longitudinal_model(hug_6dof, hug_long):
    """Same ODE on the invariant vertical plane: the two integrations differ only by their
    error control (DOP853 at 1e-12; max_step keeps the dense output as accurate)."""
    u = inputs(buoyancy=-1.0, shift=0.05, elevator=np.radians(5.0), thrust=0.5)
    xl0 = np.array([0.0, 5.0, 0.1, 0.3, 0.02, 0.01])
    t = np.linspace(0.0, 1000.0, 1001)
    opts = dict(t_eval=t, rtol=1e-12, atol=1e-12, max_step=2.0)
    s6 = simulate(hug_6dof, hug_long.to_6dof_state(xl0), u, 1000.0, **opts)
    sl = simulate(hug_long, xl0, u, 1000.0, **opts)
    assert np.all(s6.y[LATERAL] == 0.0)
    assert np.abs(s6.y[LONG] - sl.y).max() < 1e-9
    # and the glide went somewhere: forward and down
    assert sl.y[0, -1] > 100.0 and sl.y[1, -1] > 50.0


@settings(max_examples=100)
@given(st.floats(-100, 100), st.floats(0, 200), st.floats(-1.3, 1.3), st.floats(-1, 1.5),
       st.floats(-0.5, 0.5), st.floats(-0.5, 0.5), st.floats(-1, 1), st.floats(-0.15, 0.15),
       st.floats(-0.35, 0.35), st.floats(0, 1))
def test_rhs_longitudinal_is_the_vertical_plane_restriction_of_rhs_6dof(
        hug, x, z, theta, u, w, q, db, shift, elevator, thrust):
    prm = pack_parameters(hug)
    xl = np.array([x, z, theta, u, w, q])
    x6 = np.zeros(12)
    x6[LONG] = xl
    ctrl = inputs(buoyancy=db, shift=shift, elevator=elevator, thrust=thrust)
    d6, dl = np.empty(12), np.empty(6)
    sea = sea_at(0.0, z, WATER, prm)
    assert rhs_6dof(x6, ctrl, prm, sea, np.zeros(L.N_WORK), d6)
    assert rhs_longitudinal(xl, ctrl, prm, sea, np.zeros(L.N_WORK), dl)
    assert np.all(d6[LATERAL] == 0.0)
    assert_allclose(d6[LONG], dl, rtol=1e-13, atol=1e-15)


# --- steady surge ---------------------------------------------------------------------------


def test_steady_surge_speed_balances_thrust_and_quadratic_drag(hug, hug_long):
    """X = T_max + X_uu u|u| = 0 at u = sqrt(T_max / |X_uu|) (no linear surge damping)."""
    assert hug.damping.coefficients.get("X_u", 0.0) == 0.0
    u_ss = np.sqrt(hug.thruster.max_thrust_N / abs(hug.damping.coefficients["X_uu"]))
    sol = simulate(hug_long, np.zeros(6), inputs(thrust=1.0), 300.0, t_eval=[300.0])
    assert sol.y[3, -1] == pytest.approx(u_ss, rel=1e-4)
    assert abs(sol.y[2, -1]) < 1e-3 and abs(sol.y[4, -1]) < 1e-4
