"""Bad identification input: each gives an error that names the field or the file, the
value and what is allowed; through the CLI, exit status 2 and no traceback."""

from __future__ import annotations

import re

import pytest

from hugsim.calibrate import FreeParameter
from hugsim.errors import MissingFileError, UserError
from hugsim.flightdata import FlightDataError
from hugsim.identify import (
    IdentificationError,
    Masks,
    identify,
    load_identify_config,
    run_identification,
)

from .conftest import QUICK_CONFIG

K_D0 = "lift_drag.K_D0"


def test_masks_that_leave_no_data_give_the_counts(settled_flight, preset):
    n = settled_flight.sizes["time"]
    with pytest.raises(IdentificationError, match=re.escape(
            f"(depth 1000..inf m, |pitch| >= 10 deg) leave 0 training and 0 held-out "
            f"samples of {n}; both need some")):
        identify(settled_flight, preset, [FreeParameter(K_D0, 1, 40)],
             masks=Masks(min_depth_m=1000.0))


def test_a_split_that_leaves_one_part_empty_gives_the_counts(settled_flight, preset):
    """The synthetic yo-yos drift deeper (the second half of the record is below 95 m):
    a mask at 70 m leaves the held-out half empty, and the message counts both parts."""
    with pytest.raises(IdentificationError, match=r"leave \d+ training and 0 held-out"):
        identify(settled_flight, preset, [FreeParameter(K_D0, 1, 40)], by="time",
             fraction=0.5, masks=Masks(max_depth_m=70.0))


def test_bounds_that_exclude_the_start_name_the_path_and_bounds(settled_flight, preset):
    with pytest.raises(IdentificationError, match=re.escape(
            "free.lift_drag.K_D0: the start value 7.69 lies outside its bounds [20, 40]")):
        identify(settled_flight, preset, [FreeParameter(K_D0, 20.0, 40.0)])


@pytest.mark.parametrize(("lower", "upper"), [(40.0, 1.0), (5.0, 5.0), (1.0, float("inf"))])
def test_lower_must_be_below_upper(settled_flight, preset, lower, upper):
    with pytest.raises(IdentificationError, match=re.escape(
            f"free.lift_drag.K_D0: bounds [{lower:g}, {upper:g}] must be finite with "
            "lower < upper")):
        identify(settled_flight, preset, [FreeParameter(K_D0, lower, upper)])


@pytest.mark.parametrize(("path", "says"), [
    ("lift_drag.K_DX", "unknown field of [lift_drag] (valid paths: lift_drag.K_D0"),
    ("nosuch.K_D0", "unknown section 'nosuch'")])
def test_an_unknown_parameter_path_is_named(settled_flight, preset, path, says):
    with pytest.raises(UserError, match=re.escape(f"parameter path '{path}': {says}")):
        identify(settled_flight, preset, [FreeParameter(path, 1, 40)])


@pytest.mark.parametrize(("key", "value", "allowed"), [
    ("target", "roll", "depth_rate, pitch"), ("variant", "fast", "steady, dynamic")])
def test_unknown_target_or_variant(settled_flight, preset, key, value, allowed):
    with pytest.raises(IdentificationError, match=re.escape(
            f"{key} = '{value}'; allowed: {allowed}")):
        identify(settled_flight, preset, [FreeParameter(K_D0, 1, 40)], **{key: value})


def test_a_flight_without_a_needed_variable(settled_flight, preset):
    with pytest.raises(IdentificationError, match="the flight data have no pumped_volume"):
        identify(settled_flight.drop_vars("pumped_volume"), preset, [FreeParameter(K_D0, 1, 40)])


def test_a_flight_whose_needed_variable_is_all_nan_names_it(settled_flight, preset):
    """An OG1 file whose PITCH is all fill values reads as an all-NaN pitch: the error
    names the variable, not the empty masks it leads to."""
    flight = settled_flight.copy()
    flight["pitch"] = flight["pitch"] * float("nan")
    with pytest.raises(IdentificationError, match=r"pitch, OG1 PITCH has no finite value "
                                                  r"in its \d+ samples"):
        identify(flight, preset, [FreeParameter(K_D0, 1, 40)])


def _config(tmp_path, old="", new="", name="bad.toml"):
    text = QUICK_CONFIG.format(data="flight.nc")
    assert old in text
    path = tmp_path / name
    path.write_text(text.replace(old, new))
    return path


@pytest.mark.parametrize(("old", "new", "says"), [
    ('vehicle = "', 'vehicel = "x"\nvehicle = "',
     "bad.toml: [identify]: unknown key(s) vehicel; allowed: cache_dir, data, description, "
     "name, vehicle"),
    ("[masks]", "[mask]\n[masks]", "bad.toml: unknown key(s) mask; allowed: identify, "
                                   "masks, split, stage"),
    ('variant = "steady"', 'variant = "steady"\nweight = 2',
     "bad.toml: stage 1: unknown key(s) weight; allowed: free, target, variant"),
    ("min_pitch_deg = 10.0", "min_pitch_deg = 10.0\nmin_speed = 0.1",
     "bad.toml: [masks]: unknown key(s) min_speed"),
    ('target = "depth_rate"', 'target = "roll"',
     "bad.toml: stage 1: target = 'roll'; allowed: depth_rate, pitch"),
    ('variant = "steady"', 'variant = "fast"',
     "bad.toml: stage 1: variant = 'fast'; allowed: steady, dynamic"),
    ("[1.0, 40.0]", "40.0", "bad.toml: stage 1: free.lift_drag.K_D0 = 40.0 must be [lower, "
                            "upper], two finite numbers"),
    ("min_depth_m = 5.0", "min_depth_m = -5.0", "bad.toml: masks.min_depth_m = -5.0 must be "
                                                "a number >= 0"),
    ('name = "synthetic-identified"', "", "bad.toml: [identify] needs name"),
    ("fraction = 0.5", "fraction = 0.5 0.6", "bad.toml: not valid TOML"),
])
def test_the_file_is_checked_key_by_key(tmp_path, old, new, says):
    with pytest.raises(IdentificationError, match=re.escape(says)):
        load_identify_config(_config(tmp_path, old, new))


def test_a_file_without_a_stage(tmp_path):
    text = QUICK_CONFIG.format(data="flight.nc")
    path = tmp_path / "nostage.toml"
    path.write_text(text[:text.index("[[stage]]")])
    with pytest.raises(IdentificationError, match=re.escape(
            "nostage.toml: give at least one [[stage]] (target, variant, free)")):
        load_identify_config(path)


def test_a_missing_identification_file(tmp_path):
    with pytest.raises(MissingFileError, match="identification file not found: .*nope.toml"):
        load_identify_config(tmp_path / "nope.toml")


@pytest.mark.parametrize("data", ["flight.nc", "amadeus-2099-001-00-000.[de]bd"])
def test_a_data_file_that_does_not_exist_is_named(tmp_path, data):
    config = load_identify_config(_config(tmp_path, "flight.nc", data))
    with pytest.raises(FlightDataError, match=re.escape(str(tmp_path / data))):
        run_identification(config)


@pytest.mark.parametrize(("old", "new", "says"), [
    ("flight.nc", "missing.nc", "missing.nc does not exist (or is not a file)"),
    ("[1.0, 40.0]", "[20.0, 40.0]", "free.lift_drag.K_D0: the start value 7.69 lies "
                                    "outside its bounds [20, 40]"),
    ('variant = "steady"', 'varient = "steady"', "stage 1: unknown key(s) varient"),
])
def test_the_cli_exits_2_without_a_traceback(cli, quick_config, old, new, says):
    """The first from the data, the second from the fit's check of the bounds (after the
    data are read), the third from the file; none leaves an output behind."""
    bad = _config(quick_config.parent, old, new)
    before = sorted(p.name for p in quick_config.parent.iterdir())
    code, out, err = cli("identify", bad, "-o", "out.toml")
    assert code == 2
    assert says in err and err.startswith("hugsim: error:")
    assert "Traceback" not in err and "Traceback" not in out
    assert sorted(p.name for p in quick_config.parent.iterdir()) == before


def test_thermal_expansion_needs_a_temperature(settled_flight, preset):
    """A flight without temperature (an OG1 file of density alone) flies the hull at its
    reference temperature; fitting the thermal expansion on it is refused by name."""
    cold = settled_flight.drop_vars("temperature")
    with pytest.raises(IdentificationError, match="thermal_expansion_per_K needs the "
                                                  "flight's temperature"):
        identify(cold, preset, [FreeParameter("hydrostatics.thermal_expansion_per_K",
                                              -1e-3, 1e-3)])
    fit = identify(cold, preset, [FreeParameter("lift_drag.K_D0", 1.0, 40.0)])
    assert fit.rms_test < 0.05  # it flies: the other parameters still fit


def test_commands_beyond_the_vehicles_limits_are_named(settled_flight, preset):
    """The free-flight model flies the logged commands; commands a vehicle cannot give
    (here twice its pump's volume) are an error naming the limit, not a traceback; a
    rounding overshoot (0.5 % of the range) is clipped."""
    from hugsim.identify import FlightArrays, free_flight
    big = settled_flight.copy(deep=True)
    big["pumped_volume"].values *= 2.0
    limit = preset.buoyancy_engine.volume_max_L * 1e-3
    assert abs(big["pumped_volume"].values).max() > 1.5 * limit
    with pytest.raises(IdentificationError, match=r"beyond the limits \[.*\] of vehicle"):
        free_flight(preset, FlightArrays.of(big))
    edge = settled_flight.copy(deep=True)
    edge["pumped_volume"].values[:] = 1.005 * limit
    zdot, _ = free_flight(preset, FlightArrays.of(edge))
    assert zdot.size == edge.sizes["time"]
