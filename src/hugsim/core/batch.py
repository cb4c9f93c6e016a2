"""Many independent integrations in one compiled call: ``integrate_many``.

Each run r integrates the same scheduled inputs with its own parameter vector
``params[r]`` (layout in :mod:`hugsim.core.layout`) and initial state ``y0[r]`` by
:func:`hugsim.core.integrate.integrate`, in a ``numba.prange`` loop over blocks of runs:
block b flies runs b, b + B, b + 2B, ... with its own working arrays (its rows of a
:class:`~hugsim.core.records.BatchScratch`; the kernel allocates nothing,
:mod:`hugsim.core.jit`). A run reads only its own row of every input and writes only its
own row of every output, and every working array is set before it is read, so the results
do not depend on the number of threads, the number of blocks or on which thread ran which
run.

Per-run metrics are computed from the states on the output grid (the samples that
:class:`hugsim.results.SimResult` holds), with the definitions of
:meth:`hugsim.results.SimResult.summary`:

========================  =====================================================  ======
slot                      definition over the output samples 0 .. n_out - 1      units
========================  =====================================================  ======
M_MAX_SURGE               max u                                                  m/s
M_T_MAX_SURGE             grid time of the first sample where u is largest       s
M_MAX_SPEED               max sqrt(u^2 + v^2 + w^2)                              m/s
M_MIN_PITCH, M_MAX_PITCH  min and max theta                                      rad
M_MIN_DEPTH, M_MAX_DEPTH  min and max z (NED, positive down)                     m
M_PATH                    sum of hypot(x[i] - x[i-1], y[i] - y[i-1])             m
M_DX                      x[n_out - 1] - x[0]                                    m
========================  =====================================================  ======

All metrics are NaN for a run with no output sample (an invalid initial state) or a run
that was not integrated (``active[r] == 0``).
"""

from math import hypot, nan, sqrt

import numpy as np
from numba import prange

from . import layout as L
from .integrate import integrate, new_scratch
from .jit import kernel
from .records import BatchScratch, Forcing, Scratch
from .rhs import KIND_6DOF

# metric slots of the (R, N_METRICS) output array
(M_MAX_SURGE, M_T_MAX_SURGE, M_MAX_SPEED, M_MIN_PITCH, M_MAX_PITCH, M_MIN_DEPTH, M_MAX_DEPTH,
 M_PATH, M_DX) = range(9)
N_METRICS = 9
# status of a run that was not integrated (active[r] == 0)
RUN_SKIPPED = -1


@kernel
def trajectory_metrics(kind, grid, out, n_out, m):
    """Write the metrics of the first ``n_out`` rows of ``out`` (states on ``grid``) into m."""
    for k in range(m.shape[0]):
        m[k] = nan
    if n_out == 0:
        return
    if kind == KIND_6DOF:
        ix, iy, iz, itheta, iu, iv, iw = L.X_X, L.X_Y, L.X_Z, L.X_THETA, L.X_U, L.X_V, L.X_W
    else:  # no y and v in the vertical plane
        ix, iy, iz, itheta, iu, iv, iw = L.XL_X, -1, L.XL_Z, L.XL_THETA, L.XL_U, -1, L.XL_W
    best = 0
    vmax = -1.0
    path = 0.0
    pmin = pmax = out[0, itheta]
    zmin = zmax = out[0, iz]
    for i in range(n_out):
        u = out[i, iu]
        w = out[i, iw]
        v = out[i, iv] if iv >= 0 else 0.0
        if u > out[best, iu]:
            best = i
        speed = sqrt(u * u + v * v + w * w)
        if speed > vmax:
            vmax = speed
        th = out[i, itheta]
        pmin = min(pmin, th)
        pmax = max(pmax, th)
        z = out[i, iz]
        zmin = min(zmin, z)
        zmax = max(zmax, z)
        if i > 0:
            dy = out[i, iy] - out[i - 1, iy] if iy >= 0 else 0.0
            path += hypot(out[i, ix] - out[i - 1, ix], dy)
    m[M_MAX_SURGE] = out[best, iu]
    m[M_T_MAX_SURGE] = grid[best]
    m[M_MAX_SPEED] = vmax
    m[M_MIN_PITCH] = pmin
    m[M_MAX_PITCH] = pmax
    m[M_MIN_DEPTH] = zmin
    m[M_MAX_DEPTH] = zmax
    m[M_PATH] = path
    m[M_DX] = out[n_out - 1, ix] - out[0, ix]


CACHE_LINE_BYTES = 64


def new_batch_scratch(blocks, tableau, n, n_grid, store):
    """The working arrays of ``blocks`` blocks for ``tableau``, n states and an output grid
    of n_grid times; ``store``: the trajectories are stored (no sample buffers needed).

    Block b works in row ``spacing * b`` of each array, with enough unused rows between two
    blocks' rows that no 64-byte cache line holds working arrays of two threads, which
    would pass it back and forth at every evaluation (false sharing)."""
    one = new_scratch(tableau, n)
    spacing = max(1 + -(-CACHE_LINE_BYTES // a.nbytes) for a in one)
    rows = spacing * blocks
    return BatchScratch(*(np.zeros((rows, *a.shape)) for a in one),
                        np.zeros((0 if store else rows, n_grid, n)), spacing)


@kernel
def _integrate_block(block, kind, runs, span, schedule, water, tableau, control, guard,
                     stops, results, scratch):
    """The runs block, block + B, ... of :func:`integrate_many` (B blocks), with the block's
    working arrays (its Scratch and Forcing built in this call: numba 0.68 can build
    neither in a prange body)."""
    params, y0, active = runs
    n_blocks = scratch.work.shape[0] // scratch.spacing
    b = scratch.spacing * block  # this block's row of the working arrays
    mine = Scratch(scratch.work[b], scratch.inputs[b], scratch.stages[b], scratch.state[b],
                   scratch.ends[b], scratch.scale[b], scratch.error[b], scratch.dense[b],
                   scratch.probe[b], scratch.outcome[b], scratch.outcome_states[b])
    forcing = Forcing(schedule, water)
    grid = span.grid
    n = y0.shape[1]
    (status, reason, index, n_out, t_final, t_event, nfev, nsteps, nrejected, y_final, y_bad,
     metrics, trajectories) = results
    store = trajectories.shape[0] == params.shape[0]
    for r in range(block, params.shape[0], n_blocks):
        if active[r] == 0:
            status[r] = RUN_SKIPPED
            reason[r] = 0
            index[r] = -1
            n_out[r] = 0
            t_final[r] = nan
            t_event[r] = nan
            nfev[r] = nsteps[r] = nrejected[r] = 0
            for i in range(n):
                y_final[r, i] = nan
                y_bad[r, i] = nan
            for k in range(metrics.shape[1]):
                metrics[r, k] = nan
            continue
        out = trajectories[r] if store else scratch.samples[b]
        o = integrate(kind, params[r], y0[r], span, forcing, tableau, control, guard, stops,
                      out, mine)
        status[r] = o.status
        reason[r] = o.reason
        index[r] = o.index
        n_out[r] = o.n_out
        t_final[r] = o.t_final
        t_event[r] = o.t_event
        for i in range(n):
            y_final[r, i] = o.y_final[i]
            y_bad[r, i] = o.y_bad[i]
        nfev[r] = o.nfev
        nsteps[r] = o.nsteps
        nrejected[r] = o.nrejected
        trajectory_metrics(kind, grid, out, o.n_out, metrics[r])


@kernel(parallel=True, nogil=True)
def integrate_many(kind, runs, span, schedule, water, tableau, control, guard, stops, results,
                   scratch):
    """Integrate R runs in parallel, one parameter vector and initial state per run.

    Parameters
    ----------
    kind : int
        ``KIND_6DOF`` or ``KIND_LONGITUDINAL`` (:mod:`hugsim.core.rhs`), for every run.
    runs : Runs
        ``params`` (R, N_PARAMS): one packed parameter vector per run; ``y0``
        (R, n_states): one initial state per run; ``active`` (R,) int64: 0 for a run to
        skip (its outputs are set to ``RUN_SKIPPED`` / NaN / 0).
    span, tableau, control, guard, stops
        As for :func:`hugsim.core.integrate.integrate`, shared by all runs.
    schedule, water
        The two records of its ``forcing`` (:class:`~hugsim.core.records.Forcing`), shared
        by all runs: a record of records can neither enter numba 0.68's prange nor be
        built inside it.
    results : BatchResults
        Receives each run's :class:`~hugsim.core.records.Outcome` fields, the metrics of
        the module docstring, and in ``trajectories`` (R, n_grid, n_states) each run's
        states on ``span.grid`` (rows after the run's last sample are left as they are);
        a ``trajectories`` of first dimension 0 stores nothing (each block's runs then
        write into its ``scratch.samples``).
    scratch : BatchScratch
        The working arrays (:func:`new_batch_scratch`); its number of blocks B sets how
        many threads can work at once.
    """
    n_blocks = scratch.work.shape[0] // scratch.spacing
    for block in prange(n_blocks):
        _integrate_block(block, kind, runs, span, schedule, water, tableau, control, guard,
                         stops, results, scratch)
