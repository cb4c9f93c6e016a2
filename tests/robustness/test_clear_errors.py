"""Inputs that gave a traceback (exit 3) or were accepted silently, from the "Every file,
every format" issue: each is now exit 2 naming the field or path, or a finding."""

from __future__ import annotations

import h5py
import pytest

START = ["--start-time", "2025-06-15T12:00:00Z", "--start-latitude", "54.2",
         "--start-longitude", "7.9"]


def _clean_error(code: int, err: str, *names: str) -> None:
    assert code == 2, err
    assert "Traceback" not in err and "internal error" not in err
    for name in names:
        assert name in err, (name, err)


def _vehicle(workdir, hug_text, old: str, new: str, name: str = "v.toml"):
    assert old in hug_text
    (workdir / name).write_text(hug_text.replace(old, new, 1))
    return workdir / name


def test_a_massless_vehicle_is_refused_even_when_unphysical_is_allowed(cli, workdir,
                                                                        hug_text):
    v = _vehicle(workdir, hug_text, "mass_kg = 70.2", "mass_kg = 0.0")
    code, _, err = cli("run", "paper-thruster", "--vehicle", v, "--allow-unphysical",
                       "--no-figures", "-o", "r")
    _clean_error(code, err, "rigid_body.mass_kg = 0", "--allow-unphysical")
    assert not (workdir / "r").exists()


@pytest.mark.parametrize("value, says", [("1.01325", "not bar"), ("1e308", "outside")])
def test_a_hull_pressure_in_the_wrong_unit_is_a_finding(cli, workdir, hug_text, value, says):
    v = workdir / "v.toml"
    v.write_text(hug_text + f"\n[energy]\ninternal_pressure_Pa = {value}\n")
    code, out, _ = cli("vehicle", "validate", v)
    assert code == 1 and "energy.internal_pressure_Pa" in out and says in out
    code, _, err = cli("run", "paper-thruster", "--vehicle", v, "--no-figures", "-o", "r")
    _clean_error(code, err, "energy.internal_pressure_Pa")


def test_a_run_file_whose_vehicle_json_is_broken_names_the_attribute(cli, workdir):
    assert cli("run", "paper-thruster", "--no-figures", "--duration", "5", "-o", "r")[0] == 0
    with h5py.File(workdir / "r" / "run.nc", "a") as f:
        f.attrs["vehicle_parameters_json"] = "not json {"
    code, _, err = cli("export", "og1", "r", *START, "-o", "x.nc")
    _clean_error(code, err, "run.nc", "vehicle_parameters_json", "not json {")
    assert not (workdir / "x.nc").exists()


def test_an_output_path_beyond_path_max_is_a_clear_error(cli, workdir):
    deep = "/".join(["d" * 250] * 17)  # every name fits, the path does not
    code, _, err = cli("run", "paper-thruster", "--no-figures", "--duration", "1", "-o",
                       deep)
    _clean_error(code, err, "bytes long")
    assert sorted(p.name for p in workdir.iterdir()) == []


def test_a_cg_in_millimetres_is_named_first_as_a_unit_slip(cli, workdir, hug_text):
    """A CG in mm also makes principal moments negative and M not positive definite;
    the first finding names cg_m and the slip, the others follow from it."""
    v = _vehicle(workdir, hug_text, "cg_m = [0.087, 0.0, 0.0113]", "cg_m = [87.0, 0.0, 11.3]")
    code, out, _ = cli("vehicle", "validate", v)
    lines = [line for line in out.splitlines() if line.startswith("  - ")]
    assert code == 1 and len(lines) >= 2
    assert lines[0].startswith("  - rigid_body.cg_m = [87.0, 0.0, 11.3]: outside the hull")
    assert "not mm" in lines[0]


def _declaring(path, n: int = 3_000_000_000):
    """A netCDF file of a few kB whose variables declare n values each (nothing written:
    HDF5 stores no unwritten chunk)."""
    import h5netcdf

    with h5netcdf.File(path, "w") as f:
        f.dimensions = {"N_MEASUREMENTS": n}
        for name in ("TIME", "DEPTH", "TEMP", "PSAL"):
            f.create_variable(name, ("N_MEASUREMENTS",), "f8", chunks=(1_000_000,))
    assert path.stat().st_size < 100_000
    return path


def test_an_input_file_that_declares_billions_of_values_is_refused_before_reading(
        cli, workdir):
    _declaring(workdir / "huge.nc")
    (workdir / "env.toml").write_text('[water]\nfile = "huge.nc"\n')
    code, _, err = cli("run", "paper-thruster", "--environment", "env.toml", "--no-figures",
                       "-o", "r")
    _clean_error(code, err, "huge.nc", "9.6e+10", "HUGSIM_MAX_INPUT_BYTES")
    from hugsim.errors import UserError
    from hugsim.flightdata import read_og1
    with pytest.raises(UserError, match="HUGSIM_MAX_INPUT_BYTES"):
        read_og1(workdir / "huge.nc")


def test_a_run_beyond_the_machines_memory_is_a_clear_error(cli, workdir, monkeypatch):
    """With the output limit raised past the machine: a 7 TiB grid is exit 2 saying what
    was asked and what the machine has free, and leaves no output folder."""
    monkeypatch.setenv("HUGSIM_MAX_OUTPUT_BYTES", "1e15")
    code, _, err = cli("run", "paper-thruster", "--dt", "1e-9", "--no-figures", "-o", "r")
    _clean_error(code, err, "not enough memory", "TiB", "GiB of memory free")
    assert not (workdir / "r").exists()
