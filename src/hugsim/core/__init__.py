"""Compiled physics kernels on plain float64 arrays and named records (numba ``njit``,
cached, with IEEE arithmetic: :mod:`hugsim.core.jit`).

Nothing here knows about dataclasses, files, units or plotting, and nothing here imports
the rest of hugsim; the slot layout of every array is in :mod:`hugsim.core.layout`, the
records at the kernels' boundaries in :mod:`hugsim.core.records`.

numba keys a cached function on its own source file only, so an edit to a kernel in
another file (say damping.py) would leave rhs.py running the old, inlined code. The
kernels are therefore cached in a directory named by a digest of all kernel sources:
an edit anywhere selects a fresh directory, and nothing is deleted at import, so that
parallel workers importing hugsim never race. The directory is ``hugsim-kernels-DIGEST``
under ``$NUMBA_CACHE_DIR`` if set, else under this package's ``__pycache__`` when that is
writable, else under ``$XDG_CACHE_HOME/hugsim`` (``~/.cache/hugsim``); directories of
earlier sources are left for the user (or ``pip``) to remove.
"""

import hashlib
import os
from pathlib import Path

import numba


def _kernel_cache_dir() -> str:
    here = Path(__file__).parent
    digest = hashlib.sha256(b"".join(p.read_bytes() for p in sorted(here.glob("*.py"))))
    if os.environ.get("NUMBA_CACHE_DIR"):
        base = Path(os.environ["NUMBA_CACHE_DIR"])
    elif os.access(here, os.W_OK):
        base = here / "__pycache__"
    else:
        base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "hugsim"
    return str(base / f"hugsim-kernels-{digest.hexdigest()[:16]}")


# numba reads CACHE_DIR when a function is decorated: set it for hugsim's kernels only
KERNEL_CACHE_DIR = _kernel_cache_dir()
_previous = numba.config.CACHE_DIR
numba.config.CACHE_DIR = KERNEL_CACHE_DIR
try:
    from . import (  # noqa: F401  (every kernel module, decorated under the cache above)
        actuator_dynamics,
        actuators,
        batch,
        damping,
        environment,
        holds,
        hydrostatics,
        integrate,
        jit,
        kinematics,
        layout,
        lift_drag,
        linalg,
        pid,
        records,
        rhs,
        rigid_body,
        schedule,
        slaved,
        steady,
        tableaus,
        transect,
        yoyo,
    )
finally:
    numba.config.CACHE_DIR = _previous
