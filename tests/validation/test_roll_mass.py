"""The roll (rotating) moving mass: its CG and inertia against hand-computed parallel-axis
values, the mass matrix it gives, energy conservation with it rolled, and nothing changed
for a vehicle without one."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.spatial.transform import Rotation

from hugsim import GliderModel, Inputs, simulate
from hugsim.core import layout as L
from hugsim.core.actuators import moving_mass_cg, moving_mass_inertia
from hugsim.core.environment import sea_at
from hugsim.core.rhs import generalized_forces
from hugsim.params import load_vehicle
from hugsim.params.vehicle import Damping

SEAWING = "zhang2013-seawing"
M_P, R, X_P0, M = 11.0, 0.014, 0.4016, 65.28  # the preset's movable block and total mass


@pytest.fixture(scope="module")
def seawing():
    return load_vehicle(SEAWING)


@pytest.mark.parametrize("gamma_deg", [0.0, 30.0, -45.0, 90.0])
@pytest.mark.parametrize("shift", [0.0, 0.02])
def test_cg_and_inertia_are_the_hand_computed_parallel_axis_values(seawing, gamma_deg,
                                                                   shift):
    """The block at (x, -R sin g, R cos g), x = 0.4016 + shift, against its place at
    g = 0: CG moves by m_p / m times that; the inertia about CO by m_p (y^2 + z^2, ...)
    and by the block's own J = diag(0.02, 0.17, 0.17) turned about x (symmetric about
    its axis: J_yy = J_zz, so turning it changes nothing)."""
    g = math.radians(gamma_deg)
    prm = GliderModel(seawing).params
    x = X_P0 + shift
    xg0, yg0, zg0 = seawing.rigid_body.cg_m
    xg, yg, zg = moving_mass_cg(shift, g, prm)
    assert xg == pytest.approx(xg0 + M_P / M * shift, abs=1e-15)
    assert yg == pytest.approx(yg0 - M_P / M * R * math.sin(g), abs=1e-15)
    assert zg == pytest.approx(zg0 + M_P / M * R * (math.cos(g) - 1.0), abs=1e-15)
    inertia = np.zeros(6)
    moving_mass_inertia(shift, g, prm, inertia)
    i0 = seawing.rigid_body.inertia
    y, z = -R * math.sin(g), R * math.cos(g)
    by_hand = [i0.Ixx + M_P * (y * y + z * z) - M_P * R * R,
               i0.Iyy + M_P * (x * x + z * z) - M_P * (x * x + R * R),
               i0.Izz + M_P * (x * x + y * y) - M_P * x * x,
               i0.Ixy + M_P * x * y,
               i0.Ixz + M_P * x * z - M_P * x * R,
               i0.Iyz + M_P * y * z]
    np.testing.assert_allclose(inertia, by_hand, rtol=0, atol=1e-13)
    # the vehicle's matrix form (-m_p S(r)^2 + R J R^T, Fossen eq. 3.37) agrees
    matrix = seawing.inertia_matrix(shift, g)
    ixx, iyy, izz, ixy, ixz, iyz = inertia
    np.testing.assert_allclose(matrix, [[ixx, -ixy, -ixz], [-ixy, iyy, -iyz],
                                        [-ixz, -iyz, izz]], rtol=0, atol=1e-13)


def test_the_blocks_own_inertia_turns_with_it(seawing):
    """A block with J_yy != J_zz: at gamma = 90 deg its y and z moments swap, and at 45
    deg the product int y z dm gains (J_zz - J_yy) / 2 (R J R^T with R = R_x(gamma))."""
    jy, jz = 0.5, 0.1
    v = dataclasses.replace(seawing, moving_mass=dataclasses.replace(
        seawing.moving_mass, inertia_kgm2=(0.02, jy, jz), roll_radius_m=0.0))
    prm = GliderModel(v).params
    i0 = v.rigid_body.inertia
    out = np.zeros(6)
    moving_mass_inertia(0.0, math.pi / 2, prm, out)
    assert out[1] == pytest.approx(i0.Iyy - jy + jz, abs=1e-14)
    assert out[2] == pytest.approx(i0.Izz - jz + jy, abs=1e-14)
    moving_mass_inertia(0.0, math.pi / 4, prm, out)
    assert out[5] == pytest.approx(i0.Iyz + 0.5 * (jz - jy), abs=1e-14)


def test_the_kernel_mass_matrix_is_the_vehicles_and_symmetric_positive_definite(seawing):
    model = GliderModel(seawing, "6dof")
    work = np.zeros(L.N_WORK)
    for gamma in np.radians([-90.0, -30.0, 0.0, 45.0, 90.0]):
        u = np.zeros(L.N_INPUTS)
        u[L.U_MASS_ROLL], u[L.U_MASS_SHIFT] = gamma, 0.02
        generalized_forces(np.zeros(12), u, model.params,
                           sea_at(0.0, 0.0, model.water, model.params), work)
        mass = work[L.WORK_MASS:L.WORK_MASS + 36].reshape(6, 6)
        np.testing.assert_allclose(mass, seawing.mass_matrix(0.02, gamma), rtol=0,
                                   atol=1e-12)
        np.testing.assert_allclose(mass, mass.T, rtol=0, atol=1e-12)
        assert np.linalg.eigvalsh(mass).min() > 0


def _total_energy(vehicle, states, shift, gamma, buoyancy_change):
    """1/2 nu^T M nu - W z_CG + B z_CB (NED, z down; tests/core/test_dynamics.py)."""
    m = vehicle.mass_matrix(shift, gamma)
    w, b = vehicle.weight_N, vehicle.buoyancy_N + buoyancy_change
    rg, rb = vehicle.cg_m(shift, gamma), np.array(vehicle.hydrostatics.cb_m)
    out = []
    for x in states.T:
        rot = Rotation.from_euler("ZYX", [x[5], x[4], x[3]]).as_matrix()
        nu = x[6:]
        out.append(0.5 * nu @ m @ nu - w * (x[2] + (rot @ rg)[2]) + b * (x[2] + (rot @ rb)[2]))
    return np.array(out)


def test_energy_is_conserved_with_the_mass_rolled_and_no_damping(seawing):
    """Damping, lift and drag off, inputs fixed with gamma = 40 deg: over 100 s of a
    tumbling 6-DOF motion the total energy stays within 1e-6 of its start."""
    ideal = dataclasses.replace(seawing, hydrodynamic_model="derivatives", damping=Damping({}))
    model = GliderModel(ideal, "6dof")
    shift, gamma, db = 0.02, math.radians(40.0), -1.0
    u = np.zeros(L.N_INPUTS)
    u[L.U_MASS_SHIFT], u[L.U_MASS_ROLL], u[L.U_BUOYANCY] = shift, gamma, db
    x0 = np.array([0.0, 0.0, 10.0, 0.2, -0.3, 0.4, 0.4, 0.1, -0.05, 0.05, 0.03, -0.04])
    t = np.linspace(0.0, 100.0, 501)
    sol = solve_ivp(lambda _, x: model.dynamics(0.0, x, u), (0.0, 100.0), x0, t_eval=t,
                    method="DOP853", rtol=1e-12, atol=1e-12)
    assert sol.success
    e = _total_energy(ideal, sol.y, shift, gamma, db)
    kinetic0 = 0.5 * x0[6:] @ ideal.mass_matrix(shift, gamma) @ x0[6:]
    assert np.abs(e - e[0]).max() <= 1e-6 * max(abs(e[0]), kinetic0)
    assert np.ptp(sol.y[L.X_PHI]) > 0.1  # the roll mass swings the vehicle: not void


@pytest.mark.parametrize("preset", ["hug-consistent", "graver2005-slocum"])
def test_without_a_roll_mass_the_roll_input_changes_nothing(preset):
    """A vehicle whose moving mass has no eccentricity and no own inertia: the dynamics
    are bit for bit the same whatever gamma is (so every earlier result stands)."""
    model = GliderModel(load_vehicle(preset), "6dof")
    x = np.array([1.0, 2.0, 30.0, 0.1, -0.3, 0.2, 0.5, 0.05, 0.02, 0.01, -0.02, 0.03])
    u = np.zeros(L.N_INPUTS)
    u[L.U_MASS_SHIFT], u[L.U_BUOYANCY] = 0.01, -0.5
    rolled = u.copy()
    rolled[L.U_MASS_ROLL] = 0.7
    assert np.array_equal(model.dynamics(0.0, x, u), model.dynamics(0.0, x, rolled))


def test_the_roll_mass_follows_its_actuator(seawing):
    """With actuator dynamics gamma turns at its rate limit (10 deg/s default) to the
    command and the vehicle rolls the way the mass went (port: phi < 0)."""
    model = GliderModel(seawing, "6dof", actuators=True)
    r = simulate(model, Inputs({"mass_roll": math.radians(60.0), "buoyancy_change": -2.0}),
                 60.0, dt_s=0.5)
    gamma = np.degrees(r.actuator("mass_roll"))
    ramp = (gamma > 5.0) & (gamma < 50.0)
    rate = np.diff(gamma)[ramp[1:]] / 0.5
    np.testing.assert_allclose(rate, 10.0, rtol=1e-6)
    assert gamma[-1] == pytest.approx(60.0, abs=1e-3)
    assert r.state("phi")[-1] < -math.radians(5.0)


def test_vehicle_show_gives_the_cg_over_the_roll_travel(cli):
    """At gamma = +-90 deg the block (11 kg at R = 0.014 m) is beside the axis: y_G =
    -+11 * 0.014 / 65.28 = -+0.00236 m, and z_G rises by the same from 0.00502 m."""
    code, out, _ = cli("vehicle", "show", SEAWING)
    assert code == 0
    assert ("roll mass over gamma -90 .. 90 deg: y_G 0.00236 .. -0.00236 m, z_G 0.00502 m "
            "at 0 and 0.00266, 0.00266 m at the ends") in out
    code, out, _ = cli("vehicle", "show", "hug-consistent")
    assert "roll mass" not in out
