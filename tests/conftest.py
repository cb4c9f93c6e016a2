"""Shared fixtures: the built-in vehicles, their models and the hug-consistent file text.

Hypothesis runs without a deadline (the first call of a numba kernel in a session may
compile or load it from the cache) and without an example database (no ``.hypothesis``
folder in the work tree); each test sets its own ``max_examples``.
"""

from __future__ import annotations

import re
import warnings
from importlib import resources

import pytest
from hypothesis import settings

from hugsim.cli import main
from hugsim.model import GliderModel
from hugsim.params import UnphysicalVehicleWarning, load_vehicle

settings.register_profile("hugsim", deadline=None, database=None, max_examples=50)
settings.load_profile("hugsim")

HUG = "hug-consistent"
PRINTED = "latifah2023-printed"


def preset_text(name: str) -> str:
    """The TOML text of a built-in preset, read directly from the package data."""
    return resources.files("hugsim").joinpath(f"data/vehicles/{name}.toml").read_text()


def edit_toml(text: str, section: str, key: str, value: str | None) -> str:
    """Replace ``key = ...`` in ``[section]`` by ``key = value`` (``None`` deletes the line).

    Works line by line on the preset's layout (one key per line, comments after ``#``);
    exactly one line must match.
    """
    out, current, hits = [], None, 0
    for line in text.splitlines():
        header = re.match(r"^\[([^\]]+)\]", line)
        if header:
            current = header.group(1).strip()
        elif current == section and re.match(rf"^{re.escape(key)}\s*=", line):
            hits += 1
            if value is None:
                continue
            line = f"{key} = {value}"
        out.append(line)
    assert hits == 1, f"{section}.{key}: {hits} lines matched"
    return "\n".join(out) + "\n"


@pytest.fixture(scope="session")
def hug():
    return load_vehicle(HUG)


@pytest.fixture(scope="session")
def printed():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UnphysicalVehicleWarning)
        return load_vehicle(PRINTED, allow_unphysical=True)


@pytest.fixture(scope="session")
def hug_text():
    return preset_text(HUG)


@pytest.fixture(scope="session")
def printed_text():
    return preset_text(PRINTED)


@pytest.fixture(scope="session")
def hug_6dof(hug):
    return GliderModel(hug, "6dof")


@pytest.fixture(scope="session")
def hug_long(hug):
    return GliderModel(hug, "longitudinal")


@pytest.fixture(scope="session")
def toml_edit():
    """The :func:`edit_toml` helper, as a fixture."""
    return edit_toml


@pytest.fixture
def write_vehicle(tmp_path):
    """Write TOML text to a fresh file in tmp_path and return its path."""
    counter = iter(range(10**6))

    def _write(text: str):
        path = tmp_path / f"vehicle_{next(counter)}.toml"
        path.write_text(text)
        return path

    return _write


@pytest.fixture(scope="session")
def control():
    """python-control, for the tests of its adapters; they skip (saying so) without it."""
    return pytest.importorskip(
        "control", reason="python-control is not installed (pip install 'hugsim[control]')")


@pytest.fixture
def workdir(tmp_path, monkeypatch):
    """An empty working directory (results/ is written relative to it)."""
    monkeypatch.chdir(tmp_path)
    return tmp_path


@pytest.fixture
def cli(workdir, capsys):
    """Run ``hugsim ARGV...`` in-process in ``workdir``: (exit code, stdout, stderr)."""

    def run(*argv):
        capsys.readouterr()
        try:
            code = main([str(a) for a in argv])
        except SystemExit as exc:  # argparse's usage errors: the status the shell sees
            code = exc.code
        out, err = capsys.readouterr()
        return code, out, err

    return run

