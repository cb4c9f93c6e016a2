"""Every command that writes one file keeps a file that hugsim did not write, or that its
user changed since: the data-loss cases of the "Every file, every format" issue, each
re-created from the command line.

Whether a file is kept is checked byte for byte against what the test wrote; a file
hugsim is expected to have written is checked by opening it with its format's own reader
(json, numpy, scipy.io, h5py), not with hugsim's.
"""

from __future__ import annotations

import json

import h5py
import numpy as np
import pytest
import scipy.io

from .test_clear_errors import START, _clean_error
from .test_data_loss import CALIBRATION

TRIM = ("trim", "level", "--speed", "0.5")
LINEARIZE = ("linearize", "hug-consistent", "--at", "level:0.79")


def _refused(code: int, err: str, path) -> None:
    """Exit 2, no traceback, the message names the path and --force."""
    _clean_error(code, err, str(path), "--force")


# ------------------------------------------------------------------- trim --json

def test_trim_json_keeps_a_user_file_and_says_force(cli, workdir, monkeypatch):
    import hugsim.analysis as analysis

    monkeypatch.setattr(analysis.TrimCase, "solve", lambda *a: pytest.fail("trim ran"))
    mine = workdir / "point.json"
    mine.write_text('{"mine": true}\n')
    code, _, err = cli(*TRIM, "--json", mine)
    _refused(code, err, mine)
    assert mine.read_text() == '{"mine": true}\n'


def test_trim_json_replaces_its_own_file_not_an_edited_one(cli, workdir):
    out = workdir / "point.json"
    for speed in ("0.5", "0.6"):  # the second run replaces the first's unchanged file
        code, _, err = cli("trim", "level", "--speed", speed, "--json", out)
        assert code == 0, err
    assert json.loads(out.read_text())["speed_ms"] == pytest.approx(0.6)
    out.write_text(out.read_text().replace("0.6", "0.65", 1))  # its user edits it
    edited = out.read_bytes()
    code, _, err = cli(*TRIM, "--json", out)
    _refused(code, err, out)
    assert "changed since hugsim wrote it" in err and out.read_bytes() == edited
    code, _, err = cli(*TRIM, "--json", out, "--force")  # asked for
    assert code == 0, err
    assert json.loads(out.read_text())["speed_ms"] == pytest.approx(0.5)


@pytest.mark.parametrize("case", ["missing-folder", "folder", "below-a-file"])
def test_trim_json_into_a_folder(cli, workdir, case):
    (workdir / "a-dir").mkdir()
    (workdir / "f.txt").write_text("keep")
    out = {"missing-folder": workdir / "new" / "deeper" / "p.json",
           "folder": workdir / "a-dir", "below-a-file": workdir / "f.txt" / "p.json"}[case]
    code, _, err = cli(*TRIM, "--json", out)
    assert "Traceback" not in err
    if case == "missing-folder":  # created, as every output's folders are
        assert code == 0, err
        assert json.loads(out.read_text())["kind"] == "level"
    else:
        assert code == 2 and str(out) in err
        assert list((workdir / "a-dir").iterdir()) == []
        assert (workdir / "f.txt").read_text() == "keep"


# ------------------------------------------------------------- linearize --save

@pytest.mark.parametrize("suffix", [".json", ".npz", ".mat"])
def test_linearize_save_keeps_a_user_file_before_the_work(cli, workdir, monkeypatch, suffix):
    import hugsim.analysis as analysis

    monkeypatch.setattr(analysis, "linearize", lambda *a, **k: pytest.fail("it ran"))
    mine = workdir / f"model{suffix}"
    mine.write_bytes(b"my own matrices")
    code, _, err = cli(*LINEARIZE, "--save", mine)
    _refused(code, err, mine)
    assert mine.read_bytes() == b"my own matrices"


@pytest.mark.parametrize("suffix", [".json", ".npz", ".mat"])
def test_linearize_save_into_a_missing_folder_and_again(cli, workdir, suffix):
    out = workdir / "models" / f"a{suffix}"
    for _ in range(2):  # the second replaces the first's unchanged file
        code, _, err = cli(*LINEARIZE, "--save", out)
        assert code == 0, err
    if suffix == ".json":
        A = np.array(json.loads(out.read_text())["A"])
    elif suffix == ".npz":
        A = np.load(out)["A"]
    else:
        A = scipy.io.loadmat(out)["A"]
    assert A.shape == (6, 6) and np.all(np.isfinite(A))


# ---------------------------------------------------------------- export og1

def _run(cli, out, vehicle=None, duration="5"):
    argv = ["run", "paper-thruster", "--no-figures", "--duration", duration, "-o", out]
    if vehicle is not None:
        argv += ["--vehicle", vehicle]
    code, _, err = cli(*argv)
    assert code == 0, err
    return out / "run.nc"


def test_export_names_its_default_file_inside_the_working_folder(cli, workdir, hug_text):
    """A vehicle named like a path (from its file, or from a run.nc someone sent) gives
    one safe file name in the working folder, never a path out of it."""
    (workdir / "inner").mkdir()
    (workdir / "v.toml").write_text(hug_text.replace('name = "hug-consistent"',
                                                     'name = "../../escaped"', 1))
    run = _run(cli, workdir / "r", vehicle=str(workdir / "v.toml"))
    with h5py.File(run, "r") as f:
        assert f.attrs["vehicle"] == "../../escaped"
    inner = workdir / "inner"
    code, out, err = cli("export", "og1", run, *START)
    assert code == 0, err
    written = [p for p in workdir.iterdir() if p.suffix == ".nc"]
    assert [p.name for p in written] == ["_.._escaped_20250615T120000_simulated.nc"]
    assert not list(workdir.parent.glob("*escaped*"))
    assert list(inner.iterdir()) == []


def test_two_runs_with_one_default_export_name_do_not_replace_each_other(cli, workdir):
    first, second = _run(cli, workdir / "a"), _run(cli, workdir / "b", duration="7")
    assert cli("export", "og1", first, *START)[0] == 0
    (name,) = [p for p in workdir.iterdir() if p.suffix == ".nc"]
    assert cli("export", "og1", first, *START)[0] == 0  # the same run again: replaced
    code, _, err = cli("export", "og1", second, *START)
    _refused(code, err, name.name)
    assert "of another input" in err and str(first) in err
    with h5py.File(name, "r") as f:  # still the first run's 5 s
        assert f["TIME"][-1] - f["TIME"][0] == pytest.approx(5.0)
    code, _, err = cli("export", "og1", second, *START, "-o", "second.nc")
    assert code == 0, err
    code, _, err = cli("export", "og1", second, *START, "--force")
    assert code == 0, err
    with h5py.File(name, "r") as f:
        assert f["TIME"][-1] - f["TIME"][0] == pytest.approx(7.0)


def test_export_keeps_an_edited_export(cli, workdir):
    run = _run(cli, workdir / "a")
    out = workdir / "x.nc"
    assert cli("export", "og1", run, *START, "-o", out)[0] == 0
    with h5py.File(out, "a") as f:  # its user adds a comment
        f.attrs["comment"] = "checked by hand"
    edited = out.read_bytes()
    code, _, err = cli("export", "og1", run, *START, "-o", out)
    _refused(code, err, out)
    assert out.read_bytes() == edited


# --------------------------------------------------------------------- copy

def test_copy_replaces_only_an_unedited_copy(cli, workdir):
    out = workdir / "mine.toml"
    assert cli("copy", "vehicle", "hug-consistent", "-o", out)[0] == 0
    assert cli("copy", "vehicle", "graver2005-slocum", "-o", out)[0] == 0  # unedited
    assert 'name = "graver2005-slocum"' in out.read_text()
    out.write_text(out.read_text() + "# my change\n")
    edited = out.read_bytes()
    code, _, err = cli("copy", "vehicle", "hug-consistent", "-o", out)
    _refused(code, err, out)
    assert out.read_bytes() == edited


def test_copy_with_a_300_byte_name_is_a_clear_error(cli, workdir):
    code, _, err = cli("copy", "vehicle", "hug-consistent", "-o", "n" * 300 + ".toml")
    assert code == 2 and "Traceback" not in err and "255" in err
    assert list(workdir.iterdir()) == []


# -------------------------------------------------------------------- sweep

SWEEP = """
[sweep]
scenario = "paper-thruster"
duration_s = 10
runs = 2
seed = 3
executor = "serial"
[random]
"damping.X_uu" = {kind = "relative_uniform", nominal_fraction = 0.2}
[output]
dt_s = 1.0
"""


def test_a_sweep_keeps_a_figure_its_user_edited(cli, workdir):
    (workdir / "s.toml").write_text(SWEEP)
    assert cli("sweep", "s.toml", "-o", "s.nc")[0] == 0
    with open(workdir / "s.png", "ab") as f:  # annotated by its user (any change counts)
        f.write(b"\0")
    before = {p.name: p.read_bytes() for p in workdir.iterdir()}
    code, _, err = cli("sweep", "s.toml", "-o", "s.nc")
    _refused(code, err, "s.png")
    assert {p.name: p.read_bytes() for p in workdir.iterdir()} == before


# ------------------------------------------------------------------ calibrate

def test_calibrate_keeps_a_vehicle_file_its_user_edited(cli, workdir, monkeypatch):
    """The file hugsim calibrate wrote, then changed by hand, still carries its
    [provenance] table: it is the hash that tells, not the tag."""
    import hugsim.calibrate as calibrate

    (workdir / "cal.toml").write_text(CALIBRATION.format(name="c"))
    code, _, err = cli("calibrate", "cal.toml", "-o", "c.toml")
    assert code == 0, err
    text = (workdir / "c.toml").read_text()
    assert 'written_by = "hugsim calibrate"' in text
    (workdir / "c.toml").write_text(text.replace("[environment]",
                                                 "# tuned by hand\n[environment]", 1))
    edited = (workdir / "c.toml").read_bytes()
    monkeypatch.setattr(calibrate, "calibrate", lambda *a, **k: pytest.fail("fit ran"))
    code, _, err = cli("calibrate", "cal.toml", "-o", "c.toml")
    _refused(code, err, "c.toml")
    assert "changed since hugsim wrote it" in err
    assert (workdir / "c.toml").read_bytes() == edited

