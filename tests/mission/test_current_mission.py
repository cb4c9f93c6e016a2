"""Missions in a constant current: the mission logic reads depths and the velocity through
the water, so a horizontal current changes nothing but the track (carried along by it)
and the legs that end on a distance over ground."""

from __future__ import annotations

import numpy as np
import pytest

from hugsim.mission import MissionFileError, mission_from_dict, run_mission


def _yoyo(**extra):
    return mission_from_dict({
        "name": "yoyo", "vehicle": "hug-consistent", **extra,
        "legs": [{"mode": "glide", "yoyos": 1, "top_depth_m": 5.0, "bottom_depth_m": 30.0,
                  "glide_angle_deg": 25.0, "speed_ms": 0.18}]})


def test_a_current_only_carries_the_yoyos_along():
    still = run_mission(_yoyo(), rtol=1e-10, atol=1e-12)
    moving = run_mission(_yoyo(current_ms=[0.15, 0.0, 0.0]), rtol=1e-10, atol=1e-12)
    assert np.array_equal(still.phase, moving.phase)
    for a, b in zip(still.legs[0]["turns"], moving.legs[0]["turns"], strict=True):
        assert b["reached_m"] == pytest.approx(a["reached_m"], abs=1e-6)
    t = moving.result.t
    np.testing.assert_allclose(moving.result.state("x") - still.result.state("x"), 0.15 * t,
                               atol=1e-5)
    assert moving.summary()["current_ms"] == [0.15, 0.0, 0.0]


def test_a_following_current_shortens_a_distance_leg():
    """200 m over ground at 0.6 m/s through the water: 333 s in still water, 250 s with a
    0.2 m/s following current (ground speed 0.8 m/s)."""
    def transect(**extra):
        return run_mission(mission_from_dict({
            "name": "transect", "vehicle": "hug-consistent", **extra,
            "initial": {"depth_m": 10.0, "speed_ms": 0.6},
            "legs": [{"mode": "propelled", "depth_m": 10.0, "speed_ms": 0.6,
                      "distance_m": 200.0}]}))
    still, moving = transect(), transect(current_ms=[0.2, 0.0, 0.0])
    duration = {k: r.legs[0]["end_s"] - r.legs[0]["start_s"]
                for k, r in (("still", still), ("moving", moving))}
    assert duration["still"] == pytest.approx(200 / 0.6, rel=0.03)
    assert duration["moving"] == pytest.approx(200 / 0.8, rel=0.03)


@pytest.mark.parametrize("value, model, message", [
    ([0.1, 0.0], "longitudinal", "current_ms = \\[0.1, 0.0\\]: must be three finite numbers"),
    ([0.1, 0.1, 0.0], "longitudinal", "takes no east component"),
    ("fast", "6dof", "must be three finite numbers"),
])
def test_bad_current_in_a_mission_file(value, model, message):
    with pytest.raises(MissionFileError, match=message):
        _yoyo(current_ms=value, model=model)
