"""``hugsim mission``: fly a mission, write its results, report the legs; bad files exit 2
and write nothing; --list."""

from __future__ import annotations

import contextlib
import io
import json
import re
from importlib import resources
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import hugsim
from hugsim.cli import main
from hugsim.energy import CONSUMERS
from hugsim.mission import PHASES, load_mission

SURVEY = "hug-survey"
SURVEY_TEXT = resources.files("hugsim").joinpath(f"data/missions/{SURVEY}.toml").read_text()


@pytest.fixture(scope="module")
def survey(tmp_path_factory):
    """``hugsim mission hug-survey`` run once, in a fresh working directory (default output
    directory): (exit code, stdout, stderr, working directory)."""
    work = tmp_path_factory.mktemp("mission")
    out, err = io.StringIO(), io.StringIO()
    with pytest.MonkeyPatch.context() as mp, contextlib.redirect_stdout(out), \
            contextlib.redirect_stderr(err):
        mp.chdir(work)
        code = main(["mission", SURVEY])
    return code, out.getvalue(), err.getvalue(), work


@pytest.fixture(scope="module")
def summary(survey):
    return json.loads((survey[3] / "results" / SURVEY / "summary.json").read_text())


def _bad_file(directory: Path, old: str, new: str) -> Path:
    assert SURVEY_TEXT.count(old) == 1, old
    path = directory / "bad-survey.toml"
    path.write_text(SURVEY_TEXT.replace(old, new))
    return path


def test_survey_writes_its_files(survey):
    code, out, err, work = survey
    assert code == 0, err
    folder = work / "results" / SURVEY
    names = {p.name for p in folder.iterdir()}
    assert {"run.nc", "run.csv", "summary.json", "mission.png"} <= names
    assert all((folder / n).stat().st_size > 0 for n in names)
    # no stray temporary directory next to it
    assert [p.name for p in (work / "results").iterdir()] == [SURVEY]
    assert f"results/{SURVEY}" in out


def test_summary_legs_energy_adds_up_to_the_total(summary):
    mission = load_mission(SURVEY)
    assert summary["mission"] == SURVEY and summary["valid"] is True
    legs = summary["legs"]
    assert [leg["leg"] for leg in legs] == list(range(1, len(mission.legs) + 1))
    assert [leg["mode"] for leg in legs] == [leg.mode for leg in mission.legs]
    total = summary["energy"]["total_J"]
    assert sum(leg["total_energy_J"] for leg in legs) == pytest.approx(total, rel=1e-6)
    for c in CONSUMERS:  # and per consumer
        assert sum(leg["energy_J"][c] for leg in legs) == pytest.approx(
            summary["energy"]["energy_J"][c], rel=1e-6, abs=1e-9)
    # the legs tile the run in time
    assert legs[0]["start_s"] == 0.0 and legs[-1]["end_s"] == summary["t_final_s"]
    for a, b in zip(legs, legs[1:], strict=False):
        assert a["end_s"] == b["start_s"]


def test_netcdf_and_csv_have_leg_and_phase(survey, summary):
    folder = survey[3] / "results" / SURVEY
    with xr.open_dataset(folder / "run.nc", engine="h5netcdf", decode_times=False) as ds:
        n = ds.sizes["time"]
        assert ds["leg"].shape == ds["phase"].shape == ds["time"].shape == (n,)
        leg, phase = ds["leg"].values, ds["phase"].values
        assert ds["phase"].attrs["flag_meanings"].split() == list(PHASES)
        assert ds["time"].values[-1] == pytest.approx(summary["t_final_s"])
    assert np.all(np.diff(leg) >= 0) and set(leg) == set(range(1, len(summary["legs"]) + 1))
    assert set(phase) <= set(range(len(PHASES)))
    # the first sample of each leg is at its start time
    starts = [entry["start_s"] for entry in summary["legs"]]
    with xr.open_dataset(folder / "run.nc", engine="h5netcdf", decode_times=False) as ds:
        t = ds["time"].values
    first = [t[np.argmax(leg == k)] for k in range(1, len(starts) + 1)]
    np.testing.assert_allclose(first, starts)
    header = (folder / "run.csv").read_text().splitlines()[0].split(",")
    assert "leg [1]" in header and "phase [1]" in header
    assert len((folder / "run.csv").read_text().splitlines()) == n + 1


def test_printed_leg_table_matches_the_summary(survey, summary):
    out = survey[1]
    for leg in summary["legs"]:
        row = next((line for line in out.splitlines()
                    if re.match(rf"{leg['leg']}\s+{leg['mode']}\s", line)), None)
        assert row is not None, out
        assert f"{leg['start_s']:.6g}-{leg['end_s']:.6g}" in row
        assert f"{leg['total_energy_J'] / 3600:.4g}" in row
        if leg["mode"] == "glide":
            worst = max(abs(t["error_m"]) for t in leg["turns"])
            assert f"max |error| {worst:.2f} m" in row
        if leg["mode"] == "propelled":
            assert f"settled after {leg['settled_after_s']:.4g} s" in row
            assert f"{leg['max_depth_error_after_settling_m']:.2f} m" in row
    match = re.search(r"energy used\s+([0-9.]+) Wh", out)
    assert match and float(match.group(1)) == pytest.approx(summary["energy"]["total_Wh"],
                                                            rel=1e-3)


@pytest.mark.parametrize("old, new, words", [
    ('mode = "propelled"', 'mode = "hover"', ["leg 2", "mode", "'hover'"]),
    ("bottom_depth_m = 40.0\n", "bottom_depth_m = 4.0\n",
     ["leg 1", "shallow-yoyos", "top_depth_m", "bottom_depth_m", "wrong order"]),
])
def test_bad_mission_file_exits_2_and_writes_nothing(cli, workdir, old, new, words):
    path = _bad_file(workdir, old, new)
    before = sorted(p.name for p in workdir.iterdir())
    code, out, err = cli("mission", path)
    assert code == 2
    assert err.startswith(f"hugsim: error: {path}: ")  # the file as given
    for word in words:
        assert word in err, err
    assert "Traceback" not in err and out == ""
    assert sorted(p.name for p in workdir.iterdir()) == before  # no results/ at all
    code, _, _ = cli("mission", path, "-o", workdir / "out" / "m")
    assert code == 2 and not (workdir / "out").exists()


def test_unknown_mission_and_no_argument_exit_2(cli, workdir):
    code, _, err = cli("mission", "no-such-mission")
    assert code == 2 and "no-such-mission" in err and SURVEY in err
    code, _, err = cli("mission")
    assert code == 2 and "--list" in err
    assert not (workdir / "results").exists()


def test_refuses_to_replace_a_foreign_directory_before_flying(cli, workdir):
    target = workdir / "precious"
    target.mkdir()
    (target / "notes.txt").write_text("keep me")
    code, out, err = cli("mission", SURVEY, "-o", target, "--no-figures")
    assert code == 2 and "refusing to replace" in err and out == ""
    assert [p.name for p in target.iterdir()] == ["notes.txt"]


def test_list_shows_the_builtin_missions(cli, workdir):
    code, out, _ = cli("mission", "--list")
    assert code == 0
    assert re.search(rf"^{SURVEY}\s+longitudinal\s+vehicle hug-consistent", out, re.M)
    assert not (workdir / "results").exists()


def test_help_explains_the_mission_file(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["mission", "--help"])
    assert exc.value.code == 0
    text = capsys.readouterr().out
    for word in ("docs/missions.md", "[[legs]]", "glide", "propelled", "surface", "drift",
                 "--list", "--no-figures", "-o OUTDIR"):
        assert word in text


def test_diverged_mission_exits_1_with_its_data_written(cli, workdir, monkeypatch):
    from hugsim.mission import run as mission_run

    original = mission_run.HoldStepper.advance

    def advance(self, t, x, u, hold_s):
        if t >= 100.0:
            return None, hugsim.Outcome(hugsim.StopReason.NONFINITE, t, t, names=("u",),
                                        detail="injected by the test")
        return original(self, t, x, u, hold_s)

    monkeypatch.setattr(mission_run.HoldStepper, "advance", advance)
    for leg in (mission_run._Glide, mission_run._Propelled):  # every sample through advance
        monkeypatch.setattr(leg, "compiled", lambda self: False)
    code, out, err = cli("mission", SURVEY, "-o", workdir / "div")
    assert code == 1
    assert "INVALID RESULT" in out and "marked invalid" in err
    s = json.loads((workdir / "div" / "summary.json").read_text())
    assert s["status"] == "diverged" and s["valid"] is False
    assert len(s["legs"]) == 1 and s["legs"][0]["end_s"] == pytest.approx(100.0)
    assert {"run.nc", "run.csv", "mission.png"} <= {p.name for p in (workdir / "div").iterdir()}
    with xr.open_dataset(workdir / "div" / "run.nc", engine="h5netcdf", decode_times=False) as ds:
        # samples 0, 1, ..., 100 s: the last one is the state the failed step started from
        assert ds.attrs["valid_result"] == 0 and ds["time"].values[-1] == 100.0


def test_current_override(cli, workdir):
    """--current replaces the file's current_ms (the longitudinal survey takes no east
    component: exit 2, nothing written)."""
    code, out, err = cli("mission", SURVEY, "--current", "0.1,0,0", "--no-figures", "-o",
                         workdir / "c")
    assert code == 0, err
    summary = json.loads((workdir / "c" / "summary.json").read_text())
    assert summary["current_ms"] == [0.1, 0.0, 0.0]
    transect = summary["legs"][1]
    assert transect["end_s"] - transect["start_s"] == pytest.approx(674, abs=3)
    code, out, err = cli("mission", SURVEY, "--current", "0,0.1,0", "-o", workdir / "e")
    assert code == 2 and "no east component" in err and not (workdir / "e").exists()
