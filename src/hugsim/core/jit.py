"""The one compilation policy of the kernels: numba's ``njit``, cached on disk, with IEEE
arithmetic (``error_model="numpy"``: a division by zero gives inf or nan, which the
divergence guard then reports as a non-finite state, instead of raising inside a kernel;
it also spares the kernels numba's zero checks)."""

from functools import partial

from numba import njit

kernel = partial(njit, cache=True, error_model="numpy")

__all__ = ["kernel"]
