"""Without python-control the tests of its adapters skip with a reason, and the others,
tests/control/ included (which must not shadow the ``control`` package), still pass."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SELECTED = [
    "tests/analysis/test_linearize.py::test_to_statespace_names_and_matrices",
    "tests/analysis/test_linearize.py::test_to_nlsys",
    "tests/analysis/test_linearize.py::test_to_scipy_matrices",
    "tests/analysis/test_validity.py::test_linear_response_is_the_exact_step_response",
    "tests/control/test_pid.py",
]


def test_python_control_tests_skip_and_the_rest_pass_without_it(tmp_path):
    hidden = tmp_path / "control"
    hidden.mkdir()
    (hidden / "__init__.py").write_text(  # what a missing package raises
        "raise ModuleNotFoundError(\"No module named 'control' (hidden by the test)\", "
        "name='control')\n")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(tmp_path)] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]))
    done = subprocess.run([sys.executable, "-m", "pytest", "-q", "-rs", "-p", "no:cacheprovider",
                           *SELECTED], cwd=ROOT, env=env, capture_output=True, text=True)
    out = done.stdout
    assert done.returncode == 0, out + done.stderr
    assert "python-control is not installed (pip install 'hugsim[control]')" in out, out
    summary = out.strip().splitlines()[-1]
    assert "3 skipped" in summary and "failed" not in summary and " passed" in summary, summary
