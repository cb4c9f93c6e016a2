"""Mission plans: the trimmed set points of each leg, and infeasible targets as
MissionFileError naming the leg and the fields."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from hugsim.analysis import TrimError, trim_glide
from hugsim.mission.plan import LegPlan, MissionPlan, plan_mission
from hugsim.mission.spec import (
    DriftLeg,
    GlideLeg,
    MissionFileError,
    PropelledLeg,
    SurfaceLeg,
    load_mission,
)


@pytest.fixture(scope="module")
def survey_plan() -> MissionPlan:
    return plan_mission("hug-survey")


def flight_path_angle_deg(op) -> float:
    """gamma = theta - alpha, alpha = atan2(w, u), from the operating point's states."""
    alpha = math.atan2(op.state("w"), op.state("u"))
    return math.degrees(op.state("theta") - alpha)


def assert_within_limits(model, u):
    for name, value in zip(model.input_names, u, strict=True):
        lo, hi = model.input_limits()[name]
        assert lo - 1e-12 <= value <= hi + 1e-12, (name, value, lo, hi)


def test_plan_has_one_leg_plan_per_leg(survey_plan):
    mission = survey_plan.mission
    assert mission.name == "hug-survey"
    assert survey_plan.model.kind == "longitudinal"
    assert survey_plan.model.vehicle.name == "hug-consistent"
    assert [p.index for p in survey_plan.legs] == [1, 2, 3, 4]
    assert tuple(p.leg for p in survey_plan.legs) == mission.legs
    assert all(isinstance(p, LegPlan) for p in survey_plan.legs)


def test_glide_trims_fly_the_requested_angle_within_limits(survey_plan):
    glides = [p for p in survey_plan.legs if isinstance(p.leg, GlideLeg)]
    assert len(glides) == 2
    for plan in glides:
        leg = plan.leg
        assert plan.level is None and plan.commands is None
        for op, sign in ((plan.dive, -1.0), (plan.climb, 1.0)):
            assert flight_path_angle_deg(op) == pytest.approx(sign * leg.glide_angle_deg,
                                                              abs=1e-6)
            assert math.hypot(op.state("u"), op.state("w")) == pytest.approx(leg.speed_ms,
                                                                            rel=1e-9)
            assert_within_limits(survey_plan.model, op.u)
            assert op.input("thrust") == 0.0
            assert op.residual_norm <= 1e-9
        # a dive is heavy with the mass forward, a climb light with the mass aft
        assert plan.dive.input("buoyancy_change") < 0 < plan.climb.input("buoyancy_change")
        assert plan.dive.input("mass_shift") > 0 > plan.climb.input("mass_shift")


def test_survey_glides_trim_with_margin(survey_plan):
    """The built-in's choices keep at least 0.2 N of the 1 N buoyancy change in reserve."""
    lo, hi = survey_plan.model.input_limits()["buoyancy_change"]
    for plan in survey_plan.legs:
        for op in (plan.dive, plan.climb):
            if op is not None:
                assert abs(op.input("buoyancy_change")) <= min(-lo, hi) - 0.2


def test_propelled_trim_is_level_at_the_speed(survey_plan):
    plan = survey_plan.legs[1]
    assert isinstance(plan.leg, PropelledLeg)
    op = plan.level
    assert plan.dive is None and plan.climb is None and plan.commands is None
    assert flight_path_angle_deg(op) == pytest.approx(0.0, abs=1e-6)
    assert math.hypot(op.state("u"), op.state("w")) == pytest.approx(plan.leg.speed_ms)
    assert 0 < op.input("thrust") < 1
    assert_within_limits(survey_plan.model, op.u)
    assert "elevator" in op.unknowns


def test_surface_commands_rise(survey_plan):
    plan = survey_plan.legs[3]
    assert isinstance(plan.leg, SurfaceLeg)
    limits = survey_plan.model.input_limits()
    assert plan.commands == {**dict.fromkeys(survey_plan.model.input_names, 0.0),
                             "buoyancy_change": limits["buoyancy_change"][1],
                             "mass_shift": limits["mass_shift"][0]}
    assert plan.commands["buoyancy_change"] == pytest.approx(1.0)
    assert plan.commands["mass_shift"] == pytest.approx(-0.15)
    assert plan.label == "leg 4 (surface 'recovery')"


def test_drift_commands_are_neutral(hug_long):
    mission = dataclasses.replace(load_mission("hug-survey"),
                                  legs=(DriftLeg(duration_s=10.0),))
    plan = plan_mission(mission, hug_long)
    assert plan.model is hug_long
    (drift,) = plan.legs
    assert drift.commands == dict.fromkeys(hug_long.input_names, 0.0)
    assert drift.dive is drift.climb is drift.level is None


def test_plan_on_6dof(hug_6dof):
    mission = dataclasses.replace(load_mission("hug-survey"), kind="6dof")
    plan = plan_mission(mission)
    assert plan.model.kind == "6dof"
    dive = plan.legs[0].dive
    assert flight_path_angle_deg(dive) == pytest.approx(-25.0, abs=1e-6)
    assert dive.state("phi") == pytest.approx(0.0, abs=1e-9)
    np.testing.assert_allclose(dive.u, plan_mission(mission, hug_6dof).legs[0].dive.u)


def test_infeasible_glide_names_the_leg_and_fields(tmp_path, hug_long):
    # -30 deg at 0.25 m/s needs 1.21 N of buoyancy change; hug-consistent has 1 N
    path = tmp_path / "fast.toml"
    path.write_text('vehicle = "hug-consistent"\n[[legs]]\nmode = "surface"\n'
                    'duration_s = 1\n[[legs]]\nmode = "glide"\nname = "fast"\nyoyos = 1\n'
                    'top_depth_m = 5\nbottom_depth_m = 20\nglide_angle_deg = 30\n'
                    'speed_ms = 0.25\n')
    with pytest.raises(MissionFileError) as info:
        plan_mission(path)
    message = str(info.value)
    assert message.startswith(f"{path}: leg 2 (glide 'fast'): ")
    assert "glide_angle_deg = 30" in message and "speed_ms = 0.25" in message
    with pytest.raises(TrimError) as trim:
        trim_glide(hug_long, -30.0, 0.25)
    assert str(trim.value) in message
    assert "buoyancy_change" in message


def test_infeasible_level_flight_names_the_leg_and_field(hug_long):
    # full thrust gives 0.79 m/s
    mission = dataclasses.replace(
        load_mission("hug-survey"),
        legs=(PropelledLeg(name="sprint", depth_m=10.0, speed_ms=1.2, distance_m=100.0),))
    with pytest.raises(MissionFileError) as info:
        plan_mission(mission, hug_long)
    message = str(info.value)
    assert message.startswith("hug-survey.toml: leg 1 (propelled 'sprint'): speed_ms = 1.2")
    assert "thrust" in message and "infeasible" in message


def test_plan_checks_a_programmatic_mission(hug_long):
    mission = dataclasses.replace(load_mission("hug-survey"),
                                  legs=(SurfaceLeg(duration_s=-5.0),))
    with pytest.raises(MissionFileError, match=r"leg 1 \(surface\): duration_s = -5.0"):
        plan_mission(mission, hug_long)
