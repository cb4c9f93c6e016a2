"""Currents over depth and time: hugsim's relative-velocity form against the absolute-velocity
form written here from the core's force terms, and the consequences (a neutrally buoyant
body goes with the water; a passive vehicle ends up drifting with the current of its depth).

Absolute form (docs/model.md, "Currents over depth and time"), nu over ground, v_c(t, z)
the current in NED, nu_r = nu - [R^T v_c; 0]:
    M_RB nu_dot + C_RB(nu) nu + M_A nu_r_dot + C_A(nu_r) nu_r + D(nu_r) nu_r + g(eta)
        = tau + [(B/g) a_b; (B/g) r_b x a_b]       (the Froude-Krylov force of the
                                                   accelerating water, Newman 1977 4.15)
    a_b = R^T (dv_c/dt + dv_c/dz z_dot),  d/dt (R^T v_c) = -omega x R^T v_c + a_b.
Here the current is bilinear in (t, z) and its derivatives are written analytically.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from hugsim import GliderModel, Inputs, simulate
from hugsim.core import layout as L
from hugsim.core.actuators import control_forces, moving_mass_cg_x
from hugsim.core.hydrostatics import restoring_vector
from hugsim.core.kinematics import euler_rate_matrix, rotation_matrix
from hugsim.core.rhs import hydrodynamic_forces
from hugsim.core.rigid_body import coriolis_forces, fill_mass_matrix
from hugsim.environment import CurrentTable, Environment
from hugsim.params import Damping

# v_c(t, z) = A + B z + C t + D t z on t in [0, 600] s, z in [0, 200] m (bilinear: exact)
A = np.array([0.20, -0.10, 0.0])
B = np.array([-1.5e-3, 1.0e-3, 0.0])  # shear [1/s]
C = np.array([2.0e-4, 1.0e-4, 0.0])  # acceleration [m/s^2]
D = np.array([-1.0e-6, 5.0e-7, 0.0])
T_KNOTS, Z_KNOTS = np.array([0.0, 600.0]), np.array([0.0, 200.0])


def bilinear_table() -> CurrentTable:
    vel = np.array([[A + B * z + C * t + D * t * z for z in Z_KNOTS] for t in T_KNOTS])
    return CurrentTable(T_KNOTS, Z_KNOTS, vel)


def current(t, z):
    return A + B * z + C * t + D * t * z, C + D * z, B + D * t  # v, dv/dt, dv/dz


def _absolute_rhs(prm, u_in):
    m = prm[L.P_MASS]
    xg = moving_mass_cg_x(u_in[L.U_MASS_SHIFT], prm)
    yg, zg = prm[L.P_YG0], prm[L.P_ZG0]
    rb = np.array([prm[L.P_XB], prm[L.P_YB], prm[L.P_ZB]])
    m_rb = np.empty(36)
    fill_mass_matrix(m, xg, yg, zg, prm[L.P_IXX], prm[L.P_IYY], prm[L.P_IZZ], prm[L.P_IXY],
                     prm[L.P_IXZ], prm[L.P_IYZ], np.zeros(36), m_rb)
    m_a = prm[L.P_ADDED_MASS:L.P_ADDED_MASS + 36].copy()
    mass = (m_rb + m_a).reshape(6, 6)
    g = prm[L.P_G]
    weight = m * g
    buoyancy = prm[L.P_RHO] * g * prm[L.P_VOLUME] + u_in[L.U_BUOYANCY]

    def f(t, y):
        phi, theta, psi = y[3:6]
        nu = y[6:12]
        rot = rotation_matrix(phi, theta, psi)
        vc, rate, shear = current(t, y[2])
        nu_c = np.concatenate([rot.T @ vc, np.zeros(3)])
        nu_r = nu - nu_c
        z_dot = (rot @ nu[:3])[2]
        a_b = rot.T @ (rate + shear * z_dot)
        nu_c_dot = np.concatenate([-np.cross(nu[3:], nu_c[:3]) + a_b, np.zeros(3)])
        froude_krylov = (buoyancy / g) * np.concatenate([a_b, np.cross(rb, a_b)])
        rhs = (np.array(control_forces(*nu_r[:3], u_in, prm))
               + np.array(hydrodynamic_forces(*nu_r, prm))
               - np.array(coriolis_forces(m_rb, *nu))
               - np.array(coriolis_forces(m_a, *nu_r))
               - np.array(restoring_vector(phi, theta, weight, buoyancy, xg, yg, zg, *rb))
               + m_a.reshape(6, 6) @ nu_c_dot + froude_krylov)
        return np.concatenate([rot @ nu[:3], euler_rate_matrix(phi, theta) @ nu[3:],
                               np.linalg.solve(mass, rhs)])

    return f


DIVE = (-1.0, 0.05, math.radians(12), math.radians(-4), 0.6)  # Delta_B, shift, rudder, ...
T_END = 300.0


@pytest.fixture(scope="module")
def absolute_reference(hug):
    """The absolute-velocity form integrated once (a Python right-hand side: slow)."""
    model = GliderModel(hug, "6dof", environment=Environment(current=bilinear_table()))
    u_in = np.zeros(L.N_INPUTS)
    u_in[[L.U_BUOYANCY, L.U_MASS_SHIFT, L.U_RUDDER, L.U_ELEVATOR, L.U_THRUST]] = DIVE
    x0 = np.zeros(12)
    x0[L.X_Z], x0[L.X_U] = 5.0, 0.3
    t = np.linspace(0.0, T_END, 31)
    y0 = x0 + np.r_[np.zeros(6), current(0.0, 5.0)[0], np.zeros(3)]
    ref = solve_ivp(_absolute_rhs(model.params, u_in), (0, T_END), y0, t_eval=t,
                    rtol=1e-11, atol=1e-12, method="DOP853")
    assert ref.success
    return model, u_in, x0, t, ref


@pytest.mark.parametrize("backend", ["compiled", "scipy"])
def test_relative_form_matches_the_absolute_form_in_a_sheared_unsteady_current(
        absolute_reference, backend):
    """A diving turn through a current that changes with depth and time: hugsim's nu
    through the water equals the absolute form's nu minus the current seen in the body,
    and the positions agree."""
    model, u_in, x0, t, ref = absolute_reference
    run = simulate(model, Inputs(dict(zip(model.input_names, u_in, strict=True))), T_END,
                   x0, dt_s=10.0, rtol=1e-11, atol=1e-12, backend=backend)
    for i in range(t.size):
        y = ref.y[:, i]
        rot = rotation_matrix(*y[3:6])
        nu_r = y[6:12] - np.r_[rot.T @ current(t[i], y[2])[0], np.zeros(3)]
        np.testing.assert_allclose(run.states[i, 6:], nu_r, rtol=0, atol=1e-7)
        np.testing.assert_allclose(run.states[i, :6], y[:6], rtol=0, atol=2e-6)
    # the run crossed the shear and turned: the current it saw changed
    assert np.ptp(run.state("z")) > 10.0 and np.ptp(run.state("psi")) > math.radians(90)


def test_the_absolute_form_without_the_current_terms_disagrees(hug):
    """The check above can fail: dropping the Froude-Krylov and rigid-body acceleration
    terms of the current (treating it as constant) changes nu_r by more than 100 times
    that check's tolerance (1e-7 m/s; measured 3.5e-5 m/s)."""
    model = GliderModel(hug, "6dof", environment=Environment(current=bilinear_table()))
    still = GliderModel(hug, "6dof")
    inputs = Inputs(buoyancy_change=-1.0, thrust=0.6)
    a = simulate(model, inputs, 500.0, dt_s=10.0, rtol=1e-10, atol=1e-12)
    b = simulate(still, inputs, 500.0, dt_s=10.0, rtol=1e-10, atol=1e-12)
    assert np.max(np.abs(a.states[:, 6:] - b.states[:, 6:])) > 1e-5


@pytest.mark.parametrize("kind", ["6dof", "longitudinal"])
def test_passive_vehicle_drifts_with_the_current_of_its_depth(hug, kind):
    """Neutrally buoyant (hug-consistent at Delta_B = 0), no inputs, released at rest over
    ground at 40 m in a current that varies with depth: after the transient its velocity
    over ground is the current at its depth, within 1e-6 m/s.

    hug-consistent's drag is purely quadratic, so its velocity through the water decays
    as 1/t (surge still 4e-4 m/s after 20,000 s, measured); the float here adds linear
    drag on every axis, as skin friction gives at low speed."""
    coefficients = dict(hug.damping.coefficients, X_u=-20.0, Y_v=-20.0, Z_w=-20.0,
                        K_p=-5.0, M_q=-5.0, N_r=-5.0)
    hug = dataclasses.replace(hug, damping=Damping(coefficients))
    depth = np.array([0.0, 20.0, 60.0, 100.0])
    north = np.array([0.30, 0.25, 0.05, 0.0])
    east = np.array([0.0, 0.10, -0.05, 0.0]) if kind == "6dof" else None
    table = CurrentTable.steady(depth, north, east)
    model = GliderModel(hug, kind, environment=Environment(current=table))
    x0 = np.zeros(model.n_states)
    names = model.state_names
    x0[names.index("z")] = 40.0
    here = table.at(0.0, 40.0)
    x0[names.index("u")] = -here[0]  # at rest over ground: through the water, -current
    if kind == "6dof":
        x0[names.index("v")] = -here[1]
    run = simulate(model, Inputs(), 3000.0, x0, dt_s=10.0, rtol=1e-10, atol=1e-12)
    z_end = run.state("z")[-1]
    expected = table.at(0.0, z_end)
    dt = run.t[-1] - run.t[-2]
    v_north = (run.state("x")[-1] - run.state("x")[-2]) / dt
    assert abs(v_north - expected[0]) < 1e-6
    if kind == "6dof":
        v_east = (run.state("y")[-1] - run.state("y")[-2]) / dt
        assert abs(v_east - expected[1]) < 1e-6
    assert abs(z_end - 40.0) < 0.5  # it stayed at its depth
    assert abs(expected[0] - 0.15) < 0.02  # and the current there is not the surface's


def test_neutral_body_goes_with_an_accelerating_current(hug):
    """A body with m = rho V and r_g = r_b feels no force from the accelerating water in
    the relative form: released with the water, it stays with it (nu_r = 0) exactly."""
    body = dataclasses.replace(hug, rigid_body=dataclasses.replace(
        hug.rigid_body, cg_m=tuple(hug.hydrostatics.cb_m)))  # m = rho V already (70.2 kg)
    table = CurrentTable(np.array([0.0, 1000.0]), np.array([0.0]),
                         np.array([[[0.0, 0.0, 0.0]], [[0.5, -0.3, 0.0]]]))
    model = GliderModel(body, "6dof", environment=Environment(current=table))
    run = simulate(model, Inputs(), 1000.0, np.r_[0, 0, 10.0, np.zeros(9)], dt_s=50.0,
                   rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(run.states[:, 6:], 0.0, atol=1e-9)
    # over ground it moved as the water: x = 0.5 t^2 / (2 * 1000)
    np.testing.assert_allclose(run.state("x")[-1], 0.5 * 1000.0 / 2, rtol=1e-8)


def test_constant_current_table_equals_constant_current(hug):
    """A one-knot table is today's constant current: the same numbers."""
    cur = (0.25, -0.15, 0.02)
    table = CurrentTable(np.zeros(1), np.zeros(1), np.array([[cur]]))
    inputs = Inputs(buoyancy_change=-1.0, mass_shift=0.15, thrust=0.4, rudder=0.1)
    a = simulate(GliderModel(hug, current_ms=cur), inputs, 300.0, dt_s=5.0)
    b = simulate(GliderModel(hug, environment=Environment(current=table)), inputs, 300.0,
                 dt_s=5.0)
    np.testing.assert_array_equal(a.states, b.states)


@pytest.mark.parametrize("table, message", [
    ({"depth_m": [0, 10], "north_ms": [0.1]}, "one value per depth"),
    ({"depth_m": [10, 0], "north_ms": [0.1, 0.2]}, "must increase strictly"),
    ({"north_ms": [0.1, 0.2]}, "needs depth_m"),
    ({"depth_m": [0, 10], "times_s": [0, 60], "north_ms": [0.1, 0.2]}, "one such list per time"),
    ({"depth_m": [0, 10], "north_ms": [0.1, "x"]}, r"north_ms\[1\] = 'x'"),
    ({"depth_m": [0, 10], "north_ms": [0.1, 20.0]}, "beyond any ocean current"),
    ({"depth_m": [0, 10], "speed": [0.1, 0.2]}, "unknown field"),
    ({"depth_m": [-5, 10], "north_ms": [0.1, 0.2]}, "must be >= 0"),
])
def test_bad_current_tables(table, message):
    from hugsim.environment import EnvironmentConfigError
    with pytest.raises(EnvironmentConfigError, match=message):
        CurrentTable.from_table(table)


def test_current_csv_missing_columns(tmp_path):
    from hugsim.environment import EnvironmentConfigError
    path = tmp_path / "c.csv"
    path.write_text("time_s,depth_m,north_ms\n0,0,0.1\n")
    with pytest.raises(EnvironmentConfigError, match="missing column.*east_ms.*found: "
                                                     "time_s, depth_m, north_ms"):
        CurrentTable.from_table({"file": "c.csv"}, base_dir=tmp_path)


def test_current_csv_equals_inline_table(tmp_path):
    rows = ["time_s,depth_m,north_ms,east_ms"]
    for t in (0.0, 100.0):
        for z, n, e in ((0.0, 0.2, 0.0), (50.0, 0.1, -0.05)):
            rows.append(f"{t},{z},{n + t * 1e-3},{e}")
    (tmp_path / "c.csv").write_text("\n".join(rows) + "\n")
    a = CurrentTable.from_table({"file": "c.csv"}, base_dir=tmp_path)
    b = CurrentTable.from_table({"depth_m": [0, 50], "times_s": [0, 100],
                                 "north_ms": [[0.2, 0.1], [0.3, 0.2]],
                                 "east_ms": [[0.0, -0.05], [0.0, -0.05]]})
    np.testing.assert_allclose(a.velocity_ms, b.velocity_ms, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(a.depth_m, b.depth_m)
