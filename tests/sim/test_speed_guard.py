"""Guards on the compiled path's speed.

The one that does not depend on the machine at all: a compiled run allocates no array in
numba, whatever its length (numba's allocation counters, in this process): its working
arrays come from Python and the kernels run without numba's runtime (core/jit.py), so
nothing in the step loop allocates or counts references atomically.

The one that depends on the load only weakly: the 1000 s paper-thruster run on the
compiled path against the same run on the scipy path, in this process, as a ratio of best
times.

Both paths evaluate the same compiled right-hand side the same number of times (same
tableau, same steps); the scipy path adds about 10 us of Python per evaluation, the
compiled path's whole cost is its right-hand side and driver (well under 1 us per
evaluation). So the ratio falls when the compiled right-hand side or driver gets dearer,
and a load that slows the process slows both alike. Measured on the 2-core development
machine (docs/performance.md): 9.6 on both models when the water record cost seven
reference counts per use (commits e8887fb..de5983b), 15-19 after the water was packed
into one array and looked up once per evaluation (18-19 at cba2553, before the real
ocean), and 41 (6-DOF) and 54 (longitudinal) once the kernels ran without numba's
runtime (2026-12-21: its atomic reference counts had been 57 % of the compiled run). The
bound, 25, fails a return of the reference counting (15-21) on a quiet machine; under a
heavy load the Python-bound scipy path slows more than the compiled one (the old code
measured 13-14 while the test suite ran beside it, against 9.6 quiet), so a load can
hide a regression but not fail good code.
"""

import time

import pytest
from numba.core.runtime import rtsys

from hugsim import GliderModel, simulate
from hugsim.scenario import inputs_from_table, load_scenario

RATIO_AT_LEAST = 25.0


def _best(run, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    return min(times)


@pytest.mark.parametrize("kind", ["6dof", "longitudinal"])
def test_the_compiled_path_stays_much_cheaper_than_the_scipy_path(hug, kind):
    model = GliderModel(hug, kind)
    inputs = inputs_from_table(load_scenario("paper-thruster").inputs, hug)
    for backend in ("compiled", "scipy"):  # compile or load the kernels first
        simulate(model, inputs, 1.0, backend=backend)

    def run(backend):
        return lambda: simulate(model, inputs, 1000.0, dt_s=1.0, rtol=1e-6, atol=1e-9,
                                backend=backend)

    compiled, scipy_path = _best(run("compiled"), 9), _best(run("scipy"), 3)
    a, b = run("compiled")(), run("scipy")()
    assert a.solver["nfev"] == b.solver["nfev"]  # the same work on both paths
    assert scipy_path / compiled >= RATIO_AT_LEAST, (
        f"compiled {compiled * 1e3:.2f} ms, scipy path {scipy_path * 1e3:.1f} ms: ratio "
        f"{scipy_path / compiled:.1f} < {RATIO_AT_LEAST} (a {a.solver['nfev']}-evaluation "
        "run): the compiled right-hand side or driver got dearer")


def test_a_compiled_run_allocates_nothing_in_numba_whatever_its_length(hug):
    nrt = pytest.importorskip("numba.core.runtime._nrt_python")
    was_on = nrt.memsys_stats_enabled()
    nrt.memsys_enable_stats()
    try:
        inputs = inputs_from_table(load_scenario("paper-thruster").inputs, hug)
        for kind in ("6dof", "longitudinal"):
            model = GliderModel(hug, kind, actuators=True)
            simulate(model, inputs, 1.0, backend="compiled")
            counts, evaluations = [], []
            for duration in (10.0, 1000.0):
                before = rtsys.get_allocation_stats()
                run = simulate(model, inputs, duration, dt_s=1.0, backend="compiled")
                after = rtsys.get_allocation_stats()
                counts.append((after.alloc - before.alloc, after.free - before.free))
                evaluations.append(run.solver["nfev"])
            assert evaluations[1] > 20 * evaluations[0]
            assert counts == [(0, 0), (0, 0)], (kind, counts)  # nothing per run or step
    finally:
        if not was_on:
            nrt.memsys_disable_stats()
