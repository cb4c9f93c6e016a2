"""LQR designed on the linearization, verified sampled on the nonlinear model."""

import math

import numpy as np
import pytest

from hugsim.analysis import linearize, trim_level_flight
from hugsim.control import LQR, simulate_sampled

STATES = ["z", "theta", "u", "w", "q"]
DEV = {"z": 0.1, "theta": math.radians(5), "u": 0.05, "w": 0.05, "q": math.radians(2)}
CMD = {"elevator": math.radians(10), "thrust": 0.2}


@pytest.fixture(scope="module")
def design(hug_long):
    op = trim_level_flight(hug_long, 0.7)
    return op, LQR.design(linearize(op), STATES, ["elevator", "thrust"], DEV, CMD)


def test_design_stabilises_the_linear_model(design):
    op, ctrl = design
    assert np.all(ctrl.closed_loop_eigenvalues.real < 0)
    # at the trim the law commands the trim inputs
    c = ctrl.commands(op.x)
    assert c["thrust"] == pytest.approx(op.input("thrust"), abs=1e-12)
    assert c["elevator"] == pytest.approx(op.input("elevator"), abs=1e-12)


def test_holds_depth_through_a_1_N_buoyancy_loss(hug_long, design):
    """ACCEPTANCE (missions issue): the LQR depth/pitch controller holds depth within 0.5 m
    through a 1 N buoyancy disturbance in the nonlinear model (sampled at 5 Hz)."""
    op, ctrl = design

    def law(t, x, dt):
        return dict(ctrl.commands(x), buoyancy_change=-1.0 if t >= 50.0 else 0.0)

    t, xs, us, outcome = simulate_sampled(hug_long, law, 250.0, op.x, sample_s=0.2)
    z = xs[:, hug_long.state_names.index("z")]
    assert outcome.status == "completed"
    assert np.max(np.abs(z)) < 0.5
    thrust = us[:, hug_long.input_names.index("thrust")]
    assert np.all((thrust >= 0.0) & (thrust <= 1.0))  # commands clipped to the limits


def test_design_errors(design, hug_long):
    op, _ = design
    lin = linearize(op)
    with pytest.raises(ValueError, match="max_deviation"):
        LQR.design(lin, STATES, ["elevator"], {"z": 0.1}, CMD)
    with pytest.raises(ValueError, match="max_command"):
        LQR.design(lin, STATES, ["elevator", "rudder"], DEV, CMD)
