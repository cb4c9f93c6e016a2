"""Small dense inverses into preallocated buffers (Gauss-Jordan, partial pivoting)."""

from .jit import kernel


@kernel
def invert_into(a, a0, n, out, o0, scratch, s0):
    """Write the inverse of the n x n row-major block a[a0:] into out[o0:], by Gauss-Jordan
    elimination with partial pivoting on an n x 2n scratch block. ``a`` is left intact.
    Returns False if the matrix is singular to working precision."""
    w = 2 * n
    for i in range(n):
        for j in range(n):
            scratch[s0 + i * w + j] = a[a0 + i * n + j]
            scratch[s0 + i * w + n + j] = 1.0 if i == j else 0.0
    for col in range(n):
        piv = col
        big = abs(scratch[s0 + col * w + col])
        for row in range(col + 1, n):
            val = abs(scratch[s0 + row * w + col])
            if val > big:
                big, piv = val, row
        if big == 0.0:
            return False
        if piv != col:
            for k in range(w):
                i, j = s0 + col * w + k, s0 + piv * w + k
                scratch[i], scratch[j] = scratch[j], scratch[i]
        inv = 1.0 / scratch[s0 + col * w + col]
        for k in range(w):
            scratch[s0 + col * w + k] *= inv
        for row in range(n):
            if row != col:
                f = scratch[s0 + row * w + col]
                if f != 0.0:
                    for k in range(w):
                        scratch[s0 + row * w + k] -= f * scratch[s0 + col * w + k]
    for i in range(n):
        for j in range(n):
            out[o0 + i * n + j] = scratch[s0 + i * w + n + j]
    return True

