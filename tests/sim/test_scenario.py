"""Scenarios: the built-ins, the paper's acceptance numbers, overrides and file errors."""

from __future__ import annotations

import dataclasses
import math
import textwrap

import numpy as np
import pytest

from hugsim import UnphysicalVehicleError, UnphysicalVehicleWarning, load_vehicle
from hugsim.inputs import InputLimitError, inputs_from_table
from hugsim.model import MODEL_KINDS, STATE_NAMES_6DOF, GliderModel
from hugsim.scenario import (
    OutputOptions,
    ScenarioError,
    load_scenario,
    run_scenario,
    scenario_from_dict,
    scenario_names,
)

BUILT_INS = ("paper-3.4", "paper-glide", "paper-thruster")
LONG_IN_6DOF = [STATE_NAMES_6DOF.index(n) for n in ("x", "z", "theta", "u", "w", "q")]
LATERAL_IN_6DOF = [STATE_NAMES_6DOF.index(n) for n in ("y", "phi", "psi", "v", "p", "r")]


# ------------------------------------------------------------------------ built-ins


def test_builtin_names():
    assert set(BUILT_INS) <= set(scenario_names())


@pytest.mark.parametrize("name", BUILT_INS)
def test_every_builtin_loads_and_is_within_the_limits(name, hug):
    s = load_scenario(name)
    assert s.name == name
    assert s.kind in MODEL_KINDS and s.duration_s > 0
    assert s.source.endswith(f"{name}.toml")
    inputs = inputs_from_table(s.inputs, hug)
    inputs.check_limits(GliderModel(hug, s.kind))       # raises if not


def test_paper_3_4_is_section_3_4():
    """Section 3.4: delta_B = 1 N (sinking), main thruster 1, elevator 20 deg, 1000 s."""
    s = load_scenario("paper-3.4")
    assert s.inputs == {"buoyancy_change_N": -1.0, "thrust": 1.0, "elevator_deg": 20.0}
    assert s.duration_s == 1000.0
    assert s.kind == "longitudinal"
    assert s.initial_state == {}                  # from rest
    inputs = inputs_from_table(s.inputs, load_vehicle("hug-consistent"))
    u = inputs.evaluate([0.0, 999.0])
    assert np.all(u[:, 2] == pytest.approx(math.radians(20.0), rel=1e-15))
    assert np.all(u[:, 0] == -1.0) and np.all(u[:, 4] == 1.0)


def test_paper_thruster_is_paper_3_4_with_the_elevator_at_zero():
    a, b = load_scenario("paper-3.4"), load_scenario("paper-thruster")
    assert b.inputs == {**a.inputs, "elevator_deg": 0.0}
    assert (a.duration_s, a.kind, a.vehicle) == (b.duration_s, b.kind, b.vehicle)


def test_paper_glide_alternates_mass_and_buoyancy():
    s = load_scenario("paper-glide")
    mass, buoy = s.inputs["mass_shift_m"], s.inputs["buoyancy_change_N"]
    assert mass["times_s"] == buoy["times_s"]
    assert mass.get("interpolation", "previous") == buoy.get("interpolation", "previous") \
        == "previous"
    assert s.inputs.get("thrust", 0.0) == 0.0
    m, b = np.array(mass["values"]), np.array(buoy["values"])
    assert len(m) >= 2
    assert np.all(np.abs(m) == 0.15)
    assert np.all(np.sign(m) == -np.sign(b)) and np.all(np.abs(b) == 1.0)
    assert np.all(m[1:] == -m[:-1])                    # alternating
    assert m[0] > 0                                    # the first leg is a dive
    assert s.duration_s == pytest.approx(len(m) * np.diff(mass["times_s"])[0])


def test_unknown_builtin_lists_the_builtins():
    with pytest.raises(ScenarioError) as err:
        load_scenario("paper-9.9")
    for name in BUILT_INS:
        assert name in str(err.value)


# ------------------------------------------------------------- acceptance numbers


def test_paper_thruster_reaches_the_terminal_surge_speed(surge):
    r = run_scenario("paper-thruster")
    assert r.status == "completed" and r.t_final == 1000.0
    s = r.summary()
    assert s["valid"] is True
    assert s["max_surge_speed_ms"] == pytest.approx(surge["V"], rel=0.01)
    assert s["max_surge_speed_ms"] == pytest.approx(0.79, rel=0.01)     # the paper's number


def test_paper_3_4_on_the_printed_vehicle_diverges():
    with pytest.warns(UnphysicalVehicleWarning):
        r = run_scenario("paper-3.4", vehicle="latifah2023-printed", allow_unphysical=True)
    assert r.status == "diverged" and not r.ok
    assert r.t_final < 1000.0
    assert r.vehicle.name == "latifah2023-printed"
    assert r.summary()["valid"] is False


def test_paper_3_4_with_the_printed_signs_diverges():
    with pytest.warns(UnphysicalVehicleWarning):
        r = run_scenario("paper-3.4", vehicle="latifah2023-printed", allow_unphysical=True,
                         signs="eq13-printed")
    assert r.status == "diverged" and not r.ok
    assert r.vehicle.equations.coriolis == r.vehicle.equations.restoring == "eq13-printed"


def test_printed_signs_need_allow_unphysical():
    with pytest.raises(ScenarioError, match="allow_unphysical"):
        run_scenario("paper-3.4", signs="eq13-printed")


def test_unknown_signs():
    with pytest.raises(ScenarioError, match="signs"):
        run_scenario("paper-3.4", signs="newton", allow_unphysical=True)


def test_printed_vehicle_needs_allow_unphysical():
    with pytest.raises(UnphysicalVehicleError):
        run_scenario("paper-3.4", vehicle="latifah2023-printed")


def test_6dof_run_matches_the_longitudinal_one():
    s = load_scenario("paper-thruster")
    s = dataclasses.replace(s, output=OutputOptions(dt_s=0.5))
    lon = run_scenario(s, duration_s=300.0)
    six = run_scenario(s, duration_s=300.0, kind="6dof")
    assert lon.model.kind == "longitudinal" and six.model.kind == "6dof"
    assert lon.status == six.status == "completed"
    np.testing.assert_array_equal(six.t, lon.t)
    np.testing.assert_allclose(six.states[:, LONG_IN_6DOF], lon.states, rtol=0, atol=1e-6)
    assert np.array_equal(six.states[:, LATERAL_IN_6DOF],
                          np.zeros((len(six.t), len(LATERAL_IN_6DOF))))
    np.testing.assert_array_equal(six.inputs, lon.inputs)


def test_overrides_and_initial_state(tmp_path):
    path = tmp_path / "start-deep.toml"
    path.write_text(textwrap.dedent("""
        [scenario]
        name = "start-deep"
        vehicle = "hug-consistent"
        duration_s = 500.0

        [initial_state]
        z_m = 10.0
        theta_deg = 5.0
        u_ms = 0.2

        [inputs]
        bladder_volume_L = 0.1

        [output]
        dt_s = 1.0

        [stop]
        surface = true
    """))
    r = run_scenario(path, duration_s=400.0)
    x0 = r.states[0]
    assert x0.tolist() == [0.0, 10.0, pytest.approx(math.radians(5.0), rel=1e-15), 0.2, 0.0,
                           0.0]
    # 0.1 L -> +0.98 N buoyant: it rises and the [stop] surface event ends the run
    assert r.inputs[0, 0] == pytest.approx(0.98, rel=1e-12)
    assert r.status == "event" and "surfaced" in r.event_times
    assert r.x_final[1] == pytest.approx(0.0, abs=1e-6)
    assert r.t_final < 400.0
    assert r.scenario.duration_s == 400.0


def test_stop_depth():
    data = {"scenario": {"name": "sink", "vehicle": "hug-consistent", "duration_s": 1000.0},
            "inputs": {"buoyancy_change_N": -1.0}, "output": {"dt_s": 1.0},
            "stop": {"depth_m": 3.0}}
    r = run_scenario(scenario_from_dict(data))
    assert r.status == "event"
    assert r.x_final[1] == pytest.approx(3.0, abs=1e-6)


# ------------------------------------------------------------------- file errors

GOOD = """\
[scenario]
name = "t"
vehicle = "hug-consistent"
model = "longitudinal"
duration_s = 10.0

[inputs]
thrust = 0.5
"""


@pytest.mark.parametrize(
    ("edit", "field"),
    [
        (lambda t: t + "\n[foo]\nbar = 1\n", "[foo]"),
        (lambda t: t.replace('model = "longitudinal"', 'model = "longitudinal"\nspeed = 1'),
         "scenario.speed"),
        (lambda t: t + "\n[solver]\ntolerance = 1e-3\n", "solver.tolerance"),
        (lambda t: t + "\n[output]\nfigure = false\n", "output.figure"),
        (lambda t: t.replace('"longitudinal"', '"foo"'), "scenario.model"),
        (lambda t: t.replace("duration_s = 10.0", "duration_s = -1"), "scenario.duration_s"),
        (lambda t: t.replace("duration_s = 10.0", 'duration_s = "10"'),
         "scenario.duration_s"),
        (lambda t: t.replace('vehicle = "hug-consistent"\n', ""), "scenario.vehicle"),
        (lambda t: t + "flaps_deg = 3.0\n", "inputs.flaps_deg"),
        (lambda t: t + "\n[initial_state]\nspeed_ms = 1.0\n", "initial_state.speed_ms"),
        (lambda t: t + "\n[initial_state]\nz_m = true\n", "initial_state.z_m"),
        (lambda t: t + "\n[solver]\nmethod = \"Euler\"\n", "solver.method"),
        (lambda t: t + "\n[solver]\nrtol = \"tight\"\n", "solver.rtol"),
        (lambda t: t + "\n[solver]\natol = 0.0\n", "solver.atol"),
        (lambda t: t + "\n[output]\ndt_s = 0.0\n", "output.dt_s"),
        (lambda t: t + "\n[output]\ndt_s = 20.0\n", "output.dt_s"),
        (lambda t: t + "\n[stop]\ndepth_m = -5.0\n", "stop.depth_m"),
        (lambda t: t + "\n[stop]\nsurface = 1\n", "stop.surface"),
        (lambda t: t + "\n[inputs\n", "TOML"),
    ],
    ids=["unknown-section", "unknown-field", "unknown-solver-field", "unknown-output-field",
         "bad-model", "negative-duration", "string-duration", "missing-vehicle",
         "unknown-input", "unknown-initial-state", "bool-initial-state", "bad-method",
         "string-rtol", "zero-atol", "zero-dt", "dt-longer-than-run", "negative-stop-depth",
         "int-surface", "bad-toml"],
)
def test_bad_scenario_files_name_the_field(tmp_path, edit, field):
    path = tmp_path / "bad.toml"
    path.write_text(edit(GOOD))
    with pytest.raises(ScenarioError) as err:
        load_scenario(path)
    assert field in str(err.value)
    assert str(path) in str(err.value)             # and where


def test_good_file_loads(tmp_path):
    path = tmp_path / "good.toml"
    path.write_text(GOOD)
    s = load_scenario(path)
    assert (s.name, s.vehicle, s.kind, s.duration_s) == ("t", "hug-consistent",
                                                          "longitudinal", 10.0)


def test_lateral_initial_state_on_the_longitudinal_model(tmp_path):
    path = tmp_path / "lateral.toml"
    path.write_text(GOOD + "\n[initial_state]\nv_ms = 1.0\n")
    s = load_scenario(path)                         # a 6-DOF run could use it
    with pytest.raises(ScenarioError) as err:
        run_scenario(s)
    assert "initial_state.v_ms" in str(err.value) and "longitudinal" in str(err.value)
    r = run_scenario(s, kind="6dof", duration_s=1.0)
    assert r.states[0, STATE_NAMES_6DOF.index("v")] == 1.0
    # a zero lateral state is harmless on the longitudinal model
    path.write_text(GOOD + "\n[initial_state]\nv_ms = 0.0\n")
    assert run_scenario(path).status == "completed"


def test_bad_schedule_table_names_the_input(tmp_path):
    path = tmp_path / "sched.toml"
    path.write_text(GOOD + 'elevator_deg = { times_s = [0, 5], value = [0, 10] }\n')
    with pytest.raises(ValueError) as err:
        run_scenario(path)
    assert "elevator_deg" in str(err.value)


def test_command_outside_the_limits(tmp_path):
    path = tmp_path / "limits.toml"
    path.write_text(GOOD + "elevator_deg = 30.0\n")
    with pytest.raises(InputLimitError) as err:
        run_scenario(path)
    assert "elevator.min_deg/max_deg" in str(err.value) and "30 deg" in str(err.value)


@pytest.mark.parametrize(("option", "value", "named"), [
    ("duration_s", -5.0, "duration"), ("duration_s", 0.0, "duration"),
    ("kind", "2d", "scenario.model = '2d'")])  # the model kind's key in scenario files
def test_bad_overrides(option, value, named):
    with pytest.raises(ScenarioError, match=named):
        run_scenario("paper-thruster", **{option: value})


@pytest.mark.parametrize("key", ["actuators", "free_surface"])
def test_model_options_must_be_booleans(key):
    data = {"scenario": {"name": "x", "vehicle": "hug-consistent", key: 1}}
    with pytest.raises(ScenarioError, match=f"scenario.{key} = 1 must be true or false"):
        scenario_from_dict(data)


def test_scenario_with_actuators_starts_them_at_rest():
    """With actuator dynamics the bladder starts at zero and ramps to the scenario's
    -1 N at the pump's rate (0.098 N/s at the surface for the preset's defaults)."""
    res = run_scenario("paper-thruster", actuators=True, duration_s=5.0)
    assert res.model.actuators and not res.model.free_surface
    b = res.actuator("buoyancy_change")
    assert b[0] == 0.0
    rate = 1000.0 * 9.8 * 0.01e-3  # rho g x 10 mL/s, below the power limit at the surface
    k = np.searchsorted(res.t, 2.0)
    assert b[k] == pytest.approx(-rate * res.t[k], rel=0.05)


def test_scenario_current():
    """scenario.current_ms (and run_scenario's override) carry the vehicle along: the
    positions are the still-water run's plus current * t, nothing else changes."""
    data = {"scenario": {"name": "drift", "vehicle": "hug-consistent", "model": "6dof",
                         "duration_s": 50.0, "current_ms": [0.1, -0.2, 0.0]},
            "inputs": {"thrust": 0.5}, "output": {"dt_s": 5.0}}
    moving = run_scenario(scenario_from_dict(data))
    still = run_scenario(scenario_from_dict(data), current_ms=(0.0, 0.0, 0.0))
    assert moving.model.current_ms == (0.1, -0.2, 0.0)
    assert moving.summary()["current_ms"] == [0.1, -0.2, 0.0]
    np.testing.assert_allclose(moving.state("y") - still.state("y"), -0.2 * moving.t,
                               atol=1e-9)
    np.testing.assert_allclose(moving.state("u"), still.state("u"), atol=1e-12)


@pytest.mark.parametrize("value, message", [
    ([0.1, 0.0], "scenario.current_ms = \\[0.1, 0.0\\]: must be three finite numbers"),
    ([0.1, 0.3, 0.0], "takes no east component"),
    ([True, 0, 0], "must be three finite numbers"),
])
def test_bad_scenario_current(value, message):
    data = {"scenario": {"name": "x", "vehicle": "hug-consistent", "current_ms": value}}
    with pytest.raises(ScenarioError, match=message):
        scenario_from_dict(data)
