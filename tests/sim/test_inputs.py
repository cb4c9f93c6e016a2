"""Input schedules, their compiled evaluator, scenario-file units and actuator limits."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hugsim import GliderModel, InputLimitError, Inputs, Schedule
from hugsim.core.schedule import evaluate_schedules
from hugsim.inputs import FILE_INPUTS, inputs_from_table
from hugsim.model import INPUT_NAMES

# ------------------------------------------------------------------------------ Schedule

KNOTS, VALUES = (10.0, 20.0, 30.0), (1.0, -2.0, 5.0)


def test_previous_is_right_continuous_and_holds_the_end_values():
    s = Schedule(KNOTS, VALUES)  # "previous" is the default
    assert s.interpolation == "previous"
    t = [-100.0, 0.0, 9.999, 10.0, 15.0, 19.999999, 20.0, 25.0, 29.99, 30.0, 31.0, 1e9]
    expected = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, -2.0, -2.0, -2.0, 5.0, 5.0, 5.0]
    assert np.array_equal(s(t), expected)
    # exactly at a knot: the new value (right-continuous), scalar call too
    assert float(s(20.0)) == -2.0
    assert float(s(np.nextafter(20.0, 0.0))) == 1.0


def test_linear_hand_values():
    s = Schedule.piecewise_linear(KNOTS, VALUES)
    t = [-5.0, 10.0, 12.5, 17.5, 20.0, 27.5, 30.0, 40.0]
    # before the first knot and after the last: the end values
    expected = [1.0, 1.0, 1.0 + 0.25 * (-3.0), 1.0 + 0.75 * (-3.0), -2.0, -2.0 + 0.75 * 7.0,
                5.0, 5.0]
    np.testing.assert_allclose(s(t), expected, rtol=0, atol=1e-15)


def test_constant_and_map():
    s = Schedule.constant(0.25)
    assert np.array_equal(s([-1.0, 0.0, 1e6]), [0.25, 0.25, 0.25])
    deg = Schedule.piecewise_linear([0, 10], [0.0, 20.0]).map(math.radians)
    assert deg.interpolation == "linear"
    assert deg.times_s == (0.0, 10.0)
    assert float(deg(5.0)) == pytest.approx(math.radians(10.0), rel=1e-15)
    assert deg.extremes == (0.0, pytest.approx(math.radians(20.0)))


@pytest.mark.parametrize(
    ("times", "values", "interp", "fields"),
    [
        ((0.0, 5.0, 5.0), (1.0, 2.0, 3.0), "previous", ["times_s", "strictly increasing"]),
        ((0.0, 5.0, 2.0), (1.0, 2.0, 3.0), "linear", ["times_s", "strictly increasing"]),
        ((0.0, 1.0), (1.0, 2.0, 3.0), "previous", ["times_s", "values", "equal length"]),
        ((), (), "previous", ["times_s", "values", "non-empty"]),
        ((0.0, 1.0), (1.0, 2.0), "cubic", ["interpolation", "cubic"]),
        ((0.0, math.nan), (1.0, 2.0), "previous", ["times_s", "finite"]),
        ((0.0, 1.0), (1.0, math.inf), "previous", ["values", "finite"]),
    ],
    ids=["repeated-time", "decreasing-time", "unequal-lengths", "empty", "unknown-interp",
         "nan-time", "inf-value"],
)
def test_schedule_errors_name_the_field(times, values, interp, fields):
    with pytest.raises(ValueError) as err:
        Schedule(times, values, interp)
    for word in fields:
        assert word in str(err.value)


# ---------------------------------------------------------------------------- Inputs


def test_inputs_unknown_name_and_zero_defaults():
    with pytest.raises(ValueError, match="flaps"):
        Inputs(flaps=1.0)
    u = Inputs(thrust=0.5).evaluate([0.0, 7.0])
    assert u.shape == (2, len(INPUT_NAMES))
    expected = np.zeros(len(INPUT_NAMES))
    expected[INPUT_NAMES.index("thrust")] = 0.5
    assert np.array_equal(u, [expected, expected])


def test_breakpoints_are_the_knots_of_non_constant_schedules():
    inputs = Inputs(thrust=Schedule.piecewise_constant([0, 50, 80], [0, 1, 0.5]),
                    elevator=Schedule.piecewise_linear([20, 80], [0, 0.1]),
                    buoyancy_change=-1.0)
    assert np.array_equal(inputs.breakpoints(), [0.0, 20.0, 50.0, 80.0])


def _mixed_inputs():
    return Inputs(
        buoyancy_change=Schedule.piecewise_constant([0.0, 100.0, 250.0], [-1.0, 1.0, -0.5]),
        mass_shift=Schedule.piecewise_linear([-10.0, 50.0, 60.0, 300.0], [0.1, -0.1, 0.05, 0.0]),
        elevator=Schedule.piecewise_linear([5.0], [0.2]),            # one knot: constant
        rudder=Schedule.piecewise_constant([20.0, 40.0], [0.1, -0.1]),
        thrust=0.7,
        bow_thrust=Schedule.piecewise_linear([0.0, 1.0, 2.0, 3.0], [0.0, 1.0, -1.0, 0.5]),
    )


def test_compiled_evaluator_agrees_with_inputs_evaluate():
    inputs = _mixed_inputs()
    packed = inputs.pack()
    times, offsets = packed.times, packed.offsets
    assert offsets.shape == (len(INPUT_NAMES) + 1,) and offsets[-1] == times.size
    rng = np.random.default_rng(20231)
    knots = np.concatenate([s.times_s for s in inputs.schedules.values()])
    ts = np.concatenate([rng.uniform(-50.0, 400.0, 400), rng.uniform(0.0, 3.0, 100), knots,
                         np.nextafter(knots, -np.inf), [-1e9, 1e9]])
    out = np.empty(len(INPUT_NAMES))
    expected = inputs.evaluate(ts)
    for k, t in enumerate(ts):
        evaluate_schedules(t, t, packed, out)
        np.testing.assert_allclose(out, expected[k], rtol=0, atol=1e-15,
                                   err_msg=f"t = {t!r}")


def test_compiled_evaluator_holds_previous_channels_at_t_hold():
    """'previous' channels use t_hold (the interval midpoint), 'linear' ones use t."""
    inputs = _mixed_inputs()
    packed = inputs.pack()
    out = np.empty(len(INPUT_NAMES))
    # a stage exactly at the breakpoint t = 100 of the segment [60, 100]: hold = 80
    evaluate_schedules(100.0, 80.0, packed, out)
    assert out[INPUT_NAMES.index("buoyancy_change")] == -1.0    # not yet the new +1
    expected_shift = 0.05 + (100.0 - 60.0) / (300.0 - 60.0) * (0.0 - 0.05)
    assert out[INPUT_NAMES.index("mass_shift")] == pytest.approx(expected_shift, abs=1e-15)
    assert out[INPUT_NAMES.index("rudder")] == -0.1
    assert out[INPUT_NAMES.index("thrust")] == 0.7


# ------------------------------------------------------------------ inputs_from_table


def test_file_units_are_converted_to_si(hug):
    table = {
        "elevator_deg": {"times_s": [0, 100], "values": [0, 10], "interpolation": "linear"},
        "rudder_deg": -5.0,
        "mass_shift_m": 0.1,
        "thrust": 0.4,
        "stern_thrust_N": 1.5,
    }
    inputs = inputs_from_table(table, hug)
    sched = inputs.schedules
    assert sched["elevator"].interpolation == "linear"
    assert sched["elevator"].values == pytest.approx((0.0, 10.0 * math.pi / 180.0), rel=1e-15)
    assert float(sched["elevator"](50.0)) == pytest.approx(5.0 * math.pi / 180.0, rel=1e-14)
    assert sched["rudder"].values == pytest.approx((-5.0 * math.pi / 180.0,), rel=1e-15)
    assert sched["mass_shift"].values == (0.1,)
    assert sched["thrust"].values == (0.4,)
    assert sched["stern_thrust"].values == (1.5,)
    assert set(sched) == {"elevator", "rudder", "mass_shift", "thrust", "stern_thrust"}


def test_bladder_volume_is_converted_by_archimedes(hug):
    rho = hug.environment.water_density_kgm3
    g = hug.environment.gravity_ms2
    assert (rho, g) == (1000.0, 9.8)
    assert hug.buoyancy_engine.model == "archimedes"
    inputs = inputs_from_table(
        {"bladder_volume_L": {"times_s": [0, 10, 20], "values": [1.0, -0.5, 0.1]}}, hug)
    sched = inputs.schedules["buoyancy_change"]
    # Delta_B = rho g Delta_V: 1 L -> 1000 * 9.8 * 1e-3 = 9.8 N
    assert sched.values == pytest.approx((9.8, -4.9, 0.98), rel=1e-12)
    assert sched.interpolation == "previous"


def test_both_buoyancy_keys_is_an_error(hug):
    with pytest.raises(ValueError) as err:
        inputs_from_table({"buoyancy_change_N": -1.0, "bladder_volume_L": 0.1}, hug)
    assert "buoyancy_change_N" in str(err.value) and "bladder_volume_L" in str(err.value)


def test_unknown_input_key_is_named(hug):
    with pytest.raises(ValueError, match="flap_deg"):
        inputs_from_table({"thrust": 1.0, "flap_deg": 3.0}, hug)
    assert "flap_deg" not in FILE_INPUTS


@pytest.mark.parametrize(
    ("spec", "words"),
    [
        (True, ["elevator_deg", "True"]),
        ("10", ["elevator_deg", "'10'"]),
        ({"times_s": [0, 1], "values": [0, 1], "interp": "linear"}, ["elevator_deg", "interp"]),
        ({"times_s": [0, 1]}, ["elevator_deg", "values"]),
        ({"times_s": [1, 0], "values": [0, 1]}, ["elevator_deg", "times_s"]),
    ],
    ids=["bool", "string", "bad-key", "missing-values", "decreasing"],
)
def test_bad_schedule_specs_name_the_key(hug, spec, words):
    with pytest.raises(ValueError) as err:
        inputs_from_table({"elevator_deg": spec}, hug)
    for word in words:
        assert word in str(err.value)


# ---------------------------------------------------------------------- check_limits


def test_limits_of_hug_consistent_are_as_the_file_says(hug):
    assert (hug.elevator.min_deg, hug.elevator.max_deg) == (-20.0, 20.0)
    assert (hug.moving_mass.stroke_min_m, hug.moving_mass.stroke_max_m) == (-0.15, 0.15)


def test_elevator_beyond_its_limit(hug_long):
    with pytest.raises(InputLimitError) as err:
        Inputs(elevator=math.radians(25.0)).check_limits(hug_long)
    msg = str(err.value)
    assert "elevator" in msg
    assert "25 deg" in msg
    assert "elevator.min_deg/max_deg" in msg
    assert "[-20, 20] deg" in msg
    assert isinstance(err.value, ValueError)
    # at the limit it is accepted (also after the file's degree conversion)
    Inputs(elevator=math.radians(20.0)).check_limits(hug_long)
    Inputs(elevator=-math.radians(20.0)).check_limits(hug_long)


def test_limit_violation_at_a_later_knot_names_its_time(hug_long):
    sched = Schedule.piecewise_constant([0.0, 300.0], [0.0, math.radians(-21.0)])
    with pytest.raises(InputLimitError) as err:
        Inputs(elevator=sched).check_limits(hug_long)
    assert "-21 deg" in str(err.value) and "t = 300 s" in str(err.value)


def test_mass_shift_beyond_the_stroke(hug_long):
    with pytest.raises(InputLimitError) as err:
        Inputs(mass_shift=0.2).check_limits(hug_long)
    msg = str(err.value)
    assert "mass_shift" in msg and "0.2 m" in msg
    assert "moving_mass" in msg and "stroke_min_m/stroke_max_m" in msg
    assert "0.15" in msg
    Inputs(mass_shift=-0.15).check_limits(hug_long)


def test_buoyancy_change_beyond_max_change(hug_long):
    with pytest.raises(InputLimitError) as err:
        Inputs(buoyancy_change=-1.5).check_limits(hug_long)
    assert "buoyancy_change" in str(err.value) and "max_change_N" in str(err.value)


def test_thrust_fraction_beyond_one(hug_long):
    with pytest.raises(InputLimitError, match="thrust"):
        Inputs(thrust=1.01).check_limits(hug_long)
    with pytest.raises(InputLimitError, match="thrust"):
        Inputs(thrust=-0.1).check_limits(hug_long)


@pytest.mark.parametrize("name", ["rudder", "stern_thrust", "bow_thrust"])
def test_lateral_inputs_are_refused_by_the_longitudinal_model(hug, hug_long, name):
    inputs = Inputs({name: 0.05})
    with pytest.raises(InputLimitError) as err:
        inputs.check_limits(hug_long)
    assert name in str(err.value)
    assert "the longitudinal model has no lateral inputs" in str(err.value)
    # the same command is fine on the 6-DOF model
    inputs.check_limits(GliderModel(hug, "6dof"))
