"""The compiled integration path against the scipy path, and the RK4 option's order."""

import math

import numpy as np
import pytest

from hugsim import GliderModel, Inputs, Schedule, depth_reached, load_vehicle, simulate
from hugsim.analysis import trim_glide

GLIDE = Inputs(mass_shift=Schedule.piecewise_constant([0, 150], [0.15, -0.15]),
               buoyancy_change=Schedule.piecewise_constant([0, 150], [-1.0, 1.0]))


@pytest.mark.parametrize("kind", ["longitudinal", "6dof"])
def test_compiled_takes_the_steps_of_scipys_rk45(request, kind):
    """Same tableau, step control and initial step: the same steps, states to roundoff."""
    model = request.getfixturevalue("hug_long" if kind == "longitudinal" else "hug_6dof")
    inputs = Inputs(GLIDE.schedules, thrust=0.5, elevator=math.radians(5))
    a = simulate(model, inputs, 300.0, backend="compiled")
    b = simulate(model, inputs, 300.0, backend="scipy")
    assert a.solver["n_steps"] == b.solver["n_steps"]
    assert a.solver["nfev"] == b.solver["nfev"]
    np.testing.assert_allclose(a.states, b.states, rtol=0, atol=1e-9)


def test_compiled_event_matches_scipy(hug_long):
    a = simulate(hug_long, GLIDE, 300.0, events=[depth_reached(5.0)], backend="compiled")
    b = simulate(hug_long, GLIDE, 300.0, events=[depth_reached(5.0)], backend="scipy")
    assert a.status == b.status == "event"
    assert a.t_final == pytest.approx(b.t_final, abs=1e-8)
    assert a.x_final[1] == pytest.approx(5.0, abs=1e-9)


def test_rk4_is_fourth_order():
    """Halving the step divides the error against a tight reference by 2^4.

    On the Graver glider, whose right-hand side is smooth along the run (angle-of-attack
    lift and drag, linear rotational damping): the a|a| drag terms of hug-consistent are
    only C^1 where a state crosses zero, which costs any fourth-order method its order.
    """
    model = GliderModel(load_vehicle("graver2005-slocum"), "longitudinal")
    op = trim_glide(model, -25.0, 0.3)
    commands = dict(zip(model.input_names, op.u, strict=True))
    commands["buoyancy_change"] *= 1.5
    commands["mass_shift"] *= 0.5
    inputs = Inputs(commands)
    ref = simulate(model, inputs, 200.0, op.x, dt_s=1.0, method="DOP853", rtol=1e-13,
                   atol=1e-15, backend="scipy").states
    errors = []
    for step in (0.05, 0.025, 0.0125):
        r = simulate(model, inputs, 200.0, op.x, dt_s=1.0, method="RK4", max_step=step)
        assert r.solver["method"] == "RK4" and r.status == "completed"
        errors.append(np.max(np.abs(r.states - ref)))
    ratios = [errors[0] / errors[1], errors[1] / errors[2]]
    assert all(14 < q < 19 for q in ratios), (errors, ratios)


def test_rk4_needs_a_step_and_the_compiled_backend(hug_long):
    with pytest.raises(ValueError, match="max_step"):
        simulate(hug_long, GLIDE, 10.0, method="RK4")
    with pytest.raises(ValueError, match="compiled"):
        simulate(hug_long, GLIDE, 10.0, method="RK4", max_step=0.1, backend="scipy")


def test_dormand_prince_tableau_is_scipys():
    """The compiled path's tableau and dense-output matrix equal scipy's RK45 entry by entry
    (the constants are written as exact fractions in hugsim.core.tableaus)."""
    from scipy.integrate import RK45

    from hugsim.core.tableaus import DORMAND_PRINCE_54 as DP
    for mine, ref in ((DP.a[:, :5], RK45.A), (DP.b, RK45.B), (DP.c, RK45.C), (DP.e, RK45.E),
                      (DP.p, RK45.P)):
        assert np.array_equal(mine, ref)
    assert not DP.a[:, 5].any() and DP.error_order == RK45.error_estimator_order
