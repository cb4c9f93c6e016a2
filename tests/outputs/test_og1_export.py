"""The OG1.0 export of a simulated mission, checked against the OceanGliders OG1.0
specification (OG_Format-v1.0.0 of the OG format manual: its tables of mandatory global
attributes, dimension, coordinates, GPS, trajectory, platform and deployment variables,
and the PHASE vocabulary), not against the writer's own output."""

from __future__ import annotations

import re

import h5netcdf
import numpy as np
import pytest
import xarray as xr

from hugsim.cli import main
from hugsim.export import export_og1

from .test_cf_compliance import acdd_findings, cf_report, failures

START = "2025-06-15T12:00:00Z"
LAT, LON = 31.7, -64.2

# OG1.0, "Global attributes": those marked mandatory
MANDATORY_GLOBALS = (
    "title", "platform", "platform_vocabulary", "id", "contributor_name",
    "contributor_email", "contributor_role", "contributor_role_vocabulary",
    "contributing_institutions", "contributing_institutions_role",
    "contributing_institutions_role_vocabulary", "rtqc_method", "start_date",
    "date_created", "featureType", "Conventions")
OG1_DATE = re.compile(r"\d{8}T\d{6}")  # "Formatted string: YYYYmmddTHHMMss"
EPOCH = "seconds since 1970-01-01T00:00:00Z"
# OG1.0 "Coordinates" and "GPS variables": (name, standard_name, units), double on
# N_MEASUREMENTS; DEPTH's "metres" is written with its UDUNITS symbol m
ON_MEASUREMENTS = (
    ("TIME", None, EPOCH), ("LATITUDE", "latitude", "degrees_north"),
    ("LONGITUDE", "longitude", "degrees_east"), ("DEPTH", "depth", "m"),
    ("TIME_GPS", None, EPOCH), ("LATITUDE_GPS", "latitude", "degrees_north"),
    ("LONGITUDE_GPS", "longitude", "degrees_east"))
# "Trajectory name", "Platform information", "Deployment information": mandatory
STRINGS = ("TRAJECTORY", "WMO_IDENTIFIER", "PLATFORM_MODEL", "PLATFORM_SERIAL_NUMBER")
DEPLOYMENT = ("DEPLOYMENT_TIME", "DEPLOYMENT_LATITUDE", "DEPLOYMENT_LONGITUDE")
# vocabularyCollection/phase.md
PHASE_IDS = {"unknown": 0, "ascent": 1, "descent": 2, "surfacing": 3, "parking": 4,
             "inflexion": 5, "propelled": 6, "transition": 7}


@pytest.fixture(scope="module")
def survey(tmp_path_factory):
    """hug-survey flown (``hugsim mission``) and exported (``hugsim export og1``) with a
    start time and position given on the command line (the mission has none)."""
    base = tmp_path_factory.mktemp("og1")
    assert main(["mission", "hug-survey", "-o", str(base / "survey"), "--no-figures"]) == 0
    out = base / "survey-og1.nc"
    assert main(["export", "og1", str(base / "survey"), "-o", str(out), "--start-time",
                 START, "--start-latitude", str(LAT), "--start-longitude", str(LON)]) == 0
    return base, out


def test_mandatory_global_attributes(survey):
    with xr.open_dataset(survey[1]) as ds:
        attrs = ds.attrs
    assert not [a for a in MANDATORY_GLOBALS if not str(attrs.get(a, "")).strip()]
    assert OG1_DATE.fullmatch(attrs["start_date"]) and OG1_DATE.fullmatch(
        attrs["date_created"])
    assert attrs["start_date"] == "20250615T120000"
    assert attrs["featureType"] == "trajectory"
    assert attrs["Conventions"] == "CF-1.10, ACDD-1.3, OG-1.0"
    # id = <platform_serial>_<start_date>_<data_mode>
    with xr.open_dataset(survey[1]) as ds:
        serial = str(ds["PLATFORM_SERIAL_NUMBER"].values)
    assert attrs["id"] == f"{serial}_{attrs['start_date']}_simulated"
    assert attrs["simulated"] == 1 and "SIMULATED" in attrs["comment"]


def test_mandatory_variables_with_names_units_and_dtypes(survey):
    with h5netcdf.File(survey[1], "r") as f:
        assert list(f.dimensions) == ["N_MEASUREMENTS"]
        assert f.dimensions["N_MEASUREMENTS"].isunlimited()
        for name, standard_name, units in ON_MEASUREMENTS:
            var = f[name]
            assert var.dimensions == ("N_MEASUREMENTS",) and var.dtype == np.float64, name
            assert var.attrs["units"] == units, name
            if standard_name:
                assert var.attrs["standard_name"] == standard_name, name
        for name in STRINGS:
            assert f[name].shape == () and f[name].dtype.kind in "OSU", name
        assert f["TRAJECTORY"].attrs["cf_role"] == "trajectory_id"
        for name in DEPLOYMENT:
            assert f[name].shape == () and f[name].dtype == np.float64, name
        assert f["PHASE"].dtype == np.int8 and "phase_vocabulary" in f["PHASE"].attrs
        assert f["PROFILE_NUMBER"].dtype.kind == "i"
        for name in ("PITCH", "ROLL", "HEADING"):
            assert f[name].attrs["units"] == "degree"
        assert f["PRES"].attrs["units"] == "dbar"


def test_the_values_are_the_mission_in_og1_terms(survey):
    base, out = survey
    with xr.open_dataset(base / "survey" / "run.nc", decode_times=False) as run, \
            xr.open_dataset(out) as og1:
        t = run["time"].values
        depth = og1["DEPTH"].values
        np.testing.assert_array_equal(depth, run["depth"].values)
        seconds = (og1["TIME"].values - np.datetime64("2025-06-15T12:00:00")) \
            / np.timedelta64(1, "s")
        np.testing.assert_allclose(seconds, t, atol=1e-6)
        assert og1["DEPLOYMENT_LATITUDE"] == LAT and og1["DEPLOYMENT_LONGITUDE"] == LON
        np.testing.assert_allclose(og1["PITCH"].values, np.degrees(run["theta"].values))
        phase = og1["PHASE"].values
        meanings = run["phase"].attrs["flag_meanings"].split()
        mission = np.array(meanings)[run["phase"].values]
        for hugsim_phase, og1_phase in (("descent", "descent"), ("ascent", "ascent"),
                                        ("inflection", "inflexion"),
                                        ("surface", "surfacing"),
                                        ("propelled", "propelled")):
            assert np.all(phase[mission == hugsim_phase] == PHASE_IDS[og1_phase])
        # physically: descending while the depth grows, ascending while it shrinks
        rate = np.gradient(depth, t)
        assert np.mean(rate[phase == PHASE_IDS["descent"]] > 0) > 0.95
        assert np.mean(rate[phase == PHASE_IDS["ascent"]] < 0) > 0.95
        profiles = og1["PROFILE_NUMBER"].values
        assert np.all(np.diff(profiles) >= 0)
        cores = np.isin(phase, (1, 2))
        starts = cores & ~np.concatenate(([False], cores[:-1] & (phase[1:] == phase[:-1])))
        assert profiles[-1] == starts.sum() > 2
        fixes = np.isfinite(og1["LATITUDE_GPS"].values)
        assert 1 <= fixes.sum() <= np.sum(np.diff((phase == 3).astype(int)) == -1) + 1
        assert np.all(phase[fixes] == PHASE_IDS["surfacing"])
        assert np.all(depth[fixes] < 1.0)
        np.testing.assert_array_equal(og1["LATITUDE_GPS"].values[fixes],
                                      og1["LATITUDE"].values[fixes])


def test_the_export_is_cf_compliant(survey, tmp_path):
    report = cf_report(survey[1], tmp_path)
    assert not failures(report)
    assert report["scored_points"] == report["possible_points"]
    assert not acdd_findings(survey[1], tmp_path)


def test_format_og1_writes_og1_beside_the_run(tmp_path):
    out = tmp_path / "m"
    assert main(["mission", "hug-survey-stratified", "-o", str(out), "--no-figures",
                 "--format", "og1"]) == 0
    with xr.open_dataset(out / "og1.nc") as og1, xr.open_dataset(out / "run.nc") as run:
        assert og1.attrs["start_date"] == "20250615T120000"
        np.testing.assert_allclose(og1["LATITUDE"].values, run["latitude"].values)
        np.testing.assert_allclose(og1["DENSITY"].values, run["sea_water_density"].values)


def test_format_og1_without_a_place_fails_before_running(tmp_path, capsys):
    out = tmp_path / "m"
    assert main(["mission", "hug-survey", "-o", str(out), "--format", "og1"]) == 2
    assert "start_time" in capsys.readouterr().err and not out.exists()


def test_export_refuses_what_it_cannot_or_must_not_do(survey, tmp_path, capsys):
    base, _ = survey
    assert main(["export", "og1", str(base / "survey"), "-o", str(tmp_path / "x.nc")]) == 2
    assert "--start-time" in capsys.readouterr().err
    foreign = tmp_path / "notes.nc"
    foreign.write_text("mine")
    assert main(["export", "og1", str(base / "survey"), "-o", str(foreign), "--start-time",
                 START, "--start-latitude", "1", "--start-longitude", "2"]) == 2
    assert foreign.read_text() == "mine"
    assert main(["export", "og1", str(tmp_path), "-o", str(tmp_path / "y.nc")]) == 2
    assert "run.nc" in capsys.readouterr().err


def test_export_writes_the_og1_file_name_by_default(survey, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    path = export_og1(survey[0] / "survey", start_time=START, latitude_deg=LAT,
                      longitude_deg=LON)
    assert path.name == "hug-consistent_20250615T120000_simulated.nc" and path.exists()


def test_a_time_outside_og1s_range_is_refused(survey, tmp_path, capsys):
    """OG1.0 gives TIME valid_min 1e9 and valid_max 4e9 s since 1970 (2001 to 2096): a
    run placed in 1900 would write times a reader masks as invalid; refused, nothing
    written."""
    base, _ = survey
    out = tmp_path / "old.nc"
    assert main(["export", "og1", str(base / "survey"), "-o", str(out), "--start-time",
                 "1900-01-01T00:00:00Z", "--start-latitude", "1", "--start-longitude",
                 "2"]) == 2
    assert "valid_min" in capsys.readouterr().err and not out.exists()


@pytest.mark.parametrize("scenario", ["paper-thruster", "paper-glide"])
def test_a_plain_runs_phase_is_propelled_where_its_thruster_pushes(tmp_path, scenario):
    """Outside a mission the phases come from the depth, as for measured data; where the
    run's thrust is on, OG1's PHASE is "propelled" (a thruster run was 90 % "inflexion")."""
    run = tmp_path / "r"
    assert main(["run", scenario, "--no-figures", "-o", str(run)]) == 0
    out = tmp_path / "og1.nc"
    assert main(["export", "og1", str(run), "-o", str(out), "--start-time", START,
                 "--start-latitude", str(LAT), "--start-longitude", str(LON)]) == 0
    with h5netcdf.File(run / "run.nc", "r") as f:
        thrust = f["input_thrust"][:]
    with xr.open_dataset(out) as ds:
        phase = ds["PHASE"].values
    assert phase.shape == thrust.shape
    np.testing.assert_array_equal(phase == PHASE_IDS["propelled"], thrust > 0)
    assert (thrust > 0).any() == (scenario == "paper-thruster")


def test_the_phase_flag_meanings_are_the_vocabularys_words(survey):
    """OG1's phase vocabulary spells the turn "inflexion"; flag_meanings lists the codes'
    words in code order."""
    with xr.open_dataset(survey[1]) as ds:
        attrs = ds["PHASE"].attrs
    words = sorted(PHASE_IDS, key=PHASE_IDS.get)
    assert attrs["flag_meanings"].split() == words
    assert list(attrs["flag_values"]) == [PHASE_IDS[w] for w in words]
