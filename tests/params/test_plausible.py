"""Unit slips and capsizing vehicles are findings (the reliability issue): each of the
slips the issue tried passed validation before; now each is named, and the presets, real
vehicles, pass."""

from __future__ import annotations

import pytest

from hugsim.ensemble import vary_vehicle
from hugsim.params import load_vehicle, preset_names, validate_vehicle

SLIPS = [
    ({"vehicle.length_m": 2300.0}, "vehicle.length_m", "not mm"),                 # mm
    ({"vehicle.diameter_m": 240.0}, "vehicle.diameter_m", "not mm"),
    ({"hydrostatics.displaced_volume_m3": 70.2}, "hydrostatics.displaced_volume_m3",
     "not litres"),                                                               # litres
    ({"environment.water_density_kgm3": 1.0}, "environment.water_density_kgm3", "water"),
    ({"rigid_body.mass_kg": 70200.0}, "rigid_body.mass_kg", "not g"),             # grams
    ({"elevator.min_deg": -1000.0, "elevator.max_deg": 1000.0}, "elevator.max_deg",
     "degrees"),
    ({"rigid_body.cg_m[2]": -0.05}, "rigid_body.cg_m[2]", "capsizes"),            # CG above CB
    ({"buoyancy_engine.volume_max_L": 750.0}, "buoyancy_engine.volume_max_L", "litres"),
    ({"moving_mass.stroke_max_m": 15.0}, "moving_mass.stroke_max_m", "in m"),
    ({"environment.gravity_ms2": 98.0}, "environment.gravity_ms2", "gravity"),
]


@pytest.mark.parametrize("changes, field, hint", SLIPS, ids=[s[1] for s in SLIPS])
def test_a_unit_slip_is_a_finding_naming_the_field(hug, changes, field, hint):
    findings = [f for f in validate_vehicle(vary_vehicle(hug, changes)) if f.field == field]
    assert findings and hint in findings[0].rule, validate_vehicle(vary_vehicle(hug, changes))


@pytest.mark.parametrize("name", preset_names())
def test_the_presets_are_plausible(name):
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        vehicle = load_vehicle(name, allow_unphysical=True)
    words = ("outside [", "cylinder", "neutral", "capsizes", "+-90", "half the hull", "20 %")
    assert not [f for f in validate_vehicle(vehicle) if any(w in f.rule for w in words)]


def test_a_capsizing_vehicle_is_refused_by_run_and_never_valid(cli, workdir, hug_text,
                                                              toml_edit):
    (workdir / "top.toml").write_text(toml_edit(hug_text, "rigid_body", "cg_m",
                                                "[0.0, 0.0, -0.05]"))
    code, _, err = cli("run", "paper-thruster", "--vehicle", "top.toml", "--no-figures",
                       "--duration", "20")
    assert code == 2 and "capsizes" in err and "--allow-unphysical" in err
    code, _, err = cli("run", "paper-thruster", "--vehicle", "top.toml", "--no-figures",
                       "--duration", "20", "--allow-unphysical", "-o", "out")
    assert code == 1 and "physically inconsistent" in err
    import json
    summary = json.loads((workdir / "out" / "summary.json").read_text())
    assert summary["valid"] is False and any("capsizes" in f
                                             for f in summary["vehicle_findings"])
