"""No command deletes or overwrites what hugsim did not write; concurrent writers are
refused; a kill at any moment leaves the previous result, the new one or nothing.

Each case is one of the data-loss failures of the reliability issue, re-created from the
command line. The result checks are independent of hugsim.outputs: a directory is whole
when its marker lists exactly its files with their SHA-256 (hashed here with hashlib),
a sweep file when it opens and holds every run it says it holds.
"""

from __future__ import annotations

import hashlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import xarray as xr

HUGSIM = [sys.executable, "-m", "hugsim.cli"]
SWEEP = """
[sweep]
scenario = "paper-thruster"
duration_s = {duration}
runs = {runs}
seed = 3
executor = "serial"
[random]
"damping.X_uu" = {{kind = "relative_uniform", nominal_fraction = 0.2}}
[output]
dt_s = 1.0
"""
CALIBRATION = """
[calibration]
name = "{name}"
vehicle = "hug-consistent"
[free."thruster.max_thrust_N"]
lower = 3.0
upper = 10.0
[[target]]
scenario = "paper-thruster"
metric = "max_surge_speed"
value = 0.75
sigma = 0.001
"""


def _snapshot(folder: Path) -> dict[str, bytes | None]:
    return {str(p.relative_to(folder)): (p.read_bytes() if p.is_file() else None)
            for p in sorted(folder.rglob("*"))}


def _whole(out: Path) -> dict:
    """The result's marker, after checking that it lists exactly the files, by hash."""
    marker = json.loads((out / ".hugsim-result").read_text())
    assert {p.name for p in out.iterdir()} - {".hugsim-result"} == set(marker["files"])
    for name, digest in marker["files"].items():
        assert hashlib.sha256((out / name).read_bytes()).hexdigest() == digest, name
    return json.loads((out / "summary.json").read_text())


def _no_traceback(err: str) -> None:
    assert "Traceback" not in err, err


# ------------------------------------------------------------------- user folders

def test_a_user_folder_with_a_hugsim_like_summary_is_never_replaced(cli, workdir):
    proj = workdir / "proj"
    (proj / "src").mkdir(parents=True)
    (proj / "data").mkdir()
    (proj / "summary.json").write_text('{"hugsim_version": "0.1.0", "mine": true}')
    (proj / "src" / "main.py").write_text("print('hello')\n")
    (proj / "data" / "m.csv").write_text("a,b\n1,2\n")
    before = _snapshot(proj)
    for argv in (("run", "paper-thruster", "--no-figures", "--duration", "5", "-o", proj),
                 ("mission", "hug-survey", "--no-figures", "-o", proj)):
        code, out, err = cli(*argv)
        assert code == 2 and "refusing to replace" in err and str(proj) in err
        _no_traceback(err)
        assert _snapshot(proj) == before


def test_files_added_to_a_result_are_never_deleted_by_the_next_run(cli, workdir):
    out = workdir / "res"
    code, _, err = cli("run", "paper-thruster", "--no-figures", "--duration", "5", "-o", out)
    assert code == 0, err
    (out / "notes.txt").write_text("my notes")
    (out / "analysis").mkdir()
    (out / "analysis" / "fit.py").write_text("x = 1\n")
    before = _snapshot(out)
    code, _, err = cli("run", "paper-glide", "--no-figures", "--duration", "5", "-o", out)
    assert code == 2 and "did not write" in err and "notes.txt" in err
    assert _snapshot(out) == before


def test_a_result_edited_by_its_user_is_not_replaced(cli, workdir):
    out = workdir / "res"
    assert cli("run", "paper-thruster", "--no-figures", "--duration", "5", "-o", out)[0] == 0
    with open(out / "run.csv", "a") as f:
        f.write("# checked by hand\n")
    before = _snapshot(out)
    code, _, err = cli("run", "paper-thruster", "--no-figures", "--duration", "6", "-o", out)
    assert code == 2 and "changed since hugsim wrote them: run.csv" in err
    assert _snapshot(out) == before


def test_a_symlinked_output_is_refused_before_the_run(cli, workdir):
    (workdir / "real").mkdir()
    (workdir / "link").symlink_to(workdir / "real")
    code, out, err = cli("run", "paper-thruster", "--no-figures", "-o", workdir / "link")
    assert code == 2 and "symbolic link" in err and out == ""
    assert list((workdir / "real").iterdir()) == []


def test_an_output_below_a_file_is_refused(cli, workdir):
    (workdir / "f.txt").write_text("keep")
    code, _, err = cli("run", "paper-thruster", "--no-figures", "-o", workdir / "f.txt" / "r")
    assert code == 2 and "is not a directory" in err
    _no_traceback(err)
    assert (workdir / "f.txt").read_text() == "keep"


# ---------------------------------------------------------------------- sweep -o

def _sweep_config(workdir: Path, runs: int = 4, duration: float = 20.0) -> Path:
    path = workdir / "sweep.toml"
    path.write_text(SWEEP.format(runs=runs, duration=duration))
    return path


@pytest.mark.parametrize("case", ["text-file", "directory", "below-a-file", "symlink"])
def test_sweep_output_is_checked_before_the_runs(cli, workdir, monkeypatch, case):
    import hugsim.ensemble.sweep as sweep

    def must_not_run(*args, **kwargs):
        raise AssertionError("the ensemble ran before its output was checked")

    monkeypatch.setattr(sweep, "sweep_from_config", must_not_run)
    config = _sweep_config(workdir)
    (workdir / "precious.txt").write_text("my notes")
    (workdir / "a-dir").mkdir()
    (workdir / "target.nc").write_text("x")
    (workdir / "link.nc").symlink_to(workdir / "target.nc")
    out = {"text-file": "precious.txt", "directory": "a-dir",
           "below-a-file": "precious.txt/s.nc", "symlink": "link.nc"}[case]
    code, _, err = cli("sweep", config, "-o", out)
    assert code == 2, err
    _no_traceback(err)
    assert (workdir / "precious.txt").read_text() == "my notes"
    assert list((workdir / "a-dir").iterdir()) == []


def test_a_sweep_replaces_its_own_earlier_file(cli, workdir):
    config = _sweep_config(workdir, runs=2)
    for _ in range(2):
        code, _, err = cli("sweep", config, "-o", "s.nc")
        assert code == 0, err
    with xr.open_dataset(workdir / "s.nc", engine="h5netcdf") as ds:
        assert ds.sizes["run"] == 2 and ds.attrs["hugsim_output"] == "ensemble"
    # the sweep and its figure, replaced in place: no leftovers beside them
    assert sorted(p.name for p in workdir.iterdir()) == [".hugsim-files", "s.nc", "s.png",
                                                         "sweep.toml"]


# ----------------------------------------------------------------- calibrate names

@pytest.mark.parametrize("name", ["../pyproject", "VICTIM", "a/b", "..", ".hidden", ""])
def test_a_calibration_name_is_a_name_not_a_path(cli, workdir, name):
    victim = workdir / "victim.toml"
    victim.write_text("[tool]\nkeep = true\n")
    (workdir / "pyproject.toml").write_text("[project]\nname = 'mine'\n")
    name = str(victim.with_suffix("")) if name == "VICTIM" else name
    (workdir / "sub").mkdir()
    (workdir / "sub" / "cal.toml").write_text(CALIBRATION.format(name=name))
    before = _snapshot(workdir)
    code, out, err = cli("calibrate", workdir / "sub" / "cal.toml")
    assert code == 2 and "calibration.name" in err and "not a plain name" in err
    assert out == ""
    assert _snapshot(workdir) == before  # nothing written, no results/ folder


def test_a_vehicle_name_that_is_a_path_is_not_used_as_a_file_name(cli, workdir, hug_text):
    text = hug_text.replace('name = "hug-consistent"', 'name = "../../escaped"', 1)
    (workdir / "v.toml").write_text(text)
    (workdir / "cal.toml").write_text(CALIBRATION.format(name="x").replace(
        'name = "x"\n', "").replace('"hug-consistent"', '"v.toml"'))
    code, _, err = cli("calibrate", "cal.toml")
    assert code == 2 and "set calibration.name" in err
    assert sorted(p.name for p in workdir.iterdir()) == ["cal.toml", "v.toml"]


def test_calibrate_refuses_to_replace_a_file_it_did_not_write(cli, workdir, monkeypatch):
    import hugsim.calibrate as calibrate

    monkeypatch.setattr(calibrate, "calibrate", lambda *a, **k: pytest.fail("fit ran"))
    (workdir / "cal.toml").write_text(CALIBRATION.format(name="c"))
    (workdir / "mine.toml").write_text("[vehicle]\nname = 'mine'\n")
    code, _, err = cli("calibrate", "cal.toml", "-o", "mine.toml")
    assert code == 2 and "mine.toml exists and hugsim did not write it" in err
    assert "--force" in err
    assert (workdir / "mine.toml").read_text() == "[vehicle]\nname = 'mine'\n"


# ---------------------------------------------------------- concurrency and kills

def _start(argv, cwd: Path) -> subprocess.Popen:
    return subprocess.Popen([*HUGSIM, *map(str, argv)], cwd=cwd, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def _wait_for_lock(folder: Path, proc: subprocess.Popen, timeout: float = 60.0) -> None:
    end = time.monotonic() + timeout
    while not any(p.name.endswith("hugsim-lock") for p in folder.iterdir()):
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < end, "the first run never took its lock"
        time.sleep(0.02)


def test_two_concurrent_runs_into_one_location(workdir):
    first = _start(["run", "paper-thruster", "--no-figures", "--duration", "3000", "--dt",
                    "0.01", "-o", "res"], workdir)
    _wait_for_lock(workdir, first)
    second = subprocess.run([*HUGSIM, "run", "paper-glide", "--no-figures", "-o", "res"],
                            cwd=workdir, capture_output=True, text=True)
    assert second.returncode == 2 and "another hugsim process" in second.stderr
    _no_traceback(second.stderr)
    _, err = first.communicate(timeout=300)
    assert first.returncode == 0, err
    assert _whole(workdir / "res")["t_final_s"] == 3000.0


def _kill_at(argv, cwd: Path, delay: float) -> None:
    proc = _start(argv, cwd)
    time.sleep(delay)
    proc.send_signal(signal.SIGKILL)
    proc.communicate()


def _timed(argv, cwd: Path) -> float:
    start = time.monotonic()
    done = subprocess.run([*HUGSIM, *map(str, argv)], cwd=cwd, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return time.monotonic() - start


FRACTIONS = (0.2, 0.5, 0.7, 0.8, 0.9, 0.97)  # of the job's own wall time


@pytest.mark.parametrize("command", ["run", "mission"])
def test_a_kill_at_any_moment_leaves_the_old_result_or_the_new(workdir, command):
    """The old result is a short run (or the survey's first 600 s); the killed job writes a
    longer one with figures, so that kills fall in the run, the plotting and the swap."""
    if command == "run":
        old = ["run", "paper-thruster", "--duration", "7", "--no-figures", "-o", "res"]
        new = ["run", "paper-thruster", "--duration", "400", "-o", "res"]
    else:
        survey = workdir / "survey.toml"
        from hugsim.files import builtin_dir
        survey.write_text((builtin_dir("data/missions") / "hug-survey.toml").read_text())
        old = ["mission", survey, "--no-figures", "-o", "res"]
        new = ["mission", survey, "-o", "res"]
    _timed(old, workdir)
    old_result = _identity(workdir / "res")
    span = _timed(new, workdir)
    new_result = _identity(workdir / "res")
    assert new_result != old_result
    seen = []
    for fraction in FRACTIONS:
        if not seen or seen[-1] == "new":
            _timed(old, workdir)
        _kill_at(new, workdir, fraction * span)
        visible = {p.name for p in workdir.iterdir() if not p.name.startswith(".")}
        assert "res" in visible and visible <= {"res", "survey.toml"}, visible
        found = _identity(workdir / "res")
        assert found in (old_result, new_result)
        seen.append("new" if found == new_result else "old")
    _timed(old, workdir)  # the next run cleans what the kills left
    assert [p.name for p in workdir.iterdir() if p.name.startswith(".")] == []
    assert "old" in seen, seen  # the kills did land during the job


def _identity(out: Path) -> tuple:
    """Which result ``out`` holds: its files and simulated time (after checking it whole)."""
    summary = _whole(out)
    return tuple(sorted(p.name for p in out.iterdir())), summary["t_final_s"]


def test_a_kill_during_a_sweep_keeps_the_previous_file(workdir):
    config = _sweep_config(workdir, runs=40, duration=200.0)
    small = workdir / "small.toml"
    small.write_text(SWEEP.format(runs=2, duration=20.0))
    _timed(["sweep", small, "-o", "s.nc"], workdir)
    span = _timed(["sweep", config, "-o", "s.nc"], workdir)
    runs = 40
    for fraction in FRACTIONS:
        if runs == 40:
            _timed(["sweep", small, "-o", "s.nc"], workdir)
        _kill_at(["sweep", config, "-o", "s.nc"], workdir, fraction * span)
        with xr.open_dataset(workdir / "s.nc", engine="h5netcdf") as ds:
            runs = ds.sizes["run"]
            assert runs in (2, 40) and int(ds["status"].size) == runs
        assert sorted(p.name for p in workdir.iterdir() if not p.name.startswith(".")) == [
            "s.nc", "s.png", "small.toml", "sweep.toml"]
    _timed(["sweep", small, "-o", "s.nc"], workdir)
    # nothing hidden is left but the record of the files written (no lock, no staging)
    assert [p.name for p in workdir.iterdir() if p.name.startswith(".")] == [".hugsim-files"]


def test_ctrl_c_is_a_one_line_message_and_exit_130(workdir):
    proc = _start(["run", "paper-thruster", "--duration", "3000", "--dt", "0.01", "-o", "res"],
                  workdir)
    _wait_for_lock(workdir, proc)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "interrupted" in err and "Traceback" not in err
    assert not (workdir / "res").exists()
    assert [p.name for p in workdir.iterdir()] == []


# ------------------------------------------------------- sweeps that lose nothing

# small chunks, so that runs are finished soon after the workers start
PROCESS_SWEEP = SWEEP.replace('executor = "serial"',
                              'executor = "processes"\nn_jobs = 2\nchunk_size = 20')


def _loky_workers(pid: int) -> list[int]:
    """The loky worker processes that ``pid`` started (from /proc)."""
    found = []
    for entry in Path("/proc").iterdir():
        try:
            ppid = int((entry / "stat").read_text().rpartition(")")[2].split()[1])
            if ppid == pid and b"LokyProcess" in (entry / "cmdline").read_bytes():
                found.append(int(entry.name))
        except (OSError, ValueError, IndexError):
            continue
    return found


def _start_sweep_with_workers(workdir: Path, runs: int, duration: float):
    config = workdir / "big.toml"
    config.write_text(PROCESS_SWEEP.format(runs=runs, duration=duration))
    proc = subprocess.Popen([*HUGSIM, "sweep", config, "-o", "s.nc"], cwd=workdir,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)  # its own group, as a shell job
    end = time.monotonic() + 120
    # the workers have started, imported hugsim (seconds of CPU) and begun running: each
    # has used 3 s of CPU (the fixed wait this replaces was longer than a whole sweep on a
    # fast machine)
    while len(_loky_workers(proc.pid)) < 2 or min(
            _cpu_seconds(w) for w in _loky_workers(proc.pid)) < 3.0:
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < end, "the sweep's workers never started"
        time.sleep(0.05)
    return proc


def _cpu_seconds(pid: int) -> float:
    """User + system CPU time of a process [s] (0 if it is gone)."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rpartition(")")[2].split()
    except OSError:
        return 0.0
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc")
def test_a_killed_sweep_worker_loses_no_run(workdir):
    proc = _start_sweep_with_workers(workdir, runs=8000, duration=60.0)
    os.kill(_loky_workers(proc.pid)[0], signal.SIGKILL)
    out, err = proc.communicate(timeout=600)
    assert proc.returncode == 0, err
    _no_traceback(err)
    assert "worker processes died 1 time(s) (exit code {SIGKILL(-9)})" in out
    with xr.open_dataset(workdir / "s.nc", engine="h5netcdf") as ds:
        assert ds.sizes["run"] == 8000 and set(ds.status.values) == {"completed"}
        assert ds.attrs["complete"] == 1
        assert json.loads(ds.attrs["worker_deaths_json"]) == ["exit code {SIGKILL(-9)}"]


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc")
def test_ctrl_c_during_a_sweep_writes_its_finished_runs_beside_the_output(workdir):
    small = workdir / "small.toml"
    small.write_text(SWEEP.format(runs=2, duration=20.0))
    _timed(["sweep", small, "-o", "s.nc"], workdir)
    before = (workdir / "s.nc").read_bytes()
    proc = _start_sweep_with_workers(workdir, runs=40000, duration=60.0)
    start = time.monotonic()
    os.killpg(proc.pid, signal.SIGINT)  # Ctrl-C in a terminal: the whole process group
    _, err = proc.communicate(timeout=120)
    assert time.monotonic() - start < 30
    assert proc.returncode == 130, err
    _no_traceback(err)
    assert err.strip().count("\n") == 0 and "written to s.incomplete.nc" in err, err
    assert (workdir / "s.nc").read_bytes() == before  # the complete earlier sweep is kept
    with xr.open_dataset(workdir / "s.incomplete.nc", engine="h5netcdf") as ds:
        finished = ds.reason.values != "interrupted"
        assert ds.attrs["complete"] == 0 and ds.attrs["n_finished"] == finished.sum() > 0
        assert set(ds.status.values[finished]) == {"completed"}
        assert ds.sizes["run"] == 40000 and finished.sum() < 40000
    assert sorted(p.name for p in workdir.iterdir() if not p.name.startswith(".")) == [
        "big.toml", "s.incomplete.nc", "s.nc", "s.png", "small.toml"]


if os.name != "posix":  # pragma: no cover
    pytest.skip("POSIX signals and flock", allow_module_level=True)
