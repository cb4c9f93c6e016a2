"""``hugsim identify CONFIG -o OUT``: the preset it writes, its provenance header, and the
output rules (its own file replaced, a foreign one refused before any fit).

The data are the synthetic flight written as an OG1 file (tests/identify/conftest.py),
identified by one steady depth-rate stage (about 2 s).
"""

from __future__ import annotations

import hashlib
import re
import tomllib

import pytest

import hugsim.identify.run as identify_run
from hugsim.params import load_vehicle

from .conftest import TRUTH


def _header(text: str) -> str:
    lines = []
    for line in text.splitlines():
        if not line.startswith("#"):
            break
        lines.append(line[1:].strip())
    return "\n".join(lines)


def test_the_preset_loads_and_says_where_it_came_from(cli, quick_config):
    code, out, err = cli("identify", quick_config, "-o", "fitted.toml")
    assert code == 0, err
    path = quick_config.parent / "fitted.toml"
    assert "wrote fitted.toml" in out
    vehicle = load_vehicle(path)
    assert vehicle.name == "synthetic-identified"
    # a fit, not a copy: the values moved from the preset's 7.69 toward the truth's 10.0
    # (the OG1 reader recomputes the depth rate from the depth, so not all the way)
    assert vehicle.lift_drag.K_D0 == pytest.approx(TRUTH["lift_drag.K_D0"], rel=0.05)
    text = path.read_text()
    provenance = tomllib.loads(text)["provenance"]
    assert provenance["written_by"] == "hugsim identify"
    assert provenance["base_vehicle"] == "slocum-g1-shallow"
    header = _header(text)
    digest = hashlib.sha256((quick_config.parent / "flight.nc").read_bytes()).hexdigest()
    assert f"Data: flight.nc sha256={digest}" in header
    assert ("Masks: depth 5..inf m, |pitch| >= 10 deg, OG1 segments kept: ascent, descent"
            in header)
    assert re.search(r"split by profile: training profiles up to \d+ \(\d+ training, \d+ "
                     r"held-out samples\)", header)
    assert "Regenerate: hugsim identify quick.toml -o fitted.toml" in header
    assert re.search(r"lift_drag\.K_D0 = [\d.]+ \+- [\d.e-]+ in \[1, 40\]", header)
    # the fitted fields are marked in the body
    assert re.search(r"^K_D0 = [\d.]+ +# IDENTIFIED", text, re.M)


def test_running_again_replaces_its_own_file_but_not_once_edited(cli, quick_config):
    out = quick_config.parent / "fitted.toml"
    assert cli("identify", quick_config, "-o", out)[0] == 0
    assert cli("identify", quick_config, "-o", out)[0] == 0  # its own, unchanged
    out.write_text(out.read_text() + "\n# a line its user added\n")
    edited = out.read_bytes()
    code, _, err = cli("identify", quick_config, "-o", out)
    assert code == 2 and "changed since hugsim wrote it" in err and "--force" in err
    assert out.read_bytes() == edited  # still carries [provenance]: the hash tells
    code, _, err = cli("identify", quick_config, "-o", out, "--force")
    assert code == 0, err
    assert "a line its user added" not in out.read_text()
    load_vehicle(out)


def test_a_foreign_file_is_refused_before_the_fit(cli, quick_config, monkeypatch):
    """The output is checked before the flight is read: the identification must not run
    at all (it would raise here), and nothing is written beside the file."""
    def no_fit(*args, **kwargs):
        raise AssertionError("the fit ran before the output was checked")

    monkeypatch.setattr(identify_run, "run_identification", no_fit)
    folder = quick_config.parent
    code, _, err = cli("identify", quick_config, "-o", "new.toml")  # the patch bites
    assert code != 0 and "the fit ran before the output was checked" in err
    foreign = folder / "mine.toml"
    foreign.write_text("# my own notes\nkeep = true\n")
    before = sorted(p.name for p in folder.iterdir())
    code, out, err = cli("identify", quick_config, "-o", foreign)
    assert code == 2
    assert err.startswith("hugsim: error:") and "mine.toml" in err
    assert "Traceback" not in err
    assert foreign.read_text() == "# my own notes\nkeep = true\n"
    assert sorted(p.name for p in folder.iterdir()) == before


def test_the_default_output_is_the_name_beside_the_file(cli, quick_config):
    code, out, err = cli("identify", quick_config)
    assert code == 0, err
    assert load_vehicle(quick_config.parent / "synthetic-identified.toml").name == \
        "synthetic-identified"


def test_a_simulated_mission_exported_as_og1_can_be_identified(cli, workdir):
    """The loop of the formats: hugsim's own OG1 export (density, no temperature, mission
    phases with propelled legs) reads as flight data and identifies without error."""
    assert cli("mission", "hug-survey-stratified", "--format", "og1", "--no-figures",
               "-o", "m")[0] == 0
    (workdir / "id.toml").write_text(
        '[identify]\nname = "hug-back"\nvehicle = "hug-consistent"\ndata = "m/og1.nc"\n'
        '[[stage]]\ntarget = "depth_rate"\nvariant = "steady"\n[stage.free]\n'
        '"damping.X_uu" = [-20.0, -2.0]\n"hydrostatics.displaced_volume_m3" = [0.05, 0.2]\n')
    code, out, err = cli("identify", "id.toml")
    assert code == 0, err
    assert "wrote" in out and (workdir / "hug-back.toml").is_file()
