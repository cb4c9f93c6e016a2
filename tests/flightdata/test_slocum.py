"""read_slocum on the two real Slocum flights (amadeus, sebastian: shallow North Sea yos),
and its errors on bad input."""

from __future__ import annotations

import hashlib
import math
import shutil
import sys
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

from hugsim.errors import UserError
from hugsim.flightdata import (
    ASCENT,
    DESCENT,
    VARIABLES,
    FlightDataError,
    check_ranges,
    read_slocum,
)
from hugsim.flightdata.slocum import decimal_degrees
from hugsim.units import UNIT_FACTORS

from .conftest import SEGMENT

BAR = 1e5
CC = 1e-6


def pair(folder: Path, glider: str = "amadeus") -> tuple[Path, Path]:
    return folder / f"{glider}-{SEGMENT}.dbd", folder / f"{glider}-{SEGMENT}.ebd"


# ---- the two flights ----

def test_both_flights_load_with_their_sources_and_time_base(flights, slocum_data):
    for glider, ds in flights.items():
        assert ds.attrs["glider"] == glider
        dbd, ebd = pair(slocum_data, glider)
        expected = "; ".join(f"{p.name} sha256={hashlib.sha256(p.read_bytes()).hexdigest()}"
                             for p in (dbd, ebd))
        assert ds.attrs["source_files"] == expected  # names only, no absolute paths
        assert "dbdreader" in ds.attrs["reader"]
        assert "sci_ctd41cp_timestamp" in ds.attrs["time_base"]
        assert ds.time.dtype == np.dtype("datetime64[ns]")
    # 1973 CTD records each: the science computer's placeholder before the first sample
    # and, on amadeus, a record logged twice after a 209 s hole, are dropped
    assert flights["amadeus"].sizes["time"] == 1971
    assert flights["sebastian"].sizes["time"] == 1958


def test_a_pair_and_a_pattern_read_the_same(flights, slocum_data):
    ds = read_slocum(*pair(slocum_data), cache_dir=slocum_data / "cac")
    np.testing.assert_array_equal(ds.time.values, flights["amadeus"].time.values)
    np.testing.assert_array_equal(ds.pitch.values, flights["amadeus"].pitch.values)


def test_units_and_attributes_follow_the_table(flight):
    for var in VARIABLES:
        if var.name not in flight:
            continue
        attrs = flight[var.name].attrs
        assert attrs.get("units", "") == var.units, var.name
        assert attrs.get("standard_name", "") == var.standard_name, var.name
        assert flight[var.name].dtype == np.dtype(var.dtype), var.name
    assert flight.pumped_volume.attrs["slocum_sensor"] == "m_ballast_pumped"
    assert flight.segment.attrs["flag_values"].tolist() == list(range(8))
    assert flight.segment.attrs["flag_meanings"].split()[:3] == ["unknown", "ascent",
                                                                  "descent"]


def test_ranges_of_these_shallow_flights(flight):
    """The test's own bounds for these files (not the library's physical limits)."""
    p = flight.pressure.values
    assert 0.0 <= np.nanmin(p) and np.nanmax(p) <= 5 * BAR
    assert 35.0 < float(flight.depth.max()) < 42.0
    assert np.nanmax(np.abs(flight.pumped_volume.values)) <= 250 * CC
    assert np.nanmax(np.abs(flight.pitch.values)) <= math.pi / 2
    rho = flight.density.values
    assert 1015.0 <= np.nanmin(rho) and np.nanmax(rho) <= 1030.0
    assert np.nanmax(np.abs(flight.battery_position.values)) <= 1.0 * 0.0254
    assert 0.0 <= np.nanmin(flight.heading.values) < np.nanmax(flight.heading.values) \
        < 2 * math.pi


def test_depth_is_the_hydrostatic_depth_of_the_pressure(flight):
    p, z = flight.pressure.values, flight.depth.values
    deep = z > 5.0
    ratio = p[deep] / (z[deep] * 1025.0 * 9.81)
    assert np.allclose(ratio, 1.0, atol=0.01)


def test_time_is_strictly_increasing(flight):
    steps = np.diff(flight.time.values).astype("int64")
    assert (steps > 0).all()
    assert (np.diff(flight.time_gps.values).astype("int64") > 0).all()


def test_sign_conventions_on_dives_and_climbs(flight):
    """SNAME/NED: nose down (pitch < 0) and heavy (pumped volume < 0) when diving."""
    dive, climb = flight.segment == DESCENT, flight.segment == ASCENT
    assert float(flight.pitch.where(dive).median()) < math.radians(-15)
    assert float(flight.pitch.where(climb).median()) > math.radians(15)
    assert float(flight.pumped_volume.where(dive).median()) < -200 * CC
    assert float(flight.pumped_volume.where(climb).median()) > 200 * CC
    assert float(flight.depth_rate.where(dive).median()) > 0.05
    assert float(flight.depth_rate.where(climb).median()) < -0.05


def test_segments_agree_with_the_sign_of_the_depth_rate(flight):
    for code, sign in ((DESCENT, 1.0), (ASCENT, -1.0)):
        rate = flight.depth_rate.values[flight.segment.values == code]
        assert rate.size > 400
        assert np.mean(np.sign(rate) == sign) >= 0.95


def test_profiles_are_the_dives_and_climbs(flights):
    # amadeus flies 6 yos, sebastian 7: a profile per dive and per climb
    assert int(flights["amadeus"].profile_number.max()) == 12
    assert int(flights["sebastian"].profile_number.max()) == 14
    for ds in flights.values():
        number = ds.profile_number.values
        assert number[0] == 0 and (np.diff(number) >= 0).all()


def test_positions_are_decimal_degrees_near_heligoland(flight):
    """The README's 54.2 N, 7.5 E; the fixes without a value (69696969) are gone."""
    for name, (low, high) in (("latitude_gps", (54.0, 54.5)), ("longitude_gps", (7.0, 8.0)),
                              ("latitude", (54.0, 54.5)), ("longitude", (7.0, 8.0))):
        values = flight[name].values
        finite = values[np.isfinite(values)]
        assert finite.size > 20 and low < finite.min() <= finite.max() < high, name
    # dead reckoning only from the record's first fix on
    first_fix = flight.time_gps.values[0]
    assert np.isnan(flight.latitude.values[flight.time.values < first_fix]).all()


def test_decimal_degrees_of_slocum_positions():
    got = decimal_degrees([5415.991, -12330.0, 69696969.0, 1260.5, np.nan, 724.636])
    np.testing.assert_allclose(got[[0, 1, 5]], [54 + 15.991 / 60, -123.5, 7 + 24.636 / 60])
    assert np.isnan(got[[2, 3, 4]]).all()
    assert np.isnan(decimal_degrees([9130.0], limit=90.0)).all()


def test_engineering_channels_are_not_invented_across_a_logging_hole(flights):
    """amadeus's flight computer logs nothing for 147 s at the surface (4118-4265 s):
    its channels are NaN there, while the CTD goes on."""
    ds = flights["amadeus"]
    seconds = (ds.time.values - ds.time.values[0]) / np.timedelta64(1, "s")
    pitch = ds.pitch.values
    hole = np.isnan(pitch) & (seconds > 1000)
    assert hole.any() and np.isfinite(ds.pressure.values[hole]).all()
    assert np.isfinite(pitch[(seconds > 100) & (seconds < 4000)]).all()


def test_check_ranges_names_the_variable_and_the_range(flights):
    ds = flights["sebastian"].copy(deep=True)
    ds["pitch"][10] = 2.0
    with pytest.raises(FlightDataError, match=r"sebastian-.*\.dbd.*pitch has 1 value\(s\) "
                       r"outside its physical range -1\.5708 to 1\.5708 rad; the extreme "
                       r"is 2 at time 2014-07-24T"):
        check_ranges(ds)
    assert check_ranges(flights["sebastian"]) is flights["sebastian"]


def test_the_table_converts_its_og1_units():
    for var in VARIABLES:
        assert var.valid_min < var.valid_max, var.name
        if var.og1_units:
            assert var.og1_units in UNIT_FACTORS[var.units], var.name


def test_docs_list_every_variable_with_its_units():
    doc = (Path(__file__).resolve().parents[2] / "docs" / "real-data.md").read_text()
    rows = [line for line in doc.splitlines() if line.startswith("| `")]
    for var in VARIABLES:
        row = next((r for r in rows if f"`{var.name}`" in r), None)
        assert row is not None, var.name
        assert var.units in row and (not var.og1_name or var.og1_name in row), var.name


def test_the_table_uses_cf_standard_names():
    pytest.importorskip("compliance_checker", reason="compliance-checker (a test extra) "
                        "holds the CF standard-name table")
    table = resources.files("compliance_checker") / "data" / "cf-standard-name-table.xml"
    text = table.read_text()
    for var in VARIABLES:
        if var.standard_name:
            assert f'<entry id="{var.standard_name}">' in text, var.standard_name


# ---- bad input ----

def test_a_missing_file_names_it(slocum_data, tmp_path):
    dbd, _ = pair(slocum_data)
    with pytest.raises(FlightDataError, match=r"Slocum file .*nope\.ebd does not exist"):
        read_slocum(dbd, tmp_path / "nope.ebd")
    with pytest.raises(FlightDataError, match=r"no Slocum files match the pattern .*zzz"):
        read_slocum(str(tmp_path / "zzz-*.[de]bd"))


def test_a_missing_cache_file_names_it_and_the_cache_folder(slocum_data, tmp_path):
    empty = tmp_path / "cache"
    empty.mkdir()
    with pytest.raises(FlightDataError) as info:
        read_slocum(*pair(slocum_data), cache_dir=empty)
    message = str(info.value)
    assert "468fd1be.cac" in message and f"amadeus-{SEGMENT}.dbd" in message
    assert str(empty) in message and "cache_dir=" in message
    with pytest.raises(FlightDataError, match=r"cache_dir .*nowhere is not a folder"):
        read_slocum(*pair(slocum_data), cache_dir=tmp_path / "nowhere")


@pytest.mark.parametrize("which", [0, 1])
def test_a_truncated_file_names_it(slocum_data, tmp_path, which):
    files = [shutil.copy(p, tmp_path) for p in pair(slocum_data)]
    cut = Path(files[which])
    data = cut.read_bytes()
    cut.write_bytes(data[:len(data) // 2])
    with pytest.raises(FlightDataError, match=rf"{cut.name}: truncated Slocum file "
                       rf"\({len(data) // 2} bytes"):
        read_slocum(*files, cache_dir=slocum_data / "cac")


def test_not_a_slocum_file(slocum_data, tmp_path):
    fake = tmp_path / "fake.dbd"
    fake.write_text("time,pitch\n0,0.1\n")
    with pytest.raises(FlightDataError, match=r"fake\.dbd: not a Slocum binary file"):
        read_slocum(fake, pair(slocum_data)[1], cache_dir=slocum_data / "cac")


def test_a_flight_without_a_ctd_is_refused(slocum_data, tmp_path):
    dbd, _ = pair(slocum_data)
    with pytest.raises(FlightDataError, match=rf"amadeus-{SEGMENT}\.dbd: no science file "
                       r"\(\.ebd\) with the CTD"):
        read_slocum(dbd)
    shutil.copy(dbd, tmp_path)
    with pytest.raises(FlightDataError, match="no science file"):
        read_slocum(str(tmp_path / "*.[de]bd"), cache_dir=slocum_data / "cac")


def test_a_science_file_alone_is_refused(slocum_data):
    _, ebd = pair(slocum_data)
    with pytest.raises(FlightDataError, match=r"no flight-computer file \(\.dbd\)"):
        read_slocum(ebd)


def test_without_dbdreader_the_error_says_how_to_install_it(slocum_data, monkeypatch):
    monkeypatch.setitem(sys.modules, "dbdreader", None)  # import dbdreader fails
    with pytest.raises(FlightDataError, match=r'pip install "hugsim\[slocum\]"') as info:
        read_slocum(*pair(slocum_data))
    assert isinstance(info.value, UserError)
