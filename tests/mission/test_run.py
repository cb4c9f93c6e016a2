"""Flying missions: the hug-survey acceptance checks, the phase logic, per-leg energy,
saturation, time-outs and the 6-DOF heading hold."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hugsim.mission import PHASES, mission_from_dict, run_mission
from hugsim.mission.run import DEPTH_TOLERANCE_M, SPEED_TOLERANCE


def yoyo_mission(n, **extra):
    return mission_from_dict({
        "name": f"yoyo-{n}", "vehicle": "hug-consistent", **extra,
        "legs": [{"mode": "glide", "yoyos": n, "top_depth_m": 5.0, "bottom_depth_m": 30.0,
                  "glide_angle_deg": 25.0, "speed_ms": 0.18}]})


@pytest.fixture(scope="module")
def survey():
    return run_mission("hug-survey")


def test_survey_completes_every_leg(survey):
    """ACCEPTANCE: the mission completes without divergence, all four legs flown."""
    assert survey.result.status == "completed", survey.result.message
    assert [leg["mode"] for leg in survey.legs] == ["glide", "propelled", "glide", "surface"]
    assert np.all(np.isfinite(survey.result.states))


def test_survey_glides_reach_each_depth_limit_within_1_m(survey):
    """ACCEPTANCE: every turn of every glide leg within 1 m of its commanded depth (the
    floor's min_altitude_m makes the second leg's lower limit 50 m, not 55 m)."""
    for leg in (survey.legs[0], survey.legs[2]):
        assert leg["yoyos_completed"] == 2
        assert [t["at"] for t in leg["turns"]] == ["bottom", "top", "bottom", "top"]
        for turn in leg["turns"]:
            assert abs(turn["error_m"]) <= DEPTH_TOLERANCE_M, (leg["label"], turn)
    assert survey.legs[2]["turns"][0]["limit_m"] == 50.0


def test_turn_depths_agree_with_the_trajectory(survey):
    """The reported turn depths are the extremes of the depth history of each half
    cycle, not the logic's own bookkeeping."""
    z = survey.result.state("z")
    for k in (1, 3):
        rows = np.flatnonzero(survey.leg == k)
        turns = survey.legs[k - 1]["turns"]
        bottoms = [t["reached_m"] for t in turns if t["at"] == "bottom"]
        assert max(bottoms) == pytest.approx(np.max(z[rows]), abs=1e-9)


def test_survey_propelled_leg_holds_depth_and_speed(survey):
    """ACCEPTANCE: after its transient the transect holds depth within 1 m and speed within
    5 %; the transient is short against the leg (here ~70 s of ~780 s), and the hold is in
    fact much tighter than the tolerance over the leg's second half."""
    leg = survey.legs[1]
    assert leg["settled"]
    duration = leg["end_s"] - leg["start_s"]
    assert leg["settled_after_s"] < 0.25 * duration
    assert leg["max_depth_error_after_settling_m"] <= DEPTH_TOLERANCE_M
    assert leg["max_speed_error_after_settling"] <= SPEED_TOLERANCE
    rows = np.flatnonzero(survey.leg == 2)
    second_half = rows[rows.size // 2:]
    assert np.max(np.abs(survey.result.state("z")[second_half] - 20.0)) < 0.2
    assert np.max(np.abs(survey.result.state("u")[second_half] / 0.65 - 1)) < 0.01
    assert leg["distance_m"] >= 500.0


def test_phases_match_the_vertical_motion(survey):
    """Descent samples sink and ascent samples rise (past the first few seconds of each
    phase, when the vehicle may still carry the previous motion), and only the phases a
    leg's mode can have appear in it."""
    res = survey.result
    zdot = np.gradient(res.state("z"), res.t)
    names = survey.phase_names()
    allowed = {"glide": {"descent", "inflection", "ascent"}, "propelled": {"propelled"},
               "surface": {"ascent", "surface"}}
    for k, leg in enumerate(survey.legs, 1):
        assert set(names[survey.leg == k]) <= allowed[leg["mode"]], leg["label"]
    for phase, sign in (("descent", 1.0), ("ascent", -1.0)):
        rows = np.flatnonzero((names == phase) & (survey.leg != 4))
        starts = rows[np.concatenate([[True], np.diff(rows) > 1])]
        settled = np.setdiff1d(rows, np.concatenate([starts + i for i in range(60)]))
        assert np.all(sign * zdot[settled] > 0), phase


def test_surface_leg_floats_at_the_surface(survey):
    """With the free surface the buoyant vehicle stays afloat (not rising through z = 0)."""
    rows = np.flatnonzero(survey.phase_names() == "surface")
    z = survey.result.state("z")[rows]
    assert rows.size >= 60
    assert np.all((z > -0.5 * survey.result.vehicle.diameter_m) & (z <= 0.5))


def test_leg_energies_add_up_to_the_total(survey):
    total = survey.summary()["energy"]["total_J"]
    assert sum(leg["total_energy_J"] for leg in survey.legs) == pytest.approx(total, rel=1e-9)
    track = survey.result.outputs()["horizontal_distance"][-1]
    assert sum(leg["track_m"] for leg in survey.legs) == pytest.approx(track, rel=1e-9)
    for leg in survey.legs:
        assert leg["cost_of_transport_J_per_m"] == pytest.approx(
            leg["total_energy_J"] / leg["track_m"])
    propelled = survey.legs[1]["energy_J"]
    assert propelled["thruster"] > 10 * survey.legs[0]["energy_J"]["thruster"]
    assert survey.legs[0]["energy_J"]["pump"] > 0 and propelled["pump"] == 0.0


def test_actuators_stay_within_their_travel(survey):
    res = survey.result
    limits = res.model.input_limits()
    for name in ("buoyancy_change", "mass_shift", "elevator", "thrust"):
        lo, hi = limits[name]
        a = res.states[:, res.state_names.index(f"{name}_actual")]
        assert np.all((a >= lo - 1e-9 * (hi - lo)) & (a <= hi + 1e-9 * (hi - lo))), name


def test_every_sample_carries_leg_and_phase(survey, tmp_path):
    ds = survey.result.to_xarray()
    assert ds["leg"].shape == ds["time"].shape
    assert set(np.unique(ds["leg"].values)) == {1.0, 2.0, 3.0, 4.0}
    assert ds["phase"].attrs["flag_meanings"].split() == list(PHASES)


def test_ten_yoyos_stay_within_1_m():
    """The 10-yo-yo mission of the timing benchmark (benchmarks/bench_mission.py): every
    one of its 20 turns within 1 m, the learnt anticipation keeping later turns tight."""
    flown = run_mission(yoyo_mission(10))
    assert flown.result.status == "completed"
    turns = flown.legs[0]["turns"]
    assert len(turns) == 20
    errors = np.array([t["error_m"] for t in turns])
    assert np.max(np.abs(errors)) <= DEPTH_TOLERANCE_M
    assert np.max(np.abs(errors[4:])) < 0.3


def test_max_duration_stops_the_mission():
    flown = run_mission(yoyo_mission(10, max_duration_s=500.0))
    assert flown.result.status == "event"
    assert "max_duration_s = 500" in flown.result.message and "leg 1" in flown.result.message
    assert flown.result.t[-1] == pytest.approx(500.0)


def test_drift_leg_ends_at_its_depth():
    flown = run_mission(mission_from_dict({
        "name": "sink", "vehicle": "hug-consistent", "initial": {"depth_m": 10.0},
        "legs": [{"mode": "glide", "yoyos": 1, "top_depth_m": 5.0, "bottom_depth_m": 20.0,
                  "glide_angle_deg": 25.0, "speed_ms": 0.18},
                 {"mode": "drift", "depth_m": 3.0, "duration_s": 2000.0}]}))
    drift = flown.legs[1]
    z = flown.result.state("z")
    assert flown.result.status == "completed"
    assert z[-1] <= 3.0 and z[-2] > 3.0  # stopped at the first sample past 3 m
    assert drift["end_s"] - drift["start_s"] < 2000.0


def test_propelled_heading_hold_on_6dof():
    flown = run_mission(mission_from_dict({
        "name": "turn", "vehicle": "hug-consistent", "model": "6dof",
        "initial": {"depth_m": 10.0, "speed_ms": 0.6},
        "legs": [{"mode": "propelled", "depth_m": 10.0, "speed_ms": 0.6, "heading_deg": 30.0,
                  "duration_s": 300.0}]}))
    assert flown.result.status == "completed"
    psi = flown.result.state("psi")
    assert math.degrees(psi[-1]) == pytest.approx(30.0, abs=1.0)
    assert np.max(np.abs(flown.result.state("z")[150:] - 10.0)) < DEPTH_TOLERANCE_M


def test_scipy_path_flies_the_same_mission():
    """One yo-yo on scipy's RK45 per hold interval and on the compiled path: the same
    phases at every sample and the same turn depths (independent integrator code)."""
    mission = yoyo_mission(1)
    a = run_mission(mission, rtol=1e-9, atol=1e-12)
    b = run_mission(mission, rtol=1e-9, atol=1e-12, backend="scipy")
    assert a.result.t.size == b.result.t.size
    assert np.array_equal(a.phase, b.phase)
    for ta, tb in zip(a.legs[0]["turns"], b.legs[0]["turns"], strict=True):
        assert ta["reached_m"] == pytest.approx(tb["reached_m"], abs=1e-6)


def test_glide_entered_below_its_lower_limit_climbs_first():
    """From a propelled leg at 45 m into yo-yos between 5 and 30 m: the entry climb is not
    a checked turn (nothing is learnt from it), then one full yo-yo within 1 m."""
    flown = run_mission(mission_from_dict({
        "name": "deep-entry", "vehicle": "hug-consistent", "initial": {"depth_m": 45.0,
                                                                        "speed_ms": 0.6},
        "legs": [{"mode": "propelled", "depth_m": 45.0, "speed_ms": 0.6, "duration_s": 60.0},
                 {"mode": "glide", "yoyos": 1, "top_depth_m": 5.0, "bottom_depth_m": 30.0,
                  "glide_angle_deg": 25.0, "speed_ms": 0.18}]}))
    glide = flown.legs[1]
    assert flown.result.status == "completed"
    assert [t["at"] for t in glide["turns"]] == ["top", "bottom", "top"]
    assert max(abs(t["error_m"]) for t in glide["turns"]) <= DEPTH_TOLERANCE_M
    assert glide["yoyos_completed"] == 1


def test_last_climb_to_the_surface_ends_afloat():
    """A top limit of 0 m cannot be crossed by the centre of a floating hull (it rests a
    little below z = 0): the last climb ends when the vehicle floats, not at a time-out."""
    flown = run_mission(mission_from_dict({
        "name": "to-surface", "vehicle": "hug-consistent",
        "legs": [{"mode": "glide", "yoyos": 1, "top_depth_m": 0.0, "bottom_depth_m": 20.0,
                  "glide_angle_deg": 25.0, "speed_ms": 0.18, "duration_s": 5000.0}]}))
    leg = flown.legs[0]
    assert leg["yoyos_completed"] == 1
    assert leg["end_s"] < 5000.0
    z_end = flown.result.state("z")[-1]
    assert 0.0 < z_end <= 0.5 * flown.result.vehicle.diameter_m
