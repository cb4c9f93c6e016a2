"""Budgets and interrupts: a run that would take too long is refused before the work, or
stopped by its step or wall-time budget with an outcome that says how to go on; Ctrl-C
stops a long compiled integration within a second."""

from __future__ import annotations

import signal
import subprocess
import sys
import time

import pytest

import hugsim
from hugsim import Dopri5, Inputs, Problem, Scipy, StopReason, solve

THRUST = Inputs(thrust=1.0)


@pytest.fixture(scope="module")
def stiff(hug_text):
    """hug-consistent with a surge damping of -1e7 N s/m: the surge mode's time constant is
    about 1e-5 s, so an explicit method needs steps of that size for 100 s."""
    return hugsim.params.load.vehicle_from_dict(
        __import__("tomllib").loads(hug_text.replace("X_uu = ", "X_u = -1e7\nX_uu = ", 1)))


def test_the_step_budget_stops_an_explicit_method_on_a_stiff_run(stiff):
    problem = Problem(hugsim.GliderModel(stiff, "longitudinal"), THRUST, 100.0, dt_s=1.0)
    for solver in (Dopri5(max_steps=20_000), Scipy("RK45", max_steps=2_000)):
        r = solve(problem, solver)
        assert r.outcome.reason is StopReason.STEP_BUDGET and r.status == "stopped"
        assert not r.ok and r.t_final < 1.0 and len(r.t) >= 1
        assert "Radau" in r.message and "max_steps" in r.message
    radau = solve(problem, Scipy("Radau"))  # what the message suggests
    assert radau.status == "completed" and radau.solver["n_steps"] < 2_000


def test_the_wall_time_budget_stops_a_run(stiff):
    problem = Problem(hugsim.GliderModel(stiff, "longitudinal"), THRUST, 100.0, dt_s=1.0)
    start = time.monotonic()
    r = solve(problem, Dopri5(max_wall_s=0.3))
    assert r.outcome.reason is StopReason.TIME_BUDGET and time.monotonic() - start < 3.0
    assert "0.3 s" in r.message


def test_a_run_beyond_the_step_budget_is_refused_before_the_work(hug_long):
    problem = Problem(hug_long, THRUST, 20.0)
    with pytest.raises(hugsim.UserError, match=r"at least 2e\+10 steps.*max_steps"):
        solve(problem, Dopri5(max_step=1e-9))
    with pytest.raises(hugsim.UserError, match="max_steps"):
        solve(problem, hugsim.RK4(1e-9))


@pytest.mark.parametrize("rtol", [1e-300, 1e-15])
def test_a_tolerance_below_float64_resolution_is_refused(rtol):
    with pytest.raises(hugsim.UserError, match=r"rtol = .* below what float64"):
        Dopri5(rtol=rtol)


def test_budgets_are_checked(hug_long):
    for bad in (dict(max_steps=0), dict(max_steps=1.5), dict(max_wall_s=-1.0)):
        with pytest.raises(hugsim.UserError, match=next(iter(bad))):
            Dopri5(**bad)
    # a normal run is far inside the default budget
    r = solve(Problem(hug_long, THRUST, 1000.0, dt_s=1.0))
    assert r.status == "completed" and r.solver["n_steps"] < 2_000


def test_ctrl_c_stops_a_long_compiled_integration_within_a_second(tmp_path):
    """Ten million steps of RK4 (about a minute): SIGINT one second in ends the command
    with exit 130 well within a second more."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "hugsim.cli", "run", "paper-thruster", "--no-figures",
         "--method", "RK4", "--max-step", "1e-4", "--duration", "1000", "-o", "out"],
        cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    end = time.monotonic() + 60
    while not any(p.name.endswith("hugsim-lock") for p in tmp_path.iterdir()):
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < end
        time.sleep(0.05)
    time.sleep(1.0)
    sent = time.monotonic()
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 130, err
    assert time.monotonic() - sent < 1.5, "the kernel did not stop promptly"
    assert "Traceback" not in err and not (tmp_path / "out").exists()


INTERRUPTED_LOOP = """
import os, signal, subprocess, sys
import hugsim
from hugsim.model import GliderModel
from hugsim.params import load_vehicle
model = GliderModel(load_vehicle("hug-consistent"), "longitudinal")
problem = hugsim.Problem(model, hugsim.Inputs(buoyancy_change=-1.0, thrust=1.0), 10.0)
hugsim.solve(problem)
for k in range({n}):
    # a real SIGINT from another process, at a moment unrelated to the loop
    subprocess.Popen(["sh", "-c", f"sleep 0.0{{k % 10}}3; kill -INT {{os.getpid()}}"])
    try:
        while True:
            hugsim.solve(problem)
    except KeyboardInterrupt:
        pass
print("survived")
"""


def test_ctrl_c_during_many_short_runs_is_a_keyboardinterrupt_every_time(tmp_path):
    """Short runs' kernels run in the calling thread; a Ctrl-C that lands while one
    returns must be a KeyboardInterrupt. (numba's boxing of a returned array fails when
    a signal is pending: it gave a SystemError or, for a NamedTuple, a segmentation
    fault; hugsim.core.integrate.integrate_outcome returns through arrays passed in.)"""
    proc = subprocess.run([sys.executable, "-c", INTERRUPTED_LOOP.format(n=40)],
                          cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0 and proc.stdout.strip() == "survived", proc.stderr[-2000:]
