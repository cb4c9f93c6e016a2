"""The linear range: compare_step and linear_range against independent paths and physics.

Independent references: python-control's forced_response for the linear step response; the
scaling laws of the model's nonlinearities for the nonlinear one (the mismatch that the
q|q| pitch damping causes is proportional to M_qq |du|; the along-track position moves only
at second order when a pitch input tilts the path); the longitudinal model as the
restriction of the 6-DOF one.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import hugsim
import hugsim.analysis.validity as validity
from hugsim.analysis import linearize, trim_level_flight
from hugsim.analysis.validity import (
    compare_step,
    format_linear_ranges,
    linear_range,
)
from hugsim.model import GliderModel

LONG = ("x", "z", "theta", "u", "w", "q")


def _travel(op, name):
    lo, hi = op.model.input_limits()[name]
    return hi - lo


def test_linear_response_is_the_exact_step_response(control, points):
    """The linear part equals python-control's forced response of the same (A, B)."""
    op = points("hug-level-0.79-elevator")
    du = 0.01 * _travel(op, "elevator")
    cmp = compare_step(op, "elevator", du)
    lin = linearize(op)
    sys = lin.subsystem(inputs=["elevator"]).to_statespace()
    ref = control.forced_response(sys, T=cmp.t, U=np.full(cmp.t.size, du)).outputs
    assert cmp.t[-1] == 200.0 and cmp.t.size == 201
    scale = np.max(np.abs(ref), axis=1)
    assert np.max(np.abs(cmp.linear - ref.T) / scale) < 1e-6


def test_mismatch_definition_and_first_order_growth(points):
    """mismatch() is max|lin - nl| / max|nl| per state, and for the pitch states it grows in
    proportion to the step (the q|q| term's effect is M_qq q|q| ~ |du| du)."""
    op = points("hug-level-0.79-elevator")
    big = compare_step(op, "elevator", 0.01 * _travel(op, "elevator"))
    small = compare_step(op, "elevator", 0.001 * _travel(op, "elevator"))
    k = op.model.state_names.index("q")
    by_hand = (np.max(np.abs(big.linear[:, k] - big.nonlinear[:, k]))
               / np.max(np.abs(big.nonlinear[:, k])))
    assert big.mismatch()["q"] == pytest.approx(by_hand, rel=1e-12)
    for s in ("theta", "w", "q"):
        assert big.mismatch()[s] / small.mismatch()[s] == pytest.approx(10, rel=0.1)


def test_search_brackets_the_tolerance(points):
    """At the fraction found a state agrees within the tolerance; 3 % above it, it does not."""
    op = points("hug-level-0.79-elevator")
    rng = linear_range(op, "elevator")
    travel = _travel(op, "elevator")
    for s in ("theta", "w", "q"):
        f = rng.fractions[s]
        assert 0 < f < rng.max_fraction
        worst_at = max(compare_step(op, "elevator", sign * f * travel).mismatch()[s]
                       for sign in (1, -1))
        worst_above = max(compare_step(op, "elevator", sign * 1.03 * f * travel).mismatch()[s]
                          for sign in (1, -1))
        assert worst_at <= 0.02 < worst_above
    assert rng.step("q") == pytest.approx(rng.fractions["q"] * travel)
    assert rng.overall(["theta", "w", "q"]) == min(rng.fractions[s] for s in ("theta", "w", "q"))


@pytest.fixture(scope="module")
def elevator_ranges(vehicle_variant):
    """The elevator's linear range at 0.79 m/s level flight for M_qq = -63, -126, -252, 0."""
    out = {}
    for m_qq in (-63.0, -126.0, -252.0, 0.0):
        vehicle = vehicle_variant("hug-consistent", {("damping", "M_qq"): str(m_qq)})
        op = trim_level_flight(GliderModel(vehicle, "longitudinal"), 0.79)
        out[m_qq] = linear_range(op, "elevator")
    return out


def test_pitch_damping_q_abs_q_sets_the_elevator_range(elevator_ranges):
    """The mismatch is ~ M_qq |du| (first order in the perturbation of the q|q| term), so
    halving M_qq doubles the range of theta, w and q; without it they agree to 5 % of the
    travel (where the model's other nonlinearities take over)."""
    for s in ("theta", "w", "q"):
        f = {m: r.fractions[s] for m, r in elevator_ranges.items()}
        assert f[-63.0] / f[-126.0] == pytest.approx(2, rel=0.12)
        assert f[-126.0] / f[-252.0] == pytest.approx(2, rel=0.12)
        assert f[0.0] > 0.05 > 5 * f[-126.0]


def test_along_track_position_is_a_second_order_response(points):
    """Tilting the path by d_gamma shortens the track by V t d_gamma^2 / 2: x's deviation is
    even in the step and quadratic in it, so no linear model predicts it (range 0)."""
    op = points("hug-level-0.79-elevator")
    travel = _travel(op, "elevator")
    k = op.model.state_names.index("x")
    peak = {}
    for f in (0.001, 0.01):
        plus = compare_step(op, "elevator", f * travel).nonlinear[:, k]
        minus = compare_step(op, "elevator", -f * travel).nonlinear[:, k]
        assert np.max(np.abs(plus - minus)) < 0.05 * np.max(np.abs(plus + minus))
        peak[f] = np.max(np.abs(plus))
    assert peak[0.01] / peak[0.001] == pytest.approx(100, rel=0.05)
    assert linear_range(op, "elevator").fractions["x"] == 0.0


def test_six_dof_restricts_to_the_longitudinal_ranges(points):
    """At the same level trim the 6-DOF model gives the longitudinal ranges of the pitch
    plane's states and moves none of the lateral ones by a longitudinal input."""
    long = linear_range(points("hug-level-0.79-elevator"), "mass_shift")
    six = linear_range(points("hug-level-6dof"), "mass_shift")
    for s in LONG:
        if long.fractions[s] == 0:
            assert six.fractions[s] == 0
        else:
            assert six.fractions[s] == pytest.approx(long.fractions[s], rel=0.02)
    for s in ("y", "phi", "psi", "v", "p", "r"):
        assert six.fractions[s] is None


def test_thrust_range_uses_the_room_left(points):
    """The level trim needs thrust 0.9999: steps up beyond 0.01 % of the travel are not
    possible, so larger fractions are tried downwards only, up to the whole travel."""
    op = points("hug-level-0.79-elevator")
    rng = linear_range(op, "thrust")
    assert rng.max_fraction == pytest.approx(op.input("thrust"))
    assert all(0.01 < rng.fractions[s] < rng.max_fraction for s in LONG)


def test_table_format(points):
    op = points("hug-level-0.79-elevator")
    text = format_linear_ranges([linear_range(op, "buoyancy_change"),
                                 linear_range(op, "elevator")])
    lines = text.splitlines()
    assert "within 2 % over 200 s" in lines[0]
    assert lines[1].split() == ["input", "travel", *LONG]
    buoy, elev = lines[2].split(), lines[3].split()
    assert buoy[:3] == ["buoyancy_change", "2", "N"] and buoy[3] == "<0.001"
    assert buoy[4] == ">=50"  # depth agrees up to the whole 1 N left from neutral
    assert elev[:3] == ["elevator", "40", "deg"]
    assert 0.1 < float(elev[-1]) < 1  # q


@pytest.mark.parametrize("call, message", [
    (lambda op: compare_step(op, "flaps", 0.1), "'flaps' is not one of the model's inputs"),
    (lambda op: compare_step(op, "elevator", 0.0), "must be nonzero"),
    (lambda op: compare_step(op, "elevator", math.radians(25)), "within its travel"),
    (lambda op: compare_step(op, "elevator", 0.01, t_end_s=-1), "t_end_s = -1"),
    (lambda op: compare_step(op, "elevator", 0.01, dt_s=500), "dt_s = 500"),
    (lambda op: linear_range(op, "rudder"), "'rudder' has no travel"),
    (lambda op: linear_range(op, "elevator", tolerance=2), "tolerance = 2"),
    (lambda op: linear_range(op, "elevator", min_fraction=0), "min_fraction = 0"),
])
def test_bad_arguments(points, call, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(")):
        call(points("hug-level-0.79-elevator"))


def test_cli_prints_the_linear_range(cli):
    code, out, err = cli("linearize", "hug-consistent", "--at", "level:0.79", "--validity",
                         "--validity-tolerance", "5", "--validity-horizon", "100")
    assert code == 0, err
    table = out[out.index("linear range:"):].splitlines()
    assert "within 5 % over 100 s" in table[0]
    assert [line.split()[0] for line in table[2:]] == ["buoyancy_change", "mass_shift",
                                                       "elevator", "thrust"]


@pytest.mark.parametrize("flag, value, message", [
    ("--validity-tolerance", "0", "--validity-tolerance 0: must be a percentage"),
    ("--validity-horizon", "0.5", "--validity-horizon 0.5: must be at least 1 s"),
])
def test_cli_rejects_bad_validity_options(cli, flag, value, message):
    code, out, err = cli("linearize", "hug-consistent", "--at", "level:0.79", "--validity",
                         flag, value)
    assert code == 2 and message in err


def test_a_step_that_diverges_fails_every_state(points, monkeypatch):
    """Steps beyond a threshold are made to 'diverge': every responding state's range ends
    below it, and a state no step moves stays None."""
    op = points("hug-level-6dof")
    travel = _travel(op, "thrust")
    k = op.model.input_names.index("thrust")
    real = validity.simulate

    def fake(model, inputs, *args, **kwargs):
        result = real(model, inputs, *args, **kwargs)
        if abs(inputs.evaluate([0.0])[0][k] - op.u[k]) > 0.02 * travel:
            result = dataclasses.replace(result, outcome=hugsim.Outcome(
                hugsim.StopReason.SPEED, result.t_final, result.t_final, state="u", value=11.0,
                bound=10.0))
        return result

    monkeypatch.setattr(validity, "simulate", fake)
    with pytest.raises(validity.StepRunStopped, match="diverged"):
        compare_step(op, "thrust", -0.05 * travel)
    rng = linear_range(op, "thrust")
    for s in LONG:
        assert 0.01 < rng.fractions[s] <= 0.02
    for s in ("y", "phi", "psi", "v", "p", "r"):
        assert rng.fractions[s] is None
