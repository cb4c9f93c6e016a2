"""Executors that run an ensemble's records: serial, processes (joblib), dask, compiled."""

from __future__ import annotations

import math
import os
import sys

import numpy as np

from ..core import batch as _batch
from ..core.layout import N_PARAMS
from ..core.records import BatchResults
from ..core.records import Outcome as KernelOutcome
from ..outcome import Outcome, kernel_outcome
from ..solve import kernel_setup
from .runs import Record, prepare, run_chunk, run_one


def cpu_count() -> int:
    """The CPUs this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def _chunks(n_runs: int, n_workers: int, chunk_size: int | None) -> list[range]:
    size = chunk_size or max(1, min(500, math.ceil(n_runs / (4 * max(1, n_workers)))))
    return [range(a, min(a + size, n_runs)) for a in range(0, n_runs, size)]


def progress_bar(show: bool, total: int, executor: str):
    """A tqdm bar on stderr (disabled unless ``show``)."""
    from tqdm.auto import tqdm

    return tqdm(total=total, disable=not show, unit="run", desc=f"hugsim {executor}",
                file=sys.stderr)


def run_serial(job, runs, x0, col, bar):
    for r, changes in enumerate(runs):
        col.put(r, run_one(job, changes, x0[r]))
        bar.update(1)


def run_processes(job, runs, x0, col, bar, n_jobs, chunk_size):
    from joblib import Parallel, delayed

    chunks = _chunks(len(runs), n_jobs, chunk_size)
    tasks = (delayed(run_chunk)(job, [(r, runs[r], x0[r]) for r in chunk]) for chunk in chunks)
    for part in Parallel(n_jobs=n_jobs, backend="loky", return_as="generator")(tasks):
        for r, rec in part:
            col.put(r, rec)
        bar.update(len(part))


def run_dask(job, runs, x0, col, bar, client, chunk_size):
    from distributed import Client, as_completed

    own = isinstance(client, str)
    if own:
        client = Client(client)
    try:
        n_workers = max(1, sum(client.nthreads().values()))
        chunks = _chunks(len(runs), n_workers, chunk_size)
        [job_future] = client.scatter([job], broadcast=True, hash=False)
        futures = [client.submit(run_chunk, job_future, [(r, runs[r], x0[r]) for r in chunk],
                                 pure=False) for chunk in chunks]
        for future in as_completed(futures):
            part = future.result()
            for r, rec in part:
                col.put(r, rec)
            bar.update(len(part))
    finally:
        if own:
            client.close()


def run_compiled(job, runs, x0, col, bar, n_threads, show):
    """Every valid run in one parallel kernel (numba prange over runs)."""
    import numba

    n_runs, n_states = x0.shape
    setup = kernel_setup(job.problem, job.solver)
    params = np.zeros((n_runs, N_PARAMS))
    active = np.zeros(n_runs, dtype=np.int64)
    invalid = {}
    for r, changes in enumerate(runs):
        problem = prepare(job, changes, x0[r])
        if isinstance(problem, Outcome):
            invalid[r] = problem
            continue
        params[r], active[r] = problem.model.params, 1
    params.flags.writeable = False  # as every model's parameters (one kernel signature)
    ints = [np.zeros(n_runs, dtype=np.int64) for _ in range(4)]
    results = BatchResults(
        *ints, np.full(n_runs, math.nan), np.full(n_runs, math.nan),
        *[np.zeros(n_runs, dtype=np.int64) for _ in range(3)],
        np.full((n_runs, n_states), math.nan), np.full((n_runs, n_states), math.nan),
        np.full((n_runs, _batch.N_METRICS), math.nan))
    traj = col.trajectory if col.trajectory is not None else \
        np.empty((0, setup.span.grid.size, n_states))
    old_threads = numba.get_num_threads()
    if n_threads is not None:
        numba.set_num_threads(max(1, min(int(n_threads), numba.config.NUMBA_NUM_THREADS)))
    try:
        block = n_runs if not show else max(4 * numba.get_num_threads(), math.ceil(n_runs / 100))
        for a in range(0, n_runs, block):
            b = min(a + block, n_runs)
            _batch.integrate_many(job.problem.model.kernel_kind, params[a:b], x0[a:b],
                                  active[a:b], *setup[:6], traj[a:b] if traj.shape[0] else traj,
                                  BatchResults(*(field[a:b] for field in results)))
            bar.update(b - a)
    finally:
        numba.set_num_threads(old_threads)
    names = job.problem.model.state_names
    for r in range(n_runs):
        if r in invalid:
            col.put(r, Record.invalid(job, n_states, invalid[r]))
            continue
        row = KernelOutcome(*(field[r] for field in results[:len(KernelOutcome._fields)]))
        col.put(r, Record(kernel_outcome(row, names, job.problem.guard, setup.event_names),
                          float(results.t_final[r]), results.y_final[r], results.metrics[r],
                          int(results.nfev[r]), int(results.nsteps[r]),
                          int(results.nrejected[r]), int(results.n_out[r])))
