"""Whatever hugsim writes in a vehicle file it reads back as it was: any string (newlines,
quotes, backslashes, control and non-ASCII characters) and any finite number, through the
TOML writer (tomlkit) and the loader."""

from __future__ import annotations

import dataclasses
import tomllib
import warnings

from hypothesis import given, settings
from hypothesis import strategies as st

from hugsim.params import load_vehicle
from hugsim.params.write import vehicle_to_toml

TEXT = st.text(st.characters(blacklist_categories=("Cs",)), max_size=80)
NUMBER = st.floats(allow_nan=False, allow_infinity=False)


@settings(max_examples=200, deadline=None)
@given(description=TEXT, note=TEXT, header=TEXT, length=NUMBER, mass=NUMBER)
def test_strings_and_numbers_read_back_as_written(hug, description, note, header, length,
                                                  mass):
    vehicle = dataclasses.replace(
        hug, description=description, length_m=length,
        rigid_body=dataclasses.replace(hug.rigid_body, mass_kg=mass))
    text = vehicle_to_toml(vehicle, header=header, notes={"rigid_body.mass_kg": note},
                           provenance={"written_by": description})
    data = tomllib.loads(text)
    assert data["vehicle"]["description"] == description
    assert data["vehicle"]["length_m"] == length
    assert data["rigid_body"]["mass_kg"] == mass
    assert data["provenance"]["written_by"] == description


@settings(max_examples=50, deadline=None)
@given(description=TEXT)
def test_the_loader_reads_a_written_description_back(hug, tmp_path_factory, description):
    """The issue's case: a description with a newline made a preset hugsim rejected."""
    path = tmp_path_factory.mktemp("vehicle") / "v.toml"
    path.write_text(vehicle_to_toml(dataclasses.replace(hug, description=description)),
                    encoding="utf-8")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert load_vehicle(path).description == description


def test_a_description_with_a_newline(hug, tmp_path):
    path = tmp_path / "v.toml"
    path.write_text(vehicle_to_toml(dataclasses.replace(hug, description='two\nlines "q" \\')),
                    encoding="utf-8")
    assert load_vehicle(path).description == 'two\nlines "q" \\'
