"""The first hour of use: what a newcomer sees before and around the first run."""

from __future__ import annotations

import hugsim.core

NOTICE = "compiling the kernels"


def test_first_run_says_it_is_compiling(cli, workdir, monkeypatch, tmp_path):
    """With numba's cache empty the first command that integrates says, in one line on
    stderr, that it is compiling (it was silent for 12 s); with the cache filled, not."""
    empty = tmp_path / "cache"
    empty.mkdir()
    monkeypatch.setattr(hugsim.core, "KERNEL_CACHE_DIR", str(empty))
    code, _, err = cli("run", "paper-thruster", "--duration", "20", "--no-figures",
                       "-o", "first")
    assert code == 0
    assert err.count(NOTICE) == 1 and len(err.strip().splitlines()) == 1
    (empty / "rhs.model_rhs-1.py311.nbi").write_bytes(b"")  # what numba leaves there
    code, _, err = cli("run", "paper-thruster", "--duration", "20", "--no-figures",
                       "-o", "second")
    assert code == 0 and NOTICE not in err


def test_commands_that_do_not_integrate_say_nothing(cli, monkeypatch, tmp_path):
    monkeypatch.setattr(hugsim.core, "KERNEL_CACHE_DIR", str(tmp_path))
    code, _, err = cli("vehicle", "list")
    assert code == 0 and NOTICE not in err


def test_calibrate_takes_built_in_names(cli):
    """`hugsim calibrate hug-paper-calibrated` gave a raw [Errno 2]; the built-in
    calibration loads by name, and an unknown name lists the built-ins."""
    from hugsim.calibrate import calibration_names, load_config
    assert "hug-paper-calibrated" in calibration_names()
    base, free, targets, options = load_config("hug-paper-calibrated")
    assert base.name == "hug-consistent" and options["name"] == "hug-paper-calibrated"
    code, _, err = cli("calibrate", "no-such-calibration")
    assert code == 2 and "hug-paper-calibrated" in err and "Errno" not in err
