"""The compilation policies of the kernels: numba's ``njit``, cached on disk, with IEEE
arithmetic (``error_model="numpy"``: a division by zero gives inf or nan, which the
divergence guard then reports as a non-finite state, instead of raising inside a kernel;
it also spares the kernels numba's zero checks).

``kernel`` compiles without numba's runtime (``_nrt=False``): such a kernel cannot
allocate an array, and the arrays it receives from Python carry no reference count (a
null ``meminfo``). numba compiles reference counting around every array variable, view
and call; with the runtime, each count is an atomic add on the array's meminfo, shared
between threads. Those atomics were 57 % of the samples of a 1000 s run (``perf``,
2026-12-21: ``NRT_incref`` and ``NRT_decref``) and the run took 2.8x as long
(docs/performance.md). So every kernel is written to allocate nothing, its callers pass
the working arrays (:class:`~hugsim.core.records.Scratch`), and

``allocating_kernel`` compiles, with the runtime, the few that return a new array to
Python (a matrix, velocities along a trajectory, a solver's own scratch); no kernel calls
one (an array returned into a kernel without the runtime would never be freed).
"""

from functools import partial

from numba import njit

kernel = partial(njit, cache=True, error_model="numpy", _nrt=False)
allocating_kernel = partial(njit, cache=True, error_model="numpy")

__all__ = ["allocating_kernel", "kernel"]
