"""Ensembles that lose nothing (the reliability issue): a run with bad values, a run whose
solve raises, a worker process that dies and Ctrl-C each cost at most the runs they
touch, on every executor, and every other run is recorded exactly as an undisturbed
ensemble records it (the serial executor's numbers, an independent path through
hugsim.solve)."""

from __future__ import annotations

import functools
import math
import signal
import threading
import time

import numpy as np
import pytest

import hugsim
from hugsim import ensemble as E
from hugsim.ensemble import executors, runner
from hugsim.ensemble.runs import Collector, Job
from hugsim.errors import UserError
from hugsim.model import GliderModel

from . import crashing

N_RUNS = 1000
NUMERIC = ("t_final", "final_x", "final_z", "final_theta", "final_u", "final_w", "final_q",
           "max_surge_speed", "max_depth", "horizontal_distance",
           "nsteps")
# values that make a run invalid, each named in the finding or error that it causes
BAD_VALUES = [("rigid_body.mass_kg", 0.0, "mass_kg"), ("rigid_body.mass_kg", -5.0, "mass_kg"),
              ("vehicle.length_m", 1e308, "length_m"), ("damping.X_uu", 5.0, "X_uu"),
              ("rigid_body.inertia_kgm2.Iyy", -1.0, "inertia")]


@pytest.fixture(scope="module")
def problem(hug):
    """paper-thruster's inputs for 10 s, longitudinal (short: 1000 runs take ~1 s)."""
    model = GliderModel(hug, "longitudinal")
    return hugsim.Problem(model, hugsim.Inputs(buoyancy_change=-1.0, thrust=1.0), 10.0,
                          dt_s=1.0)


@pytest.fixture(scope="module")
def tenth_bad():
    """1000 runs around the nominal drag; a random 10 % (seeded) carry a bad value."""
    rng = np.random.default_rng(11)
    bad = {int(i): BAD_VALUES[k % len(BAD_VALUES)]
           for k, i in enumerate(rng.choice(N_RUNS, N_RUNS // 10, replace=False))}
    runs = [{bad[r][0]: bad[r][1]} if r in bad else
            {"damping.X_uu": float(-8.9 * (1 + 0.2 * rng.uniform(-1, 1)))}
            for r in range(N_RUNS)]
    return runs, bad


@pytest.fixture(scope="module")
def reference(problem, tenth_bad):
    return E.simulate_many(problem, tenth_bad[0], executor="serial")


def assert_same_runs(ds, ref, runs):
    for name in NUMERIC:
        np.testing.assert_array_equal(ds[name].values[runs], ref[name].values[runs], name)
    np.testing.assert_array_equal(ds.status.values[runs], ref.status.values[runs])


def test_the_reference_records_every_bad_run_as_invalid_with_its_reason(reference, tenth_bad):
    _, bad = tenth_bad
    status = reference.status.values
    assert sorted(np.flatnonzero(status == "invalid")) == sorted(bad)
    assert np.all(status[[r for r in range(N_RUNS) if r not in bad]] == "completed")
    for r, (_, _, word) in bad.items():
        assert word in reference.message.values[r], reference.message.values[r]
    assert np.isnan(reference.max_surge_speed.values[list(bad)]).all()
    assert reference.attrs["status_counts_json"].startswith('{"completed": 900')
    assert '"invalid": 100' in reference.attrs["status_counts_json"]
    assert reference.attrs["complete"] == 1 and reference.attrs["n_finished"] == N_RUNS


@pytest.mark.parametrize("executor", ["processes", "compiled", "dask"])
def test_a_tenth_bad_runs_cost_only_themselves_on_every_executor(problem, tenth_bad,
                                                                 reference, executor):
    runs, bad = tenth_bad
    options = {}
    if executor == "dask":
        distributed = pytest.importorskip("distributed")
        cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1,
                                           processes=False, dashboard_address=None)
        options["client"] = distributed.Client(cluster)
    try:
        ds = E.simulate_many(problem, runs, executor=executor, n_jobs=None, **options)
    finally:
        if executor == "dask":
            options["client"].close()
            cluster.close()
    assert_same_runs(ds, reference, np.arange(N_RUNS))
    np.testing.assert_array_equal(ds.message.values, reference.message.values)
    assert ds.attrs["status_counts_json"] == reference.attrs["status_counts_json"]


def test_a_run_whose_solve_raises_is_recorded_as_failed(problem, tenth_bad, reference,
                                                        monkeypatch):
    runs = tenth_bad[0][:50]
    good = [r for r in range(50) if reference.status.values[r] == "completed"]
    victim = good[7]
    solve = E.runs.solve

    def flaky(p, solver):
        if p.model.vehicle.damping.coefficients["X_uu"] == runs[victim]["damping.X_uu"]:
            raise RuntimeError("a bug in one run")
        return solve(p, solver)

    monkeypatch.setattr(E.runs, "solve", flaky)
    ds = E.simulate_many(problem, runs, executor="serial")
    assert ds.status.values[victim] == "failed" and ds.reason.values[victim] == "failed"
    assert ds.message.values[victim] == "failed: RuntimeError: a bug in one run"
    others = np.array([r for r in range(50) if r != victim])
    assert_same_runs(ds, reference, others)


def _processes(problem, runs, run, chunk_size):
    """The processes executor with the chunk runner ``run``: (collector, statuses)."""
    job = Job(problem, hugsim.Dopri5(), False, False, frozenset())
    x0 = np.tile(np.array(problem.x0), (len(runs), 1))
    col = Collector(len(runs), problem.model.n_states, problem.grid.size, False)
    with executors.progress_bar(False, len(runs), "processes") as bar:
        executors.run_processes(job, runs, x0, col, bar, 2, chunk_size, run=run)
    return col


def _assert_collector_matches(col, ref, runs):
    for r in runs:
        assert col.outcome[r].status == ref.status.values[r]
        assert col.t_final[r] == ref.t_final.values[r] or math.isnan(ref.t_final.values[r])


def test_a_killed_worker_loses_no_run(problem, tenth_bad, reference, tmp_path):
    runs = tenth_bad[0][:200]
    col = _processes(problem, runs, functools.partial(crashing.die_once,
                                                      tmp_path / "killed", 120), 20)
    assert (tmp_path / "killed").exists()  # a worker was killed ...
    assert col.worker_deaths == ["exit code {SIGKILL(-9)}"]
    _assert_collector_matches(col, reference, range(200))  # ... and every run was recorded


def test_a_run_that_always_kills_its_worker_fails_alone(problem, tenth_bad, reference):
    runs = tenth_bad[0][:40]
    victim = 23
    col = _processes(problem, runs, functools.partial(crashing.die_always, victim), 5)
    outcome = col.outcome[victim]
    assert outcome.status == "failed"
    assert "its worker process died running it (exit code {SIGKILL(-9)})" in outcome.message
    _assert_collector_matches(col, reference, [r for r in range(40) if r != victim])
    assert len(col.worker_deaths) == executors.PARALLEL_TRIES + 1


def _assert_interrupted(info, n_runs, reference):
    """The EnsembleInterrupted's Dataset: some runs finished, exactly as in the
    reference; the others marked interrupted. Returns the messages of the others."""
    ds = info.value.dataset
    assert isinstance(info.value, KeyboardInterrupt)
    reason = ds.reason.values
    finished = np.flatnonzero(reason != "interrupted")
    assert ds.attrs["complete"] == 0 and ds.attrs["n_finished"] == finished.size
    assert 0 < finished.size < n_runs
    for name in NUMERIC:
        np.testing.assert_array_equal(ds[name].values[finished],
                                      reference[name].values[finished % N_RUNS], name)
    assert "marked incomplete" in str(info.value)
    return ds.message.values[reason == "interrupted"]


@pytest.mark.parametrize("executor", ["serial", "processes", "compiled"])
def test_ctrl_c_keeps_the_finished_runs_marked_incomplete(problem, tenth_bad, reference,
                                                          executor, monkeypatch):
    """Ctrl-C arrives with the first runs in (at the progress bar's first update): the
    runs that finished are kept, exactly, and the rest are marked as not run."""
    runs = tenth_bad[0] * 3  # 3000 runs: the interrupt lands well before the end
    bar_factory = executors.progress_bar

    def progress_bar(show, total, name):
        bar = bar_factory(False, total, name)
        calls = []

        def first_update(n=1):
            calls.append(n)
            if len(calls) == 1:
                signal.raise_signal(signal.SIGINT)

        bar.update = first_update
        return bar

    monkeypatch.setattr(runner, "progress_bar", progress_bar)
    with pytest.raises(E.EnsembleInterrupted) as info:
        E.simulate_many(problem, runs, executor=executor, progress=True,
                        chunk_size=50 if executor == "processes" else None)
    others = _assert_interrupted(info, len(runs), reference)
    assert all(m.startswith("not run: the ensemble was interrupted") for m in others)


@pytest.mark.parametrize("parts", [1, executors.PARTS])
def test_ctrl_c_halts_the_compiled_kernel_within_its_runs(hug, monkeypatch, parts):
    """Ctrl-C during the parallel kernel: the threads stop within a few steps; the runs
    they were in are kept up to there (stopped, interrupted at t > 0), the runs finished
    before are kept whole, the others are not run. The kernel reads the halt flag every
    HALT_CHECK_EVERY (64) step attempts, so a thread whose run ends less than that after
    the flag is set stops between runs instead; runs of 3000 s (~3600 attempts) make that
    a chance of about 2 % per thread (of 15 % with 300 s runs, which failed both threads
    now and then on a loaded machine). With the ensemble cut into parts (the default), a
    Ctrl-C may also fall between two parts (after one part's kernel, while the next part
    is prepared), and then no run is cut short."""
    monkeypatch.setattr(executors, "PARTS", parts)
    problem = hugsim.Problem(GliderModel(hug, "longitudinal"),
                             hugsim.Inputs(buoyancy_change=-1.0, thrust=1.0), 3000.0)
    runs = [{"damping.X_uu": -8.9 * (1 + 0.1 * k / 500)} for k in range(500)]
    reference = E.simulate_many(problem, runs, executor="compiled")
    halting = executors.run_halting

    timers = []

    def interrupted_soon(call, halt, max_wall_s=math.inf, **options):
        if not timers:  # one Ctrl-C, 0.3 s into the first part of the runs
            timers.append(threading.Timer(0.3, signal.raise_signal, (signal.SIGINT,)))
            timers[0].start()
        return halting(call, halt, max_wall_s, **options)

    monkeypatch.setattr(executors, "run_halting", interrupted_soon)
    start = time.monotonic()
    with pytest.raises(E.EnsembleInterrupted) as info:
        E.simulate_many(problem, runs, executor="compiled")
    timers[0].join()
    assert time.monotonic() - start < reference.attrs["wall_time_s"]
    ds = info.value.dataset
    finished = np.flatnonzero(ds.reason.values != "interrupted")
    assert 0 < finished.size < len(runs)
    for name in NUMERIC:
        np.testing.assert_array_equal(ds[name].values[finished],
                                      reference[name].values[finished], name)
    halted = [m for m in ds.message.values if m.startswith("stopped: interrupted")]
    assert (1 if parts == 1 else 0) <= len(halted) <= 2  # the runs the two threads were in
    assert all(" at t = 0 s" not in m for m in halted)


def test_an_unreachable_dask_scheduler_is_a_prompt_clear_error(problem, monkeypatch):
    pytest.importorskip("distributed")
    monkeypatch.setattr(executors, "DASK_CONNECT_TIMEOUT_S", 2.0)
    start = time.monotonic()
    with pytest.raises(UserError, match=r"could not reach the Dask scheduler at "
                                        r"'tcp://127.0.0.1:9' within 2 s"):
        E.simulate_many(problem, [{}], executor="dask", client="tcp://127.0.0.1:9")
    assert time.monotonic() - start < 10
