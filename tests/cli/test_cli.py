"""The ``hugsim`` command line: run, scenarios, vehicle list/show/validate, --help."""

from __future__ import annotations

import importlib
import json
import math
import re
import shutil
import subprocess
import sys
import textwrap
import tomllib
from importlib import resources
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from hugsim.cli import main

V_TERMINAL = math.sqrt(5.555 / 8.9)        # hug-consistent: sqrt(max_thrust_N / |X_uu|)


def _scenario_file(directory: Path, name: str, body: str) -> Path:
    path = directory / f"{name}.toml"
    path.write_text(textwrap.dedent(f"""\
        [scenario]
        name = "{name}"
        vehicle = "hug-consistent"
        model = "longitudinal"
        duration_s = 10.0
        """) + textwrap.dedent(body))
    return path


def _csv_column(path: Path, column: str) -> np.ndarray:
    header = path.read_text().splitlines()[0].split(",")
    table = np.loadtxt(path, skiprows=1, delimiter=",", ndmin=2)
    return table[:, header.index(column)]


def _tree(directory: Path) -> list[str]:
    return sorted(str(p.relative_to(directory)) for p in directory.rglob("*"))


# ----------------------------------------------------------------------------- run


def test_run_paper_thruster(cli, workdir):
    code, out, err = cli("run", "paper-thruster", "--no-figures", "--duration", "200")
    assert code == 0, err
    folder = workdir / "results" / "paper-thruster"
    assert sorted(p.name for p in folder.iterdir()) == [".hugsim-result", "run.csv", "run.nc",
                                                       "summary.json"]
    # no stray temporary directory next to it
    assert [p.name for p in (workdir / "results").iterdir()] == ["paper-thruster"]
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["status"] == "completed" and summary["valid"] is True
    assert summary["scenario"] == "paper-thruster" and summary["t_final_s"] == 200.0
    assert summary["max_surge_speed_ms"] == pytest.approx(V_TERMINAL, rel=0.01)
    # the three files agree with one another
    u_csv = _csv_column(folder / "run.csv", "u [m/s]")
    t_csv = _csv_column(folder / "run.csv", "time [s]")
    assert u_csv.max() == pytest.approx(summary["max_surge_speed_ms"], rel=1e-9)
    assert t_csv[np.argmax(u_csv)] == pytest.approx(summary["time_of_max_surge_speed_s"])
    assert t_csv[-1] == pytest.approx(200.0)
    with xr.open_dataset(folder / "run.nc", engine="h5netcdf", decode_times=False) as ds:
        assert ds.attrs["status"] == "completed" and ds.attrs["valid_result"] == 1
        np.testing.assert_allclose(ds["u"].values, u_csv, rtol=1e-9)
    # the printed table
    match = re.search(r"max surge speed\s+([0-9.]+) m/s", out)
    assert match, out
    assert float(match.group(1)) == pytest.approx(summary["max_surge_speed_ms"], abs=5e-5)
    assert "completed" in out and "results/paper-thruster" in out


def test_run_options_reach_the_run(cli, workdir):
    target = workdir / "elsewhere" / "r1"
    code, out, err = cli("run", "paper-thruster", "--no-figures", "--duration", "30",
                         "--dt", "0.5", "--method", "DOP853", "--rtol", "1e-8",
                         "--model", "6dof", "--output-dir", str(target))
    assert code == 0, err
    summary = json.loads((target / "summary.json").read_text())
    assert summary["model"] == "6dof"
    assert summary["solver"]["method"] == "DOP853" and summary["solver"]["rtol"] == 1e-8
    t = _csv_column(target / "run.csv", "time [s]")
    np.testing.assert_allclose(t, 0.5 * np.arange(61), atol=1e-9)
    assert not (workdir / "results").exists()


def test_run_with_actuator_dynamics_and_free_surface(cli, workdir):
    """--actuators: the thruster spins up as 1 - exp(-t / tau) (tau = 1 s, the preset's
    default) instead of stepping, the bladder ramps at the pump's rate and settles, the
    saturation record is in summary.json; --free-surface is accepted with it."""
    target = workdir / "act"
    code, out, err = cli("run", "paper-thruster", "--no-figures", "--duration", "20",
                         "--dt", "0.5", "--actuators", "--free-surface",
                         "-o", str(target))  # -o: as for hugsim mission
    assert code == 0, err
    t = _csv_column(target / "run.csv", "time [s]")
    thrust = _csv_column(target / "run.csv", "thrust_actual [1]")
    np.testing.assert_allclose(thrust, 1.0 - np.exp(-t / 1.0), atol=1e-5)
    bladder = _csv_column(target / "run.csv", "buoyancy_change_actual [N]")
    assert bladder[0] == 0.0 and bladder[-1] == pytest.approx(-1.0, abs=1e-4)
    summary = json.loads((target / "summary.json").read_text())
    assert summary["actuators"] is True and summary["free_surface"] is True
    assert set(summary["saturation"]) == {"buoyancy_change", "mass_shift", "elevator",
                                          "rudder", "thrust", "mass_roll"}
    assert summary["saturation"]["buoyancy_change"]["rate_s"] > 5.0  # 1 N at 0.1 N/s


def test_rerun_replaces_the_result_directory(cli, workdir):
    for duration in ("20", "10"):
        code, _, err = cli("run", "paper-thruster", "--no-figures", "--duration", duration)
        assert code == 0, err
    folder = workdir / "results" / "paper-thruster"
    assert json.loads((folder / "summary.json").read_text())["t_final_s"] == 10.0
    assert [p.name for p in (workdir / "results").iterdir()] == ["paper-thruster"]


def test_printed_vehicle_without_allow_unphysical_writes_nothing(cli, workdir):
    code, out, err = cli("run", "paper-3.4", "--vehicle", "latifah2023-printed",
                         "--no-figures")
    assert code == 2
    assert "physically inconsistent" in err and "--allow-unphysical" in err
    assert _tree(workdir) == []                     # no results/, no temporary directory


def test_printed_vehicle_with_allow_unphysical_diverges(cli, workdir):
    code, out, err = cli("run", "paper-3.4", "--vehicle", "latifah2023-printed",
                         "--no-figures", "--allow-unphysical")
    assert code == 1
    assert "diverged" in err
    assert "warning" in err and "physically inconsistent" in err
    assert "INVALID" in out
    results = workdir / "results"
    assert [p.name for p in results.iterdir()] == ["paper-3.4_latifah2023-printed"]
    folder = results / "paper-3.4_latifah2023-printed"
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["valid"] is False and summary["status"] == "diverged"
    assert summary["vehicle"] == "latifah2023-printed"
    assert summary["t_final_s"] < 1000.0
    t = _csv_column(folder / "run.csv", "time [s]")
    assert t[-1] <= summary["t_final_s"]
    with xr.open_dataset(folder / "run.nc", engine="h5netcdf", decode_times=False) as ds:
        assert ds.attrs["status"] == "diverged" and ds.attrs["valid_result"] == 0


def test_printed_signs_need_allow_unphysical(cli, workdir):
    code, _, err = cli("run", "paper-thruster", "--signs", "eq13-printed", "--no-figures")
    assert code == 2 and "allow" in err
    assert _tree(workdir) == []


def test_elevator_beyond_its_limit_is_bad_input(cli, workdir):
    path = _scenario_file(workdir, "big-elevator", """
        [inputs]
        thrust = 1.0
        elevator_deg = 30.0
        """)
    code, out, err = cli("run", str(path), "--no-figures")
    assert code == 2
    assert "elevator" in err and "30 deg" in err and "elevator.min_deg/max_deg" in err
    assert "[-20, 20] deg" in err
    assert not (workdir / "results").exists()
    assert _tree(workdir) == ["big-elevator.toml"]


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["run", "paper-9.9", "--no-figures"], ["paper-9.9"]),
        (["run", "paper-thruster", "--vehicle", "no-such-glider", "--no-figures"],
         ["no-such-glider"]),
        (["run", "paper-thruster", "--duration", "-5", "--no-figures"],
         ["argument --duration", "'-5' is not a finite number > 0"]),
        (["run", "paper-thruster", "--dt", "0", "--no-figures"], ["argument --dt"]),
        (["run", "missing.toml", "--no-figures"], ["missing.toml"]),
    ],
    ids=["unknown-scenario", "unknown-vehicle", "negative-duration", "zero-dt",
         "missing-file"],
)
def test_bad_input_exits_2_and_writes_nothing(cli, workdir, argv, words):
    code, _, err = cli(*argv)
    assert code == 2
    assert err.startswith("hugsim: error:") or "hugsim run: error: argument" in err
    for word in words:
        assert word in err
    assert _tree(workdir) == []


def test_scenario_file_errors_exit_2(cli, workdir):
    path = _scenario_file(workdir, "typo", """
        [inputs]
        thrust = 1.0
        [solvr]
        rtol = 1e-6
        """)
    code, _, err = cli("run", str(path), "--no-figures")
    assert code == 2 and "[solvr]" in err
    assert not (workdir / "results").exists()


def test_divergence_at_the_initial_state_is_exit_1(cli, workdir):
    path = _scenario_file(workdir, "too-fast", """
        [initial_state]
        u_ms = 20.0
        """)
    code, out, err = cli("run", str(path), "--no-figures")
    assert code == 1, err
    summary = json.loads((workdir / "results" / "too-fast" / "summary.json").read_text())
    assert summary["valid"] is False and summary["status"] == "diverged"
    assert "speed V_B" in summary["message"]


def test_run_with_lsoda(cli, workdir):
    code, _, err = cli("run", "paper-thruster", "--no-figures", "--duration", "20",
                       "--method", "LSODA")
    assert code == 0, err
    summary = json.loads((workdir / "results" / "paper-thruster" / "summary.json").read_text())
    assert summary["solver"]["method"] == "LSODA"


def test_empty_scenario_name_does_not_delete_other_results(cli, workdir):
    code, _, err = cli("run", "paper-thruster", "--no-figures", "--duration", "5")
    assert code == 0, err
    path = _scenario_file(workdir, "nameless", "")
    path.write_text(path.read_text().replace('name = "nameless"', 'name = ""'))
    cli("run", str(path), "--no-figures")
    assert (workdir / "results" / "paper-thruster" / "summary.json").is_file()


def test_scenario_name_cannot_leave_the_results_directory(cli, workdir):
    path = _scenario_file(workdir, "escape", "")
    path.write_text(path.read_text().replace('name = "escape"', 'name = "../escaped"'))
    code, _, _ = cli("run", str(path), "--no-figures")
    assert not (workdir / "escaped").exists()
    assert code == 2 or (workdir / "results").is_dir()


def test_output_dir_dot_keeps_the_working_directory(cli, workdir):
    assert Path.cwd().resolve() == workdir.resolve()      # the deletion stays in tmp_path
    (workdir / "precious.txt").write_text("keep me")
    try:
        cli("run", "paper-thruster", "--no-figures", "--duration", "5", "--output-dir", ".")
    except OSError:
        pass
    assert (workdir / "precious.txt").read_text() == "keep me"


def test_figures_are_written(cli, workdir):
    try:
        plotting = importlib.import_module("hugsim.plotting")
    except ImportError:
        pytest.skip("hugsim.plotting is not importable yet")
    if not hasattr(plotting, "save_figures"):
        pytest.skip("hugsim.plotting.save_figures does not exist yet")
    code, out, err = cli("run", "paper-thruster", "--duration", "20", "--dt", "0.5")
    assert code == 0, err
    folder = workdir / "results" / "paper-thruster"
    pngs = sorted(folder.glob("*.png"))
    assert pngs, sorted(p.name for p in folder.iterdir())
    for png in pngs:
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", png.name
        assert png.name in out
    assert {"run.nc", "run.csv", "summary.json"} <= {p.name for p in folder.iterdir()}
    assert [p.name for p in (workdir / "results").iterdir()] == ["paper-thruster"]


# ------------------------------------------------------------------------ vehicles


def test_validate_printed_vehicle_lists_its_findings(cli):
    code, out, _ = cli("vehicle", "validate", "latifah2023-printed")
    assert code == 1
    match = re.search(r"(\d+) finding\(s\)", out)
    assert match, out
    items = [line for line in out.splitlines() if line.startswith("  - ")]
    assert len(items) == int(match.group(1)) >= 3
    # findings that follow from the printed numbers alone:
    # Ixx = 100.2 > Iyy + Izz = 0.005 + 0.081 (triangle inequality of principal moments),
    # M_qdot = +30.05 (negative added inertia), M_uq = +4.85 (anti-damping)
    assert "triangle inequality" in out
    assert "M_qdot" in out
    assert "M_uq" in out


def test_validate_consistent_vehicle(cli):
    code, out, _ = cli("vehicle", "validate", "hug-consistent")
    assert code == 0
    assert "hug-consistent" in out and "no findings" in out


def _hug_mass_matrix() -> np.ndarray:
    """M_RB + M_A of hug-consistent from its TOML text (Fossen 2011, eq. 3.44)."""
    text = resources.files("hugsim").joinpath("data/vehicles/hug-consistent.toml").read_text()
    data = tomllib.loads(text)
    m = data["rigid_body"]["mass_kg"]
    xg, yg, zg = data["rigid_body"]["cg_m"]
    i = {k: data["rigid_body"]["inertia_kgm2"].get(k, 0.0)
         for k in ("Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz")}
    s = np.array([[0.0, -zg, yg], [zg, 0.0, -xg], [-yg, xg, 0.0]])
    inertia = np.array([[i["Ixx"], -i["Ixy"], -i["Ixz"]],
                        [-i["Ixy"], i["Iyy"], -i["Iyz"]],
                        [-i["Ixz"], -i["Iyz"], i["Izz"]]])
    mrb = np.block([[m * np.eye(3), -m * s], [m * s, inertia]])
    letters, rates = "XYZKMN", "uvwpqr"
    added = data["added_mass"]
    ma = -np.array([[added.get(f"{f}_{r}dot", 0.0) for r in rates] for f in letters])
    return mrb + ma


def test_show_prints_mass_and_eigenvalues(cli):
    code, out, _ = cli("vehicle", "show", "hug-consistent")
    assert code == 0
    assert "mass_kg = 70.2" in out
    assert re.search(r"weight W = 687\.9600 N, buoyancy B = 687\.9600 N", out), out
    block = re.search(r"eigenvalues of M_RB \+ M_A: \[([^\]]*)\]", out, re.S)
    assert block, out
    printed = np.array(sorted(float(v) for v in block.group(1).split()))
    expected = np.sort(np.linalg.eigvalsh(_hug_mass_matrix()))
    assert np.all(expected > 0)
    np.testing.assert_allclose(printed, expected, rtol=1e-3, atol=1e-4)
    assert "findings: none" in out


def test_show_printed_vehicle_lists_findings(cli):
    code, out, _ = cli("vehicle", "show", "latifah2023-printed")
    assert code == 0
    assert "findings (" in out and "'Iyy': 0.005" in out


def test_vehicle_list(cli):
    code, out, _ = cli("vehicle", "list")
    assert code == 0
    assert {"hug-consistent", "latifah2023-printed"} <= set(out.split())


def test_scenarios_lists_the_builtins(cli):
    code, out, _ = cli("scenarios")
    assert code == 0
    lines = out.strip().splitlines()
    names = [line.split()[0] for line in lines]
    assert {"paper-3.4", "paper-glide", "paper-thruster"} <= set(names)
    for line in lines:
        if line.split()[0] in ("paper-3.4", "paper-glide", "paper-thruster"):
            assert "longitudinal" in line and "hug-consistent" in line


# ---------------------------------------------------------------------------- help


@pytest.mark.parametrize(
    "argv",
    [["--help"], ["run", "--help"], ["scenarios", "--help"], ["vehicle", "--help"],
     ["vehicle", "list", "--help"], ["vehicle", "show", "--help"],
     ["vehicle", "validate", "--help"]],
    ids=lambda a: " ".join(a),
)
def test_every_subcommand_has_help(capsys, argv):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert out.startswith("usage: hugsim")
    assert " ".join(a for a in argv if a != "--help") in out


def test_run_help_documents_the_options(capsys):
    with pytest.raises(SystemExit):
        main(["run", "--help"])
    out = capsys.readouterr().out
    for option in ("--vehicle", "--model", "--duration", "--dt", "--method",
                   "--allow-unphysical", "--signs", "--output-dir", "--no-figures"):
        assert option in out


def test_missing_subcommand_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as exc:
        main([])
    assert exc.value.code == 2


def test_console_script_entry_point(tmp_path):
    script = Path(sys.executable).with_name("hugsim")
    if not script.exists():
        found = shutil.which("hugsim")
        assert found, "the hugsim console script is not installed"
        script = Path(found)
    proc = subprocess.run([str(script), "--help"], capture_output=True, text=True,
                          cwd=tmp_path, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("usage: hugsim")
    assert "run" in proc.stdout and "vehicle" in proc.stdout


def test_run_in_a_current(cli, workdir):
    code, out, err = cli("run", "paper-thruster", "--no-figures", "--duration", "20",
                         "--model", "6dof", "--current", "0.1,0.2,0", "-o", workdir / "c")
    assert code == 0, err
    summary = json.loads((workdir / "c" / "summary.json").read_text())
    assert summary["current_ms"] == [0.1, 0.2, 0.0]
    y = _csv_column(workdir / "c" / "run.csv", "y [m]")
    t = _csv_column(workdir / "c" / "run.csv", "time [s]")
    np.testing.assert_allclose(y, 0.2 * t, atol=1e-6)  # paper-thruster flies straight north


@pytest.mark.parametrize("value", ["0.1,0.2", "a,b,c", "0.1,nan,0"])
def test_run_rejects_a_bad_current(cli, value):
    code, _, err = cli("run", "paper-thruster", "--current", value)
    assert code == 2
    assert "argument --current" in err


# ---------------------------------------------------------------------- exit codes

def test_only_the_librarys_user_errors_exit_2(cli, workdir, monkeypatch):
    """A plain ValueError inside hugsim is a bug (exit 3, with its traceback); a UserError
    is bad input (exit 2, one line)."""
    import hugsim.scenario as scenario_module

    def broken(*args, **kwargs):
        raise ValueError("an internal invariant failed")

    monkeypatch.setattr(scenario_module, "load_scenario", broken)
    monkeypatch.setattr(sys.modules["hugsim.cli"], "load_scenario", broken)
    code, _, err = cli("run", "paper-thruster", "--no-figures")
    assert code == 3 and "Traceback" in err and "internal error" in err
    code, _, err = cli("run", "no-such-scenario", "--no-figures")
    assert code == 3  # the patched loader raises for any name
    monkeypatch.undo()
    code, _, err = cli("run", "no-such-scenario", "--no-figures")
    assert code == 2 and "Traceback" not in err and "no-such-scenario" in err


SWEEP = ('[sweep]\nvehicle = "hug-consistent"\nduration_s = 20.0\nruns = 3\nseed = 1\n'
         '[random]\n"damping.X_uu" = {kind = "relative_uniform", nominal_fraction = 0.1}\n')


def test_sweep_writes_its_figure_beside_the_netcdf(cli, workdir):
    """`hugsim sweep` wrote no figure; it writes OUT.png (with hugsim's name in its
    metadata), or OUT.svg, and none with --no-figure."""
    (workdir / "s.toml").write_text(SWEEP)
    code, out, _ = cli("sweep", "s.toml", "-o", "s.nc")
    assert code == 0 and "wrote s.png" in out
    assert (workdir / "s.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert b"hugsim figure" in (workdir / "s.png").read_bytes()
    code, out, _ = cli("sweep", "s.toml", "-o", "s.nc", "--figure-format", "svg")
    assert code == 0 and (workdir / "s.svg").read_text().lstrip().startswith("<?xml")
    code, out, _ = cli("sweep", "s.toml", "-o", "t.nc", "--no-figure")
    assert code == 0 and not (workdir / "t.png").exists()


def test_sweep_does_not_run_when_its_figure_would_replace_a_foreign_file(cli, workdir):
    (workdir / "s.toml").write_text(SWEEP)
    (workdir / "s.png").write_bytes(b"my own picture")
    code, _, err = cli("sweep", "s.toml", "-o", "s.nc")
    assert code == 2 and "s.png" in err
    assert (workdir / "s.png").read_bytes() == b"my own picture"
    assert not (workdir / "s.nc").exists()
