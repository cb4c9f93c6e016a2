"""docs/analysis.md quotes command output verbatim: every line the commands print now must
be in it (except the trim residual, whose rounding-level digits vary by platform)."""

from __future__ import annotations

from pathlib import Path

import pytest

DOC = Path(__file__).resolve().parents[2] / "docs" / "analysis.md"

COMMANDS = [
    ("trim", "level", "--speed", "0.79"),
    ("trim", "glide", "--glide-angle", "-20", "--speed", "0.5", "--thrust", "0.35"),
    ("trim", "glide", "--vehicle", "graver2005-slocum", "--glide-angle", "-25", "--speed",
     "0.3"),
    ("linearize", "hug-consistent", "--at", "level:0.79"),
    ("linearize", "hug-consistent", "--at", "level:0.79", "--model", "6dof"),
    ("linearize", "hug-consistent", "--at", "level:0.79", "--validity"),
]


@pytest.mark.parametrize("argv", COMMANDS, ids=" ".join)
def test_quoted_output_is_current(cli, argv):
    doc = DOC.read_text()
    assert f"$ hugsim {' '.join(argv)}" in doc
    code, out, err = cli(*argv)
    assert code == 0, err
    stale = [line for line in out.splitlines()
             if line.strip() and "residual" not in line and line not in doc]
    assert not stale, "docs/analysis.md is out of date: " + "\n".join(stale)
