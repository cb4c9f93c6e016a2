"""The compiled mission legs (core.yoyo, core.transect) fly exactly what the per-sample
Python loop flies (each sample's logic in Python, each hold one compiled call): the same
samples, states, commands, phases, reports and outcome, bit for bit, through the buffer's
refills, a time limit, and a divergence; and a mission of glide and propelled legs leaves
compiled code only for the legs that need Python."""

from __future__ import annotations

import dataclasses
import functools

import numpy as np
import pytest

from hugsim.control.sampled import HoldStepper
from hugsim.mission import mission_from_dict, run_mission
from hugsim.mission import run as R
from hugsim.problem import DivergenceGuard


def _in_python(monkeypatch):
    """Fly every leg through the per-sample Python loop."""
    monkeypatch.setattr(R._Leg, "compiled", lambda self: False)
    monkeypatch.setattr(R._Glide, "compiled", lambda self: False)
    monkeypatch.setattr(R._Propelled, "compiled", lambda self: False)


def _same(a, b):
    ra, rb = a.result, b.result
    assert ra.outcome == rb.outcome and ra.t_final == rb.t_final
    for name in ("t", "states", "inputs"):
        np.testing.assert_array_equal(getattr(ra, name), getattr(rb, name), name)
    np.testing.assert_array_equal(a.leg, b.leg)
    np.testing.assert_array_equal(a.phase, b.phase)
    assert a.legs == b.legs  # the reports: turns, settling, distances, energy


@pytest.fixture(scope="module")
def survey():
    return run_mission("hug-survey")


def test_the_compiled_legs_fly_what_the_python_loop_flies(survey, monkeypatch):
    _in_python(monkeypatch)
    _same(survey, run_mission("hug-survey"))


def test_refilled_buffers_change_nothing(survey, monkeypatch):
    monkeypatch.setattr(R, "FLY_ROWS", 37)  # every leg in many compiled calls
    _same(survey, run_mission("hug-survey"))


def test_a_time_limit_inside_a_compiled_leg(monkeypatch):
    for limit in (900.0, 2300.0):  # in the first glide, in the transect
        mission = dataclasses.replace(R.plan_mission("hug-survey").mission,
                                      max_duration_s=limit)
        compiled = run_mission(mission)
        assert compiled.result.outcome.reason.name == "TIME_LIMIT"
        assert f"max_duration_s = {limit:g} s" in compiled.result.message
        with monkeypatch.context() as m:
            _in_python(m)
            _same(compiled, run_mission(mission))


def test_a_divergence_inside_a_compiled_leg(monkeypatch):
    """A guard that the transect breaks (0.6 m/s through the water; it holds 0.65): the run stops
    in the transect, at the same time and state either way, naming the leg."""
    strict = functools.partial(HoldStepper, guard=DivergenceGuard(max_speed_ms=0.6))
    monkeypatch.setattr(R, "HoldStepper", strict)
    compiled = run_mission("hug-survey")
    assert compiled.result.status == "diverged"
    assert "transect" in compiled.result.message
    _in_python(monkeypatch)
    _same(compiled, run_mission("hug-survey"))


def test_only_the_legs_that_need_python_leave_compiled_code(monkeypatch):
    """hug-survey: the glides and the transect fly in compiled calls; the surfacing leg's
    samples are the only holds advanced from Python."""
    calls = []
    advance = HoldStepper.advance
    monkeypatch.setattr(HoldStepper, "advance",
                        lambda self, *a: calls.append(a[0]) or advance(self, *a))
    run = run_mission("hug-survey")
    surface = np.flatnonzero(run.leg == 4)
    assert len(calls) == surface.size - 1  # the last sample is the final state, not held
    assert calls == list(run.result.t[surface[:-1]])


def test_a_steered_glide_stays_in_python_and_agrees_with_its_decisions():
    """A 6-DOF glide with a heading to hold runs its heading loop in Python each sample;
    its yo-yo decisions are the same compiled ones (core.yoyo.glide_decide)."""
    mission = mission_from_dict({
        "name": "steered", "vehicle": "hug-consistent", "model": "6dof",
        "legs": [{"mode": "glide", "yoyos": 1, "top_depth_m": 5.0, "bottom_depth_m": 25.0,
                  "glide_angle_deg": 25.0, "speed_ms": 0.18, "heading_deg": 30.0}]})
    run = run_mission(mission)
    assert run.result.status == "completed"
    assert [t["at"] for t in run.legs[0]["turns"]] == ["bottom", "top"]
    assert all(abs(t["error_m"]) <= R.DEPTH_TOLERANCE_M for t in run.legs[0]["turns"])


def test_more_turns_than_the_first_turns_buffer_holds(monkeypatch):
    """40 yo-yos make 80 turns, past the 64 rows the turns buffer starts with: it grows
    between compiled calls (and between Python samples), and nothing changes."""
    mission = mission_from_dict({
        "name": "yoyo-40", "vehicle": "hug-consistent",
        "legs": [{"mode": "glide", "yoyos": 40, "top_depth_m": 5.0, "bottom_depth_m": 15.0,
                  "glide_angle_deg": 25.0, "speed_ms": 0.18}]})
    compiled = run_mission(mission)
    assert compiled.legs[0]["yoyos_completed"] == 40 and len(compiled.legs[0]["turns"]) == 80
    _in_python(monkeypatch)
    _same(compiled, run_mission(mission))
