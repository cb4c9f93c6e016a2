"""The steady kernels (hugsim.core.steady) against the model's own right-hand side and
against hugsim's trim.

Independent paths: ``GliderModel.dynamics`` (the compiled right-hand side behind every
simulation, through the model's packed water column), the mass matrix that the vehicle
builds in Python (``Vehicle.mass_matrix``), the buoyancy written out by hand, and
``hugsim.analysis.trim_glide`` (scipy's root finder on the model's derivative). The
kernels solve the generalized forces of one sample's water (a one-level Water record),
the model reads a WaterColumn: the first test checks that the two are the same water.

steady_glide holds the pitch where the measurement puts it: the surge and heave forces
vanish, the pitch moment need not. So the model's M nu_dot has zero surge and heave rows
there; nu_dot itself has zero u and w only where M does not couple them to pitch (a CG on
the CB's vertical and the battery at rest), which the second test checks too.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from hugsim.analysis import trim_glide
from hugsim.core import layout as L
from hugsim.core.environment import pack_water, water_at
from hugsim.core.steady import steady_attitude, steady_glide
from hugsim.ensemble import vary_vehicle

from .conftest import one_level_water, uniform_model

DEPTH_M = 60.0
WATER_RHO, WATER_T = 1022.5, 14.0  # not the vehicle's 1025 kg/m^3, 10 C: the water counts
EXPANSION = 2e-4  # /K: a hull that feels the temperature, so that T is checked too
# the kernels' Newton tolerance is 1e-10 N; 1e-9 N leaves it room
FORCE_TOL_N = 1e-9
# (pitch [rad], pumped volume [m^3], battery shift [m]): dives and climbs
CASES = [(-0.45, -2e-4, 0.01), (-0.30, -1e-4, 0.0), (0.35, 2e-4, -0.01), (0.50, 1.5e-4, 0.0)]


@pytest.fixture(scope="module")
def vehicle(preset):
    return vary_vehicle(preset, {"hydrostatics.thermal_expansion_per_K": EXPANSION})


def _sample(model, depth=DEPTH_M):
    """The sample row (z, rho, T, p) of the model's water at depth, p = rho g z."""
    return np.array([[depth, WATER_RHO, WATER_T, WATER_RHO * model.gravity_ms2 * depth]])


def _inputs(model, volume, shift):
    u = np.zeros((1, L.N_INPUTS))
    u[0, L.U_BUOYANCY] = WATER_RHO * model.gravity_ms2 * volume
    u[0, L.U_MASS_SHIFT] = shift
    return u


def _glide(model, theta, inputs, depth=DEPTH_M):
    out = np.zeros((1, 3))
    out[0, 0] = 0.3
    steady_glide(_sample(model, depth), np.array([theta]), inputs, model.params,
                 one_level_water(), np.zeros(L.N_WORK), out)
    assert out[0, 2] == 1.0, "steady_glide did not converge"
    return out[0, 0], out[0, 1]


def _state(z, theta, u, w):
    x = np.zeros(L.N_STATES_6DOF)
    x[L.X_Z], x[L.X_THETA], x[L.X_U], x[L.X_W] = z, theta, u, w
    return x


def test_the_one_level_record_is_the_models_water(vehicle):
    """The sample's (rho, T, p) in a one-level record give the same water as the model's
    uniform column at the sample's depth and around it, and the buoyancy written by hand
    (rho g V0 (1 - eps p + alpha (T - T0)) + Delta_B - m g) is the model's."""
    model = uniform_model(vehicle, "6dof", WATER_RHO, WATER_T)
    sample = _sample(model)[0]
    record = pack_water(*([value] for value in sample))  # depth, density, temperature, p
    for z in (DEPTH_M, DEPTH_M - 3.0, DEPTH_M + 7.0):  # the slaved model leaves the sample
        ours = water_at(z, record, model.params)
        theirs = model.environment.water.at(z)  # the column's Python reference
        np.testing.assert_allclose(ours, theirs, rtol=1e-13)
        np.testing.assert_allclose(water_at(z, model.water, model.params), theirs, rtol=1e-13)
    h = vehicle.hydrostatics
    p = WATER_RHO * model.gravity_ms2 * DEPTH_M
    volume = h.displaced_volume_m3 * (1 - h.compressibility_per_Pa * p
                                      + EXPANSION * (WATER_T - h.reference_temperature_C))
    engine = -1.0
    by_hand = (WATER_RHO * model.gravity_ms2 * volume + engine
               - vehicle.rigid_body.mass_kg * model.gravity_ms2)
    assert model.net_buoyancy_N(DEPTH_M, engine) == pytest.approx(by_hand, rel=1e-12)


@pytest.mark.parametrize(("theta", "volume", "shift"), CASES)
def test_steady_glide_zeroes_the_models_surge_and_heave(vehicle, theta, volume, shift):
    model = uniform_model(vehicle, "6dof", WATER_RHO, WATER_T)
    inputs = _inputs(model, volume, shift)
    u, w = _glide(model, theta, inputs)
    assert u > 0.05  # a real glide, forward
    zdot = -u * math.sin(theta) + w * math.cos(theta)
    assert math.copysign(1, zdot) == -math.copysign(1, theta)  # dives sink, climbs rise
    x = _state(DEPTH_M, theta, u, w)
    nudot = model.dynamics(0.0, x, inputs[0])[6:]
    force = vehicle.mass_matrix(shift) @ nudot  # M nu_dot = tau
    assert abs(force[0]) < FORCE_TOL_N and abs(force[2]) < FORCE_TOL_N
    # the pitch is held, not balanced: the moment is far from zero (the test is not void)
    assert abs(force[4]) > 1e-3


@pytest.mark.parametrize(("theta", "volume"), [(-0.45, -2e-4), (0.35, 2e-4)])
def test_without_pitch_coupling_u_dot_and_w_dot_vanish(vehicle, theta, volume):
    """The CG at the CB (the preset's x_G = 0, z_G set to 0) and the battery at 0: M has
    no surge/heave-pitch coupling, so the model's own u_dot and w_dot are zero."""
    plain = vary_vehicle(vehicle, {"rigid_body.cg_m[2]": 0.0})
    mass = plain.mass_matrix(0.0)
    assert mass[0, 4] == mass[2, 4] == mass[4, 0] == mass[4, 2] == 0.0
    model = uniform_model(plain, "6dof", WATER_RHO, WATER_T)
    inputs = _inputs(model, volume, 0.0)
    u, w = _glide(model, theta, inputs)
    dx = model.dynamics(0.0, _state(DEPTH_M, theta, u, w), inputs[0])
    # 1e-9 N over the lightest of the surge/heave masses (m - X_udot = 57 kg)
    assert abs(dx[L.X_U]) < 2e-11 and abs(dx[L.X_W]) < 2e-11
    assert abs(dx[L.X_Q]) > 1e-4


@pytest.mark.parametrize(("volume", "shift"), [(c[1], c[2]) for c in CASES])
def test_steady_attitude_is_an_equilibrium_of_the_model(vehicle, volume, shift):
    model = uniform_model(vehicle, "6dof", WATER_RHO, WATER_T)
    inputs = _inputs(model, volume, shift)
    out = np.array([[0.3, 0.0, math.copysign(0.4, volume)]])
    steady_attitude(_sample(model), inputs, model.params, one_level_water(),
                    np.zeros(L.N_WORK), out)
    u, w, theta = out[0]
    assert np.all(np.isfinite(out[0])) and u > 0.05
    assert math.copysign(1, theta) == math.copysign(1, volume)  # nose down when heavy
    dx = model.dynamics(0.0, _state(DEPTH_M, theta, u, w), inputs[0])
    # every body acceleration, q_dot included: 1e-9 N (m) over masses (inertias) >= 12
    np.testing.assert_allclose(dx[6:], 0.0, atol=1e-10)
    # and the glide kernel at that pitch finds the same (u, w)
    np.testing.assert_allclose(_glide(model, theta, inputs), (u, w), atol=1e-9)


@pytest.mark.parametrize(("gamma_deg", "speed"), [(-25.0, 0.30), (-35.0, 0.40), (25.0, 0.28)])
def test_steady_glide_at_hugsims_trim(vehicle, gamma_deg, speed):
    """trim_glide solves (theta, u, w) and the commands for a flight-path angle and a
    speed; steady_glide at its theta and commands returns its (u, w), and steady_attitude
    under its commands its (u, w, theta)."""
    model = uniform_model(vehicle, "6dof", WATER_RHO, WATER_T)
    op = trim_glide(model, gamma_deg, speed, depth_m=DEPTH_M)
    theta, u, w = (op.state(n) for n in ("theta", "u", "w"))
    assert math.hypot(u, w) == pytest.approx(speed, rel=1e-8)
    inputs = op.u[None, :].copy()
    # trim_glide stops at a residual of 1e-9 (accelerations): velocities to ~1e-8
    np.testing.assert_allclose(_glide(model, theta, inputs), (u, w), atol=1e-8)
    out = np.array([[0.3, 0.0, math.copysign(0.4, gamma_deg)]])
    steady_attitude(_sample(model), inputs, model.params, one_level_water(),
                    np.zeros(L.N_WORK), out)
    np.testing.assert_allclose(out[0], (u, w, theta), atol=1e-8)
