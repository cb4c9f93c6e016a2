"""Mission files: parsing into dataclasses with defaults, built-ins, and every error
naming the file, the leg and the field."""

from __future__ import annotations

import re
import textwrap
import tomllib

import pytest

from hugsim.mission.spec import (
    DriftLeg,
    GlideLeg,
    InitialConditions,
    Mission,
    MissionFileError,
    PropelledLeg,
    SurfaceLeg,
    check_mission,
    file_label,
    load_mission,
    mission_from_dict,
    mission_names,
)

HEAD = 'vehicle = "hug-consistent"\n'
GLIDE = """
[[legs]]
mode = "glide"
name = "deep"
yoyos = 2
top_depth_m = 5.0
bottom_depth_m = 40.0
glide_angle_deg = 25.0
speed_ms = 0.18
"""
SURFACE = """
[[legs]]
mode = "surface"
duration_s = 60.0
"""


def write(tmp_path, text: str, name: str = "trial.toml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def load_text(tmp_path, text: str, name: str = "trial.toml") -> Mission:
    return load_mission(write(tmp_path, text, name))


def error(tmp_path, text: str, *parts: str) -> str:
    """Load ``text``, expect a MissionFileError naming the file and every part; return it."""
    with pytest.raises(MissionFileError) as info:
        load_text(tmp_path, text)
    message = str(info.value)
    assert "trial.toml" in message
    for part in parts:
        assert part in message, (part, message)
    return message


def test_builtin_names_listed():
    names = mission_names()
    assert "hug-survey" in names
    assert names == sorted(names)


def test_builtin_loads_by_name():
    mission = load_mission("hug-survey")
    assert mission.name == "hug-survey"
    assert mission.vehicle == "hug-consistent"
    assert [leg.mode for leg in mission.legs] == ["glide", "propelled", "glide", "surface"]


def test_unknown_builtin_lists_the_builtins():
    with pytest.raises(MissionFileError, match="hug-survey"):
        load_mission("no-such-mission")


def test_minimal_mission_round_trips_with_defaults(tmp_path):
    mission = load_text(tmp_path, HEAD + GLIDE + SURFACE, "my-dive.toml")
    assert mission == Mission(
        name="my-dive", vehicle="hug-consistent", source=str(tmp_path / "my-dive.toml"),
        legs=(GlideLeg(name="deep", yoyos=2, top_depth_m=5.0, bottom_depth_m=40.0,
                       glide_angle_deg=25.0, speed_ms=0.18),
              SurfaceLeg(duration_s=60.0)))
    assert mission.kind == "longitudinal"
    assert mission.sample_s == 1.0
    assert mission.max_duration_s == 86400.0
    assert mission.seafloor_depth_m is None
    assert mission.initial == InitialConditions(depth_m=0.0, speed_ms=0.0, heading_deg=0.0)
    assert mission.description == ""
    glide, surface = mission.legs
    assert glide.min_altitude_m is None and glide.duration_s is None
    assert surface.surface_depth_m == 0.5 and surface.name == ""
    check_mission(mission)
    assert mission.to_dict()["legs"][0]["mode"] == "glide"


def test_every_field_round_trips(tmp_path):
    text = """
    name = "full"
    description = "all fields"
    vehicle = "hug-consistent"
    model = "6dof"
    sample_s = 0.5
    max_duration_s = 3600
    seafloor_depth_m = 80.0
    [initial]
    depth_m = 2.0
    speed_ms = 0.1
    heading_deg = 45.0
    [[legs]]
    mode = "glide"
    yoyos = 1
    top_depth_m = 0
    bottom_depth_m = 100.0
    glide_angle_deg = 30
    speed_ms = 0.2
    min_altitude_m = 5.0
    duration_s = 900.0
    [[legs]]
    mode = "propelled"
    name = "run"
    depth_m = 10.0
    speed_ms = 0.6
    heading_deg = 90.0
    distance_m = 300.0
    duration_s = 600.0
    min_altitude_m = 3.0
    [[legs]]
    mode = "drift"
    duration_s = 100.0
    depth_m = 1.0
    [[legs]]
    mode = "surface"
    duration_s = 0.0
    surface_depth_m = 1.0
    """
    mission = load_text(tmp_path, text)
    assert mission.name == "full" and mission.description == "all fields"
    assert (mission.kind, mission.sample_s, mission.max_duration_s,
            mission.seafloor_depth_m) == ("6dof", 0.5, 3600, 80.0)
    assert mission.initial == InitialConditions(depth_m=2.0, speed_ms=0.1, heading_deg=45.0)
    assert mission.legs == (
        GlideLeg(yoyos=1, top_depth_m=0, bottom_depth_m=100.0, glide_angle_deg=30,
                 speed_ms=0.2, min_altitude_m=5.0, duration_s=900.0),
        PropelledLeg(name="run", depth_m=10.0, speed_ms=0.6, heading_deg=90.0,
                     distance_m=300.0, duration_s=600.0, min_altitude_m=3.0),
        DriftLeg(duration_s=100.0, depth_m=1.0),
        SurfaceLeg(duration_s=0.0, surface_depth_m=1.0),
    )


def test_relative_vehicle_path_is_relative_to_the_mission_file(tmp_path):
    from importlib import resources
    text = resources.files("hugsim").joinpath("data/vehicles/hug-consistent.toml").read_text()
    (tmp_path / "boats").mkdir()
    (tmp_path / "boats" / "mine.toml").write_text(text)
    mission = load_text(tmp_path, 'vehicle = "boats/mine.toml"\n' + SURFACE)
    assert mission.vehicle == str(tmp_path / "boats" / "mine.toml")


def test_missing_vehicle_file(tmp_path):
    error(tmp_path, 'vehicle = "nowhere.toml"\n' + SURFACE, "vehicle", "nowhere.toml")


def test_unknown_vehicle_preset(tmp_path):
    error(tmp_path, 'vehicle = "hug-consistant"\n' + SURFACE, "vehicle = 'hug-consistant'",
          "hug-consistent")


def test_errors_name_a_builtin_by_its_file_name_and_other_files_by_their_path():
    builtin = load_mission("hug-survey").source
    assert file_label(builtin) == "hug-survey.toml"
    text = HEAD + GLIDE.replace("top_depth_m = 5.0", "top_depth_m = 50.0")
    with pytest.raises(MissionFileError) as info:
        mission_from_dict(tomllib.loads(text), source="/some/dir/x.toml")
    assert str(info.value).startswith("/some/dir/x.toml: leg 1 (glide 'deep'): ")


# --- errors --------------------------------------------------------------------------------

def test_unknown_mode(tmp_path):
    message = error(tmp_path, HEAD + SURFACE + '[[legs]]\nmode = "swim"\nduration_s = 1\n',
                    "leg 2", "mode = 'swim'")
    for mode in ("glide", "propelled", "surface", "drift"):
        assert mode in message


def test_missing_mode(tmp_path):
    error(tmp_path, HEAD + '[[legs]]\nduration_s = 1\n', "leg 1", "missing mode")


def test_depth_limits_in_the_wrong_order(tmp_path):
    text = HEAD + SURFACE + GLIDE.replace("top_depth_m = 5.0", "top_depth_m = 40").replace(
        "bottom_depth_m = 40.0", "bottom_depth_m = 30")
    message = error(tmp_path, text, "leg 2 (glide 'deep')", "depth limits in the wrong order",
                    "top_depth_m = 40", "bottom_depth_m = 30")
    assert message.startswith(f"{tmp_path / 'trial.toml'}: leg 2 (glide 'deep'): ")


def test_equal_depth_limits(tmp_path):
    text = HEAD + GLIDE.replace("top_depth_m = 5.0", "top_depth_m = 40.0")
    error(tmp_path, text, "leg 1 (glide 'deep')", "depth limits in the wrong order")


def test_negative_depth(tmp_path):
    error(tmp_path, HEAD + GLIDE.replace("top_depth_m = 5.0", "top_depth_m = -1.0"),
          "leg 1 (glide 'deep')", "top_depth_m = -1.0", ">= 0")


@pytest.mark.parametrize("angle", ["0.0", "-25.0", "90.0"])
def test_glide_angle_is_a_magnitude(tmp_path, angle):
    error(tmp_path, HEAD + GLIDE.replace("glide_angle_deg = 25.0", f"glide_angle_deg = {angle}"),
          "leg 1 (glide 'deep')", f"glide_angle_deg = {angle}", "(0, 90)")


def test_speed_must_be_positive(tmp_path):
    error(tmp_path, HEAD + GLIDE.replace("speed_ms = 0.18", "speed_ms = 0"),
          "leg 1 (glide 'deep')", "speed_ms = 0", "> 0")


@pytest.mark.parametrize("yoyos", ["0", "1.5", "true"])
def test_yoyos_whole_number(tmp_path, yoyos):
    error(tmp_path, HEAD + GLIDE.replace("yoyos = 2", f"yoyos = {yoyos}"),
          "leg 1 (glide 'deep')", "yoyos", "whole number >= 1")


def test_missing_required_field(tmp_path):
    error(tmp_path, HEAD + GLIDE.replace("speed_ms = 0.18\n", ""),
          "leg 1 (glide 'deep')", "missing speed_ms")


def test_propelled_leg_without_end_condition(tmp_path):
    text = HEAD + '[[legs]]\nmode = "propelled"\nname = "run"\ndepth_m = 20\nspeed_ms = 0.6\n'
    error(tmp_path, text, "leg 1 (propelled 'run')", "no end condition", "distance_m",
          "duration_s", "min_altitude_m")


def test_drift_leg_without_end_condition(tmp_path):
    error(tmp_path, HEAD + '[[legs]]\nmode = "drift"\n', "leg 1 (drift)", "no end condition",
          "duration_s", "depth_m")


def test_surface_leg_needs_duration(tmp_path):
    error(tmp_path, HEAD + '[[legs]]\nmode = "surface"\n', "leg 1 (surface)",
          "missing duration_s")


def test_unknown_key_in_a_leg(tmp_path):
    message = error(tmp_path, HEAD + GLIDE + "depth_m = 3.0\n", "leg 1 (glide 'deep')",
                    "unknown key depth_m", "allowed")
    for key in ("yoyos", "top_depth_m", "bottom_depth_m", "glide_angle_deg", "speed_ms",
                "min_altitude_m", "duration_s", "name", "mode"):
        assert key in message


def test_unknown_top_level_key(tmp_path):
    message = error(tmp_path, HEAD + "duration_s = 100\n" + SURFACE, "unknown key duration_s")
    for key in ("sample_s", "max_duration_s", "seafloor_depth_m", "initial", "legs"):
        assert key in message


def test_unknown_initial_key(tmp_path):
    message = error(tmp_path, HEAD + "[initial]\npitch_deg = 3\n" + SURFACE,
                    "unknown key initial.pitch_deg")
    assert "initial.depth_m" in message and "initial.heading_deg" in message


@pytest.mark.parametrize("value", ['"fast"', "true", "[0.2]"])
def test_wrong_type(tmp_path, value):
    error(tmp_path, HEAD + GLIDE.replace("speed_ms = 0.18", f"speed_ms = {value}"),
          "leg 1 (glide 'deep')", "speed_ms = ", "must be a finite number")


@pytest.mark.parametrize("value", ["nan", "inf", "-inf"])
def test_non_finite(tmp_path, value):
    error(tmp_path, HEAD + SURFACE.replace("duration_s = 60.0", f"duration_s = {value}"),
          "leg 1 (surface)", f"duration_s = {value}", "finite")


def test_non_finite_top_level(tmp_path):
    error(tmp_path, HEAD + "sample_s = nan\n" + SURFACE, "sample_s = nan", "finite")


@pytest.mark.parametrize("key", ["sample_s", "max_duration_s", "seafloor_depth_m"])
def test_top_level_must_be_positive(tmp_path, key):
    error(tmp_path, HEAD + f"{key} = 0\n" + SURFACE, f"{key} = 0", "> 0")


def test_sample_period_is_bounded(tmp_path):
    """A sample of 2**63 s made one hold of the whole mission, which never finished."""
    error(tmp_path, HEAD + "sample_s = 9223372036854775807\nmax_duration_s = "
          "9223372036854775807\n" + SURFACE, "sample_s = 9223372036854775807",
          "at most 600 s")


def test_wrong_type_of_a_string_field(tmp_path):
    error(tmp_path, 'vehicle = 3\n' + SURFACE, "vehicle = 3", "string")
    error(tmp_path, HEAD + SURFACE + 'name = 7\n', "leg 1 (surface)", "name = 7", "string")


def test_unknown_model(tmp_path):
    error(tmp_path, HEAD + 'model = "3dof"\n' + SURFACE, "model = '3dof'", "6dof",
          "longitudinal")


def test_bad_mission_name(tmp_path):
    error(tmp_path, HEAD + 'name = "my mission"\n' + SURFACE, "name = 'my mission'")


@pytest.mark.parametrize("leg", [
    GLIDE + "min_altitude_m = 5.0\n",
    '[[legs]]\nmode = "propelled"\nname = "deep"\ndepth_m = 20\nspeed_ms = 0.6\n'
    'min_altitude_m = 5.0\n',
])
def test_altitude_condition_needs_the_sea_floor(tmp_path, leg):
    error(tmp_path, HEAD + leg, "leg 1 (", "'deep')", "min_altitude_m = 5.0",
          "seafloor_depth_m")


def test_glide_below_the_sea_floor(tmp_path):
    text = HEAD + "seafloor_depth_m = 30.0\n" + GLIDE
    error(tmp_path, text, "leg 1 (glide 'deep')", "bottom_depth_m = 40.0", "sea floor",
          "min_altitude_m")
    load_text(tmp_path, text + "min_altitude_m = 5.0\n")  # inflects on altitude: fine


def test_propelled_below_the_sea_floor(tmp_path):
    text = (HEAD + "seafloor_depth_m = 30.0\n" + '[[legs]]\nmode = "propelled"\n'
            'depth_m = 35\nspeed_ms = 0.6\nduration_s = 10\n')
    error(tmp_path, text, "leg 1 (propelled)", "depth_m = 35", "sea floor")


def test_heading_on_the_longitudinal_model(tmp_path):
    text = (HEAD + '[[legs]]\nmode = "propelled"\ndepth_m = 5\nspeed_ms = 0.6\n'
            'duration_s = 10\nheading_deg = 90\n')
    error(tmp_path, text, "leg 1 (propelled)", "heading_deg = 90", "6dof")
    load_text(tmp_path, 'model = "6dof"\n' + text)
    error(tmp_path, HEAD + "[initial]\nheading_deg = 10\n" + SURFACE,
          "initial.heading_deg = 10", "6dof")


def test_no_legs(tmp_path):
    error(tmp_path, HEAD, "no legs")
    error(tmp_path, HEAD + "legs = 3\n", "legs must be an array of tables")


def test_invalid_toml(tmp_path):
    error(tmp_path, HEAD + "legs = [\n", "not valid TOML")


def test_every_message_has_the_documented_shape(tmp_path):
    """file: leg N (mode 'name'): field = value <what is allowed>."""
    text = HEAD + SURFACE + GLIDE.replace("top_depth_m = 5.0", "top_depth_m = 40").replace(
        "bottom_depth_m = 40.0", "bottom_depth_m = 30")
    message = error(tmp_path, text)
    assert re.fullmatch(r".*trial\.toml: leg 2 \(glide 'deep'\): .*top_depth_m = 40 must be "
                        r"shallower than bottom_depth_m = 30", message)


def test_programmatic_mission_is_checked():
    mission = Mission(name="m", vehicle="hug-consistent",
                      legs=(DriftLeg(duration_s=-1.0, name="wait"),))
    with pytest.raises(MissionFileError, match=r"leg 1 \(drift 'wait'\): duration_s = -1.0"):
        check_mission(mission)
