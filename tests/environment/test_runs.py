"""Scenarios and missions in an environment: files, place and time in the results, the
checks before a run, and the built-in stratified mission."""

from __future__ import annotations

import json
import math
from datetime import UTC, datetime

import numpy as np
import pytest
import xarray as xr
from scipy.integrate import quad
from scipy.optimize import brentq

from hugsim.environment import EnvironmentConfigError, load_environment
from hugsim.mission import load_mission, plan_mission, run_mission
from hugsim.mission.spec import MissionFileError, mission_from_dict
from hugsim.scenario import ScenarioError, run_scenario, scenario_from_dict

# WGS84
A_WGS84, F_WGS84 = 6378137.0, 1.0 / 298.257223563
E2 = F_WGS84 * (2.0 - F_WGS84)


def meridian_arc(lat0_deg: float, lat1_deg: float) -> float:
    """Length [m] of the WGS84 meridian between two latitudes (numerical quadrature)."""
    def m(phi):
        return A_WGS84 * (1.0 - E2) / (1.0 - E2 * math.sin(phi) ** 2) ** 1.5
    return quad(m, math.radians(lat0_deg), math.radians(lat1_deg), epsabs=1e-9)[0]


def drift(**head) -> dict:
    """hug-consistent neutral and at rest in the water, carried north by a 1 m/s current."""
    head = {"duration_s": 10000.0, **head}
    return {"scenario": {"name": "drift", "vehicle": "hug-consistent", "model": "6dof",
                         "current_ms": [1.0, 0.0, 0.0], **head},
            "initial_state": {"z_m": 10.0}, "output": {"dt_s": head["duration_s"] / 10}}


def test_a_10_km_northward_drift_from_60n_moves_latitude_by_the_geodesic_amount(tmp_path):
    """10,000 s at 1 m/s north, no motion through the water: 10 km of track. The final
    latitude of the result equals the latitude 10 km of meridian arc north of 60 N within
    1 m of arc (the truth from WGS84 quadrature here, not from the geodesy library)."""
    result = run_scenario(scenario_from_dict(drift(
        start_latitude_deg=60.0, start_longitude_deg=5.0,
        start_time="2014-09-01T10:00:00Z")))
    assert result.states[-1, 0] == pytest.approx(10_000.0, abs=1e-6)
    lat = result.sea_variables()["latitude"][0]
    truth = brentq(lambda phi: meridian_arc(60.0, phi) - 10_000.0, 60.0, 60.2, xtol=1e-12)
    assert abs(meridian_arc(truth, lat[-1])) < 1.0
    assert result.sea_variables()["longitude"][0][-1] == pytest.approx(5.0, abs=1e-9)
    # the netCDF's absolute time decodes to the right UTC instants
    result.to_netcdf(tmp_path / "run.nc")
    with xr.open_dataset(tmp_path / "run.nc") as ds:
        assert ds["time"].dtype.kind == "M"  # time: seconds since the start time
        start = datetime(2014, 9, 1, 10, tzinfo=UTC).timestamp()
        expected = (np.array(start + result.t) * 1e6).astype("int64").astype("datetime64[us]")
        assert np.all(np.abs(ds["time"].values.astype("datetime64[us]") - expected)
                      <= np.timedelta64(1, "us"))
        assert ds["latitude"].attrs["units"] == "degrees_north"
        assert ds["pressure"].attrs["units"] == "dbar"
        assert ds.attrs["start_time"] == "2014-09-01T10:00:00Z"


def test_gravity_comes_from_the_start_latitude():
    import gsw
    placed = run_scenario(scenario_from_dict(drift(start_latitude_deg=60.0,
                                                   start_longitude_deg=5.0,
                                                   duration_s=10.0)))
    assert placed.model.gravity_ms2 == gsw.grav(60.0, 0.0)
    assert run_scenario(scenario_from_dict(drift(duration_s=10.0))).model.gravity_ms2 == 9.8


def test_scenario_environment_table_and_builtin_give_the_same_run():
    env = load_environment("subtropical-summer")
    table = {"water": {"depth_m": list(env.water.depth_m),
                       "temperature_C": list(env.water.temperature_C),
                       "practical_salinity": [36.60, 36.60, 36.62, 36.66, 36.68, 36.69, 36.70,
                                              36.70, 36.69, 36.67, 36.65, 36.62, 36.57, 36.53,
                                              36.45, 35.90, 35.25],
                       "latitude_deg": 31.7, "longitude_deg": -64.2}}
    glide = {"scenario": {"name": "g", "vehicle": "hug-consistent", "duration_s": 200.0},
             "inputs": {"buoyancy_change_N": -0.5}, "output": {"dt_s": 10.0}}
    a = run_scenario(scenario_from_dict({**glide, "environment": table}))
    b = run_scenario(scenario_from_dict({**glide, "scenario": {**glide["scenario"],
                                                              "environment":
                                                              "subtropical-summer"}}))
    np.testing.assert_array_equal(a.states, b.states)
    still = run_scenario(scenario_from_dict(glide))
    assert not np.allclose(a.states, still.states)  # the sea is not the vehicle's water
    assert "sea_water_density" in a.sea_variables()


def test_run_scenario_environment_override():
    glide = {"scenario": {"name": "g", "vehicle": "hug-consistent", "duration_s": 50.0},
             "output": {"dt_s": 10.0}}
    with pytest.raises(ScenarioError, match="cannot stay afloat|cannot"):
        # hug-consistent is neutral in fresh water; in the sea it is 17 N light: fine,
        # it floats; so make it heavy: a vehicle neutral in water denser than the sea
        run_scenario(scenario_from_dict(glide), environment=load_environment(
            {"water": {"density_kgm3": 990.0}}))
    run = run_scenario(scenario_from_dict(glide), environment="subtropical-summer")
    assert run.model.environment.name == "subtropical-summer"


def test_too_heavy_vehicle_is_reported_before_the_run_with_the_margin():
    glide = {"scenario": {"name": "g", "vehicle": "hug-consistent", "duration_s": 50.0,
                          "environment": "heavy"},
             "output": {"dt_s": 10.0}}
    with pytest.raises(EnvironmentConfigError, match="unknown environment 'heavy'"):
        scenario_from_dict(glide)
    glide["scenario"].pop("environment")
    glide["environment"] = {"water": {"density_kgm3": 985.0}}
    with pytest.raises(ScenarioError) as err:
        run_scenario(scenario_from_dict(glide))
    message = str(err.value)
    # 70.2 kg in 0.0702 m^3 of 985 kg/m^3 water: 1.053 kg heavy, less the engine's 1 N
    expected = 0.0702 * 985.0 * 9.8 + 1.0 - 70.2 * 9.8
    assert "cannot stay afloat" in message and f"{expected:.3g} N" in message


@pytest.mark.parametrize("change, message", [
    ({"environment": {"water": {"depth_m": [0, 10, 5], "density_kgm3": [1025, 1026, 1027]}}},
     "increase strictly"),
    ({"environment": {"water": {"depth_m": [0, 10], "temperature_C": [10, 10],
                                "practical_salinity": [35, 45], "latitude_deg": 50,
                                "longitude_deg": 0}}}, r"45(\.0)? is outside"),
    ({"environment": {"water": {"depth_m": [0, 20000], "density_kgm3": [1025, 1050]}}},
     "deeper than any ocean"),
    ({"environment": {"current": {"depth_m": [0, 10]}}}, "needs depth_m and at least one"),
    ({"environment": {"currents": {}}}, "unknown field"),
    ({"scenario": {"start_time": "yesterday"}}, "start_time = 'yesterday'"),
    ({"scenario": {"start_latitude_deg": 95.0, "start_longitude_deg": 0.0}},
     "start_latitude_deg = 95"),
])
def test_bad_environment_in_a_scenario_names_the_field(change, message):
    data = {"scenario": {"name": "g", "vehicle": "hug-consistent", "duration_s": 50.0}}
    for key, value in change.items():
        data[key] = {**data.get(key, {}), **value}
    with pytest.raises(EnvironmentConfigError, match=message):
        scenario_from_dict(data)


def test_mission_ballast_needs_an_environment():
    data = {"name": "m", "vehicle": "hug-consistent", "ballast_depth_m": 20.0,
            "legs": [{"mode": "drift", "duration_s": 10.0}]}
    with pytest.raises(MissionFileError, match="give environment too"):
        mission_from_dict(data)


def test_stratified_mission_trims_at_its_turn_depths():
    """hug-survey-stratified: ballasted neutral at 25 m, so the dive (trimmed at the
    bottom turn, in denser water) needs more negative buoyancy change than the same glide
    trimmed at 25 m, and the climb (at the top turn) more positive."""
    from hugsim.analysis import trim_glide
    plan = plan_mission("hug-survey-stratified")
    model = plan.model
    assert model.net_buoyancy_N(25.0) == pytest.approx(0.0, abs=1e-9)
    leg = plan.legs[0]
    mid_dive = trim_glide(model, -leg.leg.glide_angle_deg, leg.leg.speed_ms, depth_m=25.0)
    db = model.input_names.index("buoyancy_change")
    assert leg.dive.u[db] < mid_dive.u[db] - 0.1
    mid_climb = trim_glide(model, leg.leg.glide_angle_deg, leg.leg.speed_ms, depth_m=25.0)
    assert leg.climb.u[db] > mid_climb.u[db] + 0.05
    # the buoyancy the water adds between the turns is what the trims differ by
    gain = model.net_buoyancy_N(leg.leg.bottom_depth_m) - model.net_buoyancy_N(25.0)
    assert mid_dive.u[db] - leg.dive.u[db] == pytest.approx(gain, rel=1e-6)


def test_hug_survey_cannot_be_trimmed_across_the_north_sea_thermocline():
    """The physics the stratified example is about: across a North Sea summer thermocline
    (2.2 kg/m^3 between 5 and 40 m, 1.5 N on this hull) the 1 N buoyancy engine cannot
    trim hug-survey's glides, and the error says which glide and why."""
    mission = load_mission("hug-survey")
    import dataclasses
    mission = dataclasses.replace(mission, environment="north-sea-summer", ballast_depth_m=25.0)
    with pytest.raises(MissionFileError, match="cannot be trimmed"):
        plan_mission(mission)


def test_hug_survey_stratified_completes_and_reports_its_margin():
    flown = run_mission("hug-survey-stratified")
    assert flown.result.status == "completed" and flown.result.valid
    margin = flown.summary()["buoyancy_margin"]
    assert margin["depth_m"] > 45.0
    assert margin["climb_N"] > 0.0 > margin["dive_N"]
    assert "buoyancy margin" in flown.report()
    lat = flown.result.sea_variables()["latitude"][0]
    assert lat[0] == pytest.approx(31.7)


def test_cli_run_and_mission_take_an_environment(cli, workdir):
    code, out, err = cli("run", "paper-glide", "--environment", "subtropical-summer",
                         "--duration", "100", "--no-figures", "-o", "glide")
    assert code == 0, err
    summary = json.loads((workdir / "glide" / "summary.json").read_text())
    assert summary["environment"] == "subtropical-summer"
    with xr.open_dataset(workdir / "glide" / "run.nc") as ds:
        assert ds.attrs["environment"] == "subtropical-summer"
        assert float(ds["sea_water_density"][0]) == pytest.approx(
            load_environment("subtropical-summer").water.at(0.0)[0])
    # hug-survey's glides cannot be trimmed across the North Sea's summer thermocline
    code, _, err = cli("mission", "hug-survey", "--environment", "north-sea-summer",
                       "--ballast-depth", "25", "--no-figures", "-o", "survey")
    assert code == 2 and "cannot be trimmed" in err and "Traceback" not in err
    assert not (workdir / "survey").exists()


def test_models_in_one_environment_share_its_packed_water(hug):
    """An ensemble makes a model per run: the environment packs its tables once, every
    model reads the same array, and it is what packing the tables gives."""
    from hugsim import GliderModel
    from hugsim.core.environment import pack_water
    env = load_environment("subtropical-summer-sheared")
    a, b = GliderModel(hug, "6dof", environment=env), GliderModel(hug, "6dof", environment=env)
    assert a.water is b.water
    w, c = env.water, env.current
    fresh = pack_water(w.depth_m, w.density_kgm3, w.temperature_C, w.pressure_Pa,
                       c.times_s, c.depth_m, c.velocity_ms)
    np.testing.assert_array_equal(a.water, fresh)
