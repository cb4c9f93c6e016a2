"""The buoyancy engine's lever arm: Delta_B applied at the bladder, forward of the CB."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from hugsim.core import layout as L
from hugsim.core.environment import sea_at
from hugsim.core.rhs import generalized_forces
from hugsim.model import GliderModel


def forces(vehicle, phi, theta, delta_b):
    model = GliderModel(vehicle, "6dof")
    work, inputs = np.zeros(L.N_WORK), np.zeros(L.N_INPUTS)
    inputs[L.U_BUOYANCY] = delta_b
    x = np.zeros(12)
    x[L.X_Z], x[L.X_PHI], x[L.X_THETA] = 10.0, phi, theta
    x[L.X_U], x[L.X_W], x[L.X_Q] = 0.3, 0.02, 0.01
    generalized_forces(x, inputs, model.params, sea_at(0.0, x[L.X_Z], model.water,
                                                       model.params), work)
    return work[L.WORK_TAU:L.WORK_TAU + 6].copy()


@pytest.mark.parametrize("phi, theta", [(0.0, -0.4), (0.3, 0.5), (-1.0, 1.2)])
def test_the_arm_adds_the_moment_of_delta_b_at_the_bladder(hug, phi, theta):
    """r x f for r = (a, 0, 0) and the body-frame force of an upward Delta_B: only the
    pitch and yaw moments change, by a dB cos(theta) cos(phi) and -a dB cos(theta)
    sin(phi); forces and roll moment are unchanged."""
    arm, delta_b = 0.55, 2.3
    moved = dataclasses.replace(hug, buoyancy_engine=dataclasses.replace(
        hug.buoyancy_engine, lever_arm_m=arm))
    difference = forces(moved, phi, theta, delta_b) - forces(hug, phi, theta, delta_b)
    expected = [0, 0, 0, 0, arm * delta_b * math.cos(theta) * math.cos(phi),
                -arm * delta_b * math.cos(theta) * math.sin(phi)]
    np.testing.assert_allclose(difference, expected, atol=1e-12)


def test_no_arm_and_no_buoyancy_change_give_todays_forces(hug):
    moved = dataclasses.replace(hug, buoyancy_engine=dataclasses.replace(
        hug.buoyancy_engine, lever_arm_m=0.4))
    assert hug.buoyancy_engine.lever_arm_m == 0.0  # the default: at the CB
    np.testing.assert_array_equal(forces(moved, 0.2, 0.3, 0.0), forces(hug, 0.2, 0.3, 0.0))
