"""A constant ocean current: hugsim's relative-velocity form against the absolute-velocity
form of the equations of motion (Fossen 2012, IFAC MCMC), written here from the core's
force terms, and the consequences (a current only carries the vehicle along).

Absolute form, nu the velocity over ground, nu_r = nu - [R^T v_c; 0]:
    M_RB nu_dot + C_RB(nu) nu + M_A nu_r_dot + C_A(nu_r) nu_r + D(nu_r) nu_r + g(eta) = tau
    eta_dot = J(eta) nu, with d/dt (R^T v_c) = -omega x R^T v_c for v_c constant in NED.
hugsim integrates nu_r with the still-water equations and eta_dot = J(eta) nu_r + [v_c; 0].
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from hugsim import GliderModel, Inputs, simulate
from hugsim.analysis import trim_glide
from hugsim.core import layout as L
from hugsim.core.actuators import control_forces, moving_mass_cg_x
from hugsim.core.hydrostatics import restoring_vector
from hugsim.core.kinematics import euler_rate_matrix, rotation_matrix
from hugsim.core.rhs import hydrodynamic_forces
from hugsim.core.rigid_body import coriolis_forces, fill_mass_matrix

CURRENT = np.array([0.25, -0.15, 0.02])


def _absolute_rhs(prm, u_in, current):
    m = prm[L.P_MASS]
    xg = moving_mass_cg_x(u_in[L.U_MASS_SHIFT], prm)
    yg, zg = prm[L.P_YG0], prm[L.P_ZG0]
    m_rb = np.empty(36)
    fill_mass_matrix(m, xg, yg, zg, prm[L.P_IXX], prm[L.P_IYY], prm[L.P_IZZ], prm[L.P_IXY],
                     prm[L.P_IXZ], prm[L.P_IYZ], np.zeros(36), m_rb)
    m_a = prm[L.P_ADDED_MASS:L.P_ADDED_MASS + 36].copy()
    mass = (m_rb + m_a).reshape(6, 6)
    weight = m * prm[L.P_G]
    buoyancy = prm[L.P_RHO] * prm[L.P_G] * prm[L.P_VOLUME] + u_in[L.U_BUOYANCY]

    def f(t, y):
        phi, theta, psi = y[3:6]
        nu = y[6:12]
        rot = rotation_matrix(phi, theta, psi)
        nu_c = np.concatenate([rot.T @ current, np.zeros(3)])
        nu_r = nu - nu_c
        nu_c_dot = np.concatenate([-np.cross(nu[3:], nu_c[:3]), np.zeros(3)])
        rhs = (np.array(control_forces(*nu_r[:3], u_in, prm))
               + np.array(hydrodynamic_forces(*nu_r, prm))
               - np.array(coriolis_forces(m_rb, *nu))
               - np.array(coriolis_forces(m_a, *nu_r))
               - np.array(restoring_vector(phi, theta, weight, buoyancy, xg, yg, zg,
                                           prm[L.P_XB], prm[L.P_YB], prm[L.P_ZB]))
               + m_a.reshape(6, 6) @ nu_c_dot)
        return np.concatenate([rot @ nu[:3], euler_rate_matrix(phi, theta) @ nu[3:],
                               np.linalg.solve(mass, rhs)])

    return f


def test_relative_form_matches_the_absolute_form(hug):
    """A diving turn (rudder, elevator, moving mass, thrust) for 300 s: hugsim's states
    (nu through the water) equal the absolute form's nu minus the current seen in the
    body, and the positions agree."""
    model = GliderModel(hug, "6dof", current_ms=CURRENT)
    u_in = np.zeros(L.N_INPUTS)
    u_in[[L.U_BUOYANCY, L.U_MASS_SHIFT, L.U_RUDDER, L.U_ELEVATOR, L.U_THRUST]] = (
        -0.8, 0.05, math.radians(12), math.radians(-4), 0.6)
    x0 = np.zeros(12)
    x0[L.X_U] = 0.3
    t = np.linspace(0.0, 300.0, 61)
    # start with the same velocity through the water (at zero attitude R = I)
    y0 = x0 + np.r_[np.zeros(6), CURRENT, np.zeros(3)]
    ref = solve_ivp(_absolute_rhs(model.params, u_in, CURRENT), (0, 300), y0, t_eval=t,
                    rtol=1e-11, atol=1e-12, method="DOP853")
    assert ref.success
    names = model.input_names
    run = simulate(model, Inputs(dict(zip(names, u_in, strict=True))), 300.0, x0, dt_s=5.0,
                   rtol=1e-11, atol=1e-12)
    for i in range(t.size):
        y = ref.y[:, i]
        rot = rotation_matrix(*y[3:6])
        nu_r = y[6:12] - np.r_[rot.T @ CURRENT, np.zeros(3)]
        np.testing.assert_allclose(run.states[i, 6:], nu_r, rtol=0, atol=1e-7)
        np.testing.assert_allclose(run.states[i, :6], y[:6], rtol=0, atol=2e-6)
    # the run turned, so the current's body components changed a lot
    psi = run.state("psi")
    assert np.ptp(psi) > math.radians(90)


@pytest.mark.parametrize("kind, current", [("6dof", CURRENT), ("longitudinal", (0.3, 0.0, -0.01))])
@pytest.mark.parametrize("backend", ["scipy", "compiled"])
@pytest.mark.parametrize("actuators", [False, True])
def test_a_current_carries_the_vehicle_along(hug, kind, current, backend, actuators):
    """Constant current: everything but the position is as in still water, and the
    position is the still-water one plus current * t."""
    inputs = Inputs(buoyancy_change=-1.0, mass_shift=0.15, thrust=0.4,
                    **({"rudder": 0.1} if kind == "6dof" else {}))
    still = GliderModel(hug, kind, actuators=actuators)
    moving = GliderModel(hug, kind, actuators=actuators, current_ms=current)
    a = simulate(still, inputs, 400.0, dt_s=4.0, backend=backend, rtol=1e-10, atol=1e-12)
    b = simulate(moving, inputs, 400.0, dt_s=4.0, backend=backend, rtol=1e-10, atol=1e-12)
    names = still.state_names
    shift = np.zeros_like(a.states)
    for k, axis in enumerate("xyz"):
        if axis in names:
            shift[:, names.index(axis)] = current[k] * a.t
    np.testing.assert_allclose(b.states - shift, a.states, rtol=0, atol=1e-7)


def test_trim_through_the_water_is_the_still_water_trim(hug):
    still = trim_glide(GliderModel(hug, "longitudinal"), -30.0, 0.2)
    moving = trim_glide(GliderModel(hug, "longitudinal", current_ms=(-0.1, 0.0, 0.0)),
                        -30.0, 0.2)
    np.testing.assert_allclose(moving.x, still.x, atol=1e-12)
    np.testing.assert_allclose(moving.u, still.u, atol=1e-12)
    assert moving.outputs()["flight_path_angle"] == pytest.approx(math.radians(-30.0))
    run = simulate(moving.model, moving.inputs(), 1000.0, moving.x, dt_s=100.0, rtol=1e-10,
                   atol=1e-12)
    np.testing.assert_allclose(run.states[-1, 2:], moving.x[2:], atol=1e-9)
    # over ground the vehicle makes 0.2 cos(30 deg) - 0.1 m/s northwards
    assert run.state("x")[-1] / 1000.0 == pytest.approx(0.2 * math.cos(math.radians(30))
                                                        - 0.1, rel=1e-6)


@pytest.mark.parametrize("kind, current, message", [
    ("6dof", (0.1, 0.2), "three finite numbers"),
    ("6dof", (0.1, math.nan, 0.0), "three finite numbers"),
    ("6dof", "north", "three finite numbers"),
    ("longitudinal", (0.1, 0.2, 0.0), "no east component"),
])
def test_bad_current(hug, kind, current, message):
    with pytest.raises(ValueError, match=message):
        GliderModel(hug, kind, current_ms=current)
