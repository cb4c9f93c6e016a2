"""Executors that run an ensemble's records: serial, processes (joblib), dask, compiled."""

from __future__ import annotations

import math
import os
import sys

import numpy as np

from ..core import batch as _batch
from ..core.integrate import RUN_HALTED
from ..core.layout import N_PARAMS
from ..core.records import BatchResults, Runs
from ..core.records import Outcome as KernelOutcome
from ..errors import UserError
from ..halting import new_halt_flag, run_halting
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


PARALLEL_TRIES = 2  # rounds over the unfinished chunks after a worker died, before isolating


def run_processes(job, runs, x0, col, bar, n_jobs, chunk_size, run=run_chunk):
    """Chunks of runs over loky's worker processes (joblib's process pool).

    A worker process that dies (killed, out of memory, a crash in compiled code) breaks
    loky's pool and with it the chunks not yet returned: they are run again in a new
    pool. If a pool breaks :data:`PARALLEL_TRIES` times, the runs left are run one at a
    time in a single worker, so that a run that kills its worker every time is found:
    it is recorded as failed with the worker's exit code, and the others complete.
    ``run`` is the chunk runner (:func:`run_chunk`; a test passes one that crashes).
    """
    left = _chunks(len(runs), n_jobs, chunk_size)
    for _ in range(PARALLEL_TRIES):
        left = _round(job, runs, x0, col, bar, n_jobs, left, run)
        if not left:
            return
    singles = [range(r, r + 1) for chunk in left for r in chunk]
    while singles:  # one worker, runs in order: the first not returned is the one that died
        rest = _round(job, runs, x0, col, bar, 1, singles, run)
        if rest:
            r = rest[0][0]
            col.put(r, Record.empty(job, x0.shape[1], Outcome.failed(
                f"its worker process died running it ({col.worker_deaths[-1]})")))
            bar.update(1)
            rest = rest[1:]
        singles = rest


def _round(job, runs, x0, col, bar, n_jobs, chunks, run) -> list[range]:
    """Run ``chunks`` in loky's pool of ``n_jobs`` worker processes (joblib's; never in
    this process, even for one worker); the chunks left when a worker died (else [])."""
    from concurrent.futures import as_completed
    from concurrent.futures.process import BrokenProcessPool

    from joblib.externals.loky import get_reusable_executor

    pool = get_reusable_executor(max_workers=n_jobs)
    futures = {pool.submit(run, job, [(r, runs[r], x0[r]) for r in chunk]): k
               for k, chunk in enumerate(chunks)}
    done = set()
    try:
        for future in as_completed(futures):
            part = future.result()
            for r, rec in part:
                col.put(r, rec)
            bar.update(len(part))
            done.add(futures[future])
    except BrokenProcessPool as exc:
        codes = str(exc).rpartition("exit codes of the workers are ")[2].split("\n")[0]
        col.worker_deaths.append(f"exit code {codes}" if codes else type(exc).__name__)
        return [chunk for k, chunk in enumerate(chunks) if k not in done]
    finally:  # Ctrl-C: the chunks not started are dropped, the running ones finish there
        for future in futures:
            future.cancel()
    return []


DASK_CONNECT_TIMEOUT_S = 10.0  # how long to try to reach a scheduler given by address


def run_dask(job, runs, x0, col, bar, client, chunk_size):
    """Chunks of runs over a dask.distributed cluster. Dask reruns a task whose worker
    died on another worker; a chunk that has killed workers too often (distributed's
    ``allowed-failures``) has its runs recorded as failed, and the other chunks go on."""
    from distributed import Client, KilledWorker, as_completed

    own = isinstance(client, str)
    if own:
        try:
            client = Client(client, timeout=DASK_CONNECT_TIMEOUT_S)
        except (OSError, TimeoutError) as exc:
            raise UserError(f"could not reach the Dask scheduler at {client!r} within "
                            f"{DASK_CONNECT_TIMEOUT_S:g} s ({type(exc).__name__}: {exc}); "
                            "is it running, and is the address right?") from None
    futures = {}
    try:
        n_workers = max(1, sum(client.nthreads().values()))
        chunks = _chunks(len(runs), n_workers, chunk_size)
        [job_future] = client.scatter([job], broadcast=True, hash=False)
        futures = {client.submit(run_chunk, job_future, [(r, runs[r], x0[r]) for r in chunk],
                                 pure=False): chunk for chunk in chunks}
        for future in as_completed(futures):
            try:
                part = future.result()
            except KilledWorker as exc:
                why = f"the Dask workers running it died ({exc})"
                part = [(r, Record.empty(job, x0.shape[1], Outcome.failed(why)))
                        for r in futures[future]]
            for r, rec in part:
                col.put(r, rec)
            bar.update(len(part))
    finally:
        client.cancel(list(futures))
        if own:
            client.close()


# how many kernel calls the compiled executor cuts an ensemble into (at least 4 runs per
# thread each), without and with a progress bar
PARTS, PROGRESS_PARTS = 20, 100


def run_compiled(job, runs, x0, col, bar, n_threads, show):
    """Every valid run in one parallel kernel (numba prange over blocks of runs), run where
    Ctrl-C halts it (:func:`hugsim.halting.run_halting`): the runs it had finished are
    kept, the others recorded as interrupted, and KeyboardInterrupt is raised.

    The runs go to the kernel in parts; while the kernel flies one part, this thread
    prepares the next one's parameters (each run's vehicle, its checks and its packed
    parameters: about 0.15 ms of Python per run, twice that beside the kernel's threads,
    which would otherwise be spent while the kernel's threads wait)."""
    import numba

    n_runs, n_states = x0.shape
    halt = new_halt_flag()
    setup = kernel_setup(job.problem, job.solver, halt)
    params = np.zeros((n_runs, N_PARAMS))
    # the kernel reads a read-only view, as every model's parameters (one kernel
    # signature), while this thread fills the rows of the parts still to come
    frozen = params.view()
    frozen.flags.writeable = False
    active = np.zeros(n_runs, dtype=np.int64)
    invalid = {}

    def prepare_part(a, b):
        for r in range(a, b):
            problem = prepare(job, runs[r], x0[r])
            if isinstance(problem, Outcome):
                invalid[r] = problem
                continue
            params[r], active[r] = problem.model.params, 1

    ints = [np.zeros(n_runs, dtype=np.int64) for _ in range(4)]
    results = BatchResults(
        *ints, np.full(n_runs, math.nan), np.full(n_runs, math.nan),
        *[np.zeros(n_runs, dtype=np.int64) for _ in range(3)],
        np.full((n_runs, n_states), math.nan), np.full((n_runs, n_states), math.nan),
        np.full((n_runs, _batch.N_METRICS), math.nan),
        col.trajectory if col.trajectory is not None else
        np.empty((0, setup.span.grid.size, n_states)))
    stored = results.trajectories.shape[0] > 0
    threads = numba.get_num_threads() if n_threads is None else \
        max(1, min(int(n_threads), numba.config.NUMBA_NUM_THREADS))
    # one block of working arrays per thread (the kernel allocates nothing)
    scratch = _batch.new_batch_scratch(threads, setup.tableau, n_states,
                                       setup.span.grid.size, stored)

    def integrate(a, b):  # in run_halting's thread: numba's thread count is per thread
        numba.set_num_threads(threads)
        part = BatchResults(*(field[a:b] for field in results[:-1]),
                            results.trajectories[a:b] if stored else results.trajectories)
        _batch.integrate_many(job.problem.model.kernel_kind,
                              Runs(frozen[a:b], x0[a:b], active[a:b]), setup.span,
                              *setup.forcing, *setup[2:6], part, scratch)

    ran, interrupted = 0, False
    # parts: a progress update each, and the next part prepared while one flies
    size = max(4 * threads, math.ceil(n_runs / (PROGRESS_PARTS if show else PARTS)))
    cuts = [*range(0, n_runs, size), n_runs]
    try:
        prepare_part(cuts[0], cuts[1])
        for k in range(len(cuts) - 1):
            a, b = cuts[k], cuts[k + 1]
            after = cuts[k + 2] if k + 2 < len(cuts) else b
            _, interrupted = run_halting(lambda a=a, b=b: integrate(a, b), halt,
                                         meanwhile=lambda b=b, c=after: prepare_part(b, c))
            ran = b
            bar.update(b - a)
            if interrupted:
                break
    except KeyboardInterrupt:  # between two parts
        interrupted = True
    names = job.problem.model.state_names
    for r in range(ran):
        if r in invalid:
            col.put(r, Record.empty(job, n_states, invalid[r]))
            continue
        row = KernelOutcome(*(field[r] for field in results[:len(KernelOutcome._fields)]))
        if interrupted and row.status == RUN_HALTED and row.nsteps + row.nrejected == 0:
            continue  # halted before its first step: not run
        col.put(r, Record(kernel_outcome(row, names, job.problem.guard, setup.event_names),
                          float(results.t_final[r]), results.y_final[r], results.metrics[r],
                          int(results.nfev[r]), int(results.nsteps[r]),
                          int(results.nrejected[r]), int(results.n_out[r])))
    if interrupted:
        raise KeyboardInterrupt
