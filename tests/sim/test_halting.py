"""run_halting's ``meanwhile``: Python work in the calling thread while a nogil kernel runs
in the worker (what the compiled ensemble does to prepare its next part of runs)."""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest

import hugsim
from hugsim import Inputs, Problem
from hugsim.core import integrate as K
from hugsim.halting import new_halt_flag, run_halting
from hugsim.solve import kernel_setup


@pytest.fixture(scope="module")
def long_kernel(hug_long):
    """A call of the compiled driver that runs for minutes unless halted (RK4 at 1e-6 s
    steps over 1000 s), and its halt flag."""
    problem = Problem(hug_long, Inputs(thrust=1.0), 1000.0, dt_s=1.0)
    solver = hugsim.RK4(1e-6, max_steps=2_000_000_000)
    hugsim.solve(Problem(hug_long, Inputs(thrust=1.0), 0.01), solver)  # load the kernels

    def make():
        halt = new_halt_flag()
        setup = kernel_setup(problem, solver, halt)
        out = np.full((setup.span.grid.size, hug_long.n_states), np.nan)
        x0 = np.array(problem.x0)
        return (lambda: K.integrate_outcome(hug_long.kernel_kind, hug_long.params, x0,
                                            *setup[:3], setup.control, *setup[4:6], out),
                halt)
    return make


def _kernel_alive() -> bool:
    return any(t.name == "hugsim-kernel" and t.is_alive() for t in threading.enumerate())


def test_meanwhile_runs_while_the_kernel_does_and_ctrl_c_in_it_halts_the_kernel(long_kernel):
    call, halt = long_kernel()
    seen = []

    def meanwhile():
        time.sleep(0.2)
        seen.append(_kernel_alive())
        raise KeyboardInterrupt

    start = time.monotonic()
    outcome, interrupted = run_halting(call, halt, meanwhile=meanwhile)
    assert seen == [True]  # it ran beside the kernel, not before or after it
    assert interrupted and outcome.status == K.RUN_HALTED
    assert outcome.reason == K.WHY_INTERRUPT and 0 < outcome.t_final < 1000.0
    assert time.monotonic() - start < 10.0  # halted, not run to its end (minutes)


def test_an_error_in_meanwhile_halts_the_kernel_and_is_raised_after_it(long_kernel):
    call, halt = long_kernel()

    def meanwhile():
        raise ValueError("bad preparation")

    start = time.monotonic()
    with pytest.raises(ValueError, match="bad preparation"):
        run_halting(call, halt, meanwhile=meanwhile)
    assert halt[0] == K.HALT_INTERRUPT and not _kernel_alive()
    assert time.monotonic() - start < 10.0
