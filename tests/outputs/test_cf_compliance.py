"""The files hugsim writes pass the IOOS compliance-checker's CF-1.10 suite with no
failures: a run, a mission and a sweep (compliance-checker is a test extra)."""

from __future__ import annotations

import json

import pytest

from hugsim.ensemble.sweep import sweep_from_config
from hugsim.mission import run_mission
from hugsim.scenario import run_scenario

runner = pytest.importorskip("compliance_checker.runner",
                             reason="compliance-checker is a test extra")


def cf_report(path, tmp_path) -> dict:
    runner.CheckSuite.load_all_available_checkers()
    out = tmp_path / f"{path.stem}-cf.json"
    runner.ComplianceChecker.run_checker(str(path), ["cf:1.10"], 0, "normal",
                                         output_filename=str(out), output_format="json")
    return json.loads(out.read_text())["cf:1.10"]


def failures(report: dict) -> list[str]:
    """The failed high-priority checks (CF errors), with their messages."""
    return [f"{p['name']}: {p['msgs']}" for p in report["high_priorities"]
            if p["value"][0] < p["value"][1]]


def test_run_file_is_cf_compliant(tmp_path):
    run = run_scenario("paper-thruster", duration_s=50.0)
    report = cf_report(run.to_netcdf(tmp_path / "run.nc"), tmp_path)
    assert not failures(report)
    assert report["scored_points"] == report["possible_points"]  # no warnings either


def test_mission_file_is_cf_compliant(tmp_path):
    flown = run_mission("hug-survey-stratified")
    flown.write_files(tmp_path, figures=False)
    report = cf_report(tmp_path / "run.nc", tmp_path)
    assert not failures(report)
    assert report["scored_points"] == report["possible_points"]


def test_sweep_file_has_no_cf_failures(tmp_path):
    config = tmp_path / "sweep.toml"
    config.write_text('[sweep]\nvehicle = "hug-consistent"\nduration_s = 20.0\nruns = 3\n'
                      'seed = 1\n[random]\n"damping.X_uu" = {kind = "relative_uniform", '
                      'nominal_fraction = 0.1}\n[output]\ndt_s = 1.0\ntrajectories = true\n')
    ds = sweep_from_config(config)
    path = tmp_path / "s.nc"
    ds.to_netcdf(path, engine="h5netcdf")
    assert not failures(cf_report(path, tmp_path))


def test_the_check_can_fail(tmp_path):
    """A file with the old plain-seconds time and 'deg' units fails (the check works)."""
    import h5netcdf
    path = tmp_path / "old.nc"
    with h5netcdf.File(path, "w") as f:
        f.dimensions = {"time": 2}
        f.attrs["Conventions"] = "CF-1.10"
        t = f.create_variable("time", ("time",), "f8")
        t[:] = [0.0, 1.0]
        t.attrs.update({"units": "s", "standard_name": "time", "axis": "T"})
        v = f.create_variable("pitch_deg", ("time",), "f8")
        v[:] = [0.0, 1.0]
        v.attrs.update({"units": "deg", "long_name": "pitch"})
    found = " ".join(failures(cf_report(path, tmp_path)))
    assert "since" in found and "deg" in found
