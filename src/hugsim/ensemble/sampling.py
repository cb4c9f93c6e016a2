"""Run definitions: Cartesian grids and seeded random samples of parameters."""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from ..checks import shown
from ..errors import UserError
from ..limits import check
from ..params.vehicle import Vehicle
from .common import DISTRIBUTIONS
from .paths import nominal_value, number, resolve_path

# ---------------------------------------------------------------------------------------
# run definitions
# ---------------------------------------------------------------------------------------

def grid(axes: Mapping[str, Sequence[float]] | None = None, /,
         **more: Sequence[float]) -> list[dict[str, float]]:
    """The Cartesian product of parameter values, one dictionary per run.

    Parameters
    ----------
    axes, **more
        ``{path: values}``; paths with dots are passed as a mapping,
        ``grid({"damping.X_uu": [-8, -9], "thruster.max_thrust_N": [4, 5, 6]})``.

    Returns
    -------
    list of dict
        ``prod(len(values))`` runs, the first axis varying slowest (``itertools.product``
        order). No axes give one run with no change.
    """
    merged = dict(axes or {}, **more)
    names, columns = [], []
    for path, values in merged.items():
        if isinstance(values, (str, bytes, Mapping)) or not isinstance(values,
                                                                       (Sequence, np.ndarray)):
            raise UserError(f"grid axis {path!r} = {values!r} must be a list of numbers")
        values = [number(v, f"grid axis {path!r} value") for v in values]
        if not values:
            raise UserError(f"grid axis {path!r} has no values")
        names.append(path)
        columns.append(values)
    check("HUGSIM_MAX_RUNS", math.prod(len(c) for c in columns), "the runs of the grid")
    return [dict(zip(names, combo, strict=True)) for combo in itertools.product(*columns)]


def _distribution(path: str, spec, vehicle: Vehicle | None) -> tuple[str, float, float]:
    """Normalise a distribution spec to (kind, a, b) with the nominal filled in."""
    if isinstance(spec, Mapping):
        spec = dict(spec)
        kind = spec.pop("kind", None)
        if not isinstance(kind, str):
            raise UserError(f"distribution of {path!r}: kind = {shown(kind)} must be one of "
                            f"{', '.join(DISTRIBUTIONS)}")
        keys = {"uniform": ("low", "high"), "loguniform": ("low", "high"),
                "normal": ("mean", "std"), "relative_uniform": ("nominal", "nominal_fraction"),
                "relative_normal": ("nominal", "nominal_fraction")}
        if kind not in keys:
            raise UserError(f"distribution of {path!r}: kind = {kind!r} is not one of "
                             f"{', '.join(DISTRIBUTIONS)}")
        allowed = keys[kind]
        unknown = sorted(set(spec) - set(allowed))
        if unknown:
            raise UserError(f"distribution of {path!r} ({kind}): unknown keys {unknown} "
                             f"(allowed: kind, {', '.join(allowed)})")
        optional = ("nominal",)
        missing = [k for k in allowed if k not in spec and k not in optional]
        if missing:
            raise UserError(f"distribution of {path!r} ({kind}) needs {', '.join(missing)}")
        values = [spec[k] for k in allowed if k in spec]
        spec = (kind, *values)
    if not isinstance(spec, Sequence) or isinstance(spec, str) or not spec:
        raise UserError(f"distribution of {path!r} = {spec!r} must be (kind, a, b)")
    kind, *args = spec
    if kind not in DISTRIBUTIONS:
        raise UserError(f"distribution of {path!r}: kind = {kind!r} is not one of "
                         f"{', '.join(DISTRIBUTIONS)}")
    relative = kind.startswith("relative_")
    if relative and len(args) == 1:
        if vehicle is None:
            raise UserError(f"distribution of {path!r}: ({kind!r}, fraction) takes the "
                             "nominal from the vehicle; pass vehicle= or give "
                             f"({kind!r}, nominal, fraction)")
        nominal = nominal_value(vehicle, path)
        if nominal is None:
            raise UserError(f"distribution of {path!r}: not set on vehicle "
                             f"{vehicle.name!r}, so it has no nominal value")
        args = [nominal, *args]
    if len(args) != 2:
        names = {"uniform": "low, high", "loguniform": "low, high", "normal": "mean, std",
                 "relative_uniform": "nominal, fraction", "relative_normal": "nominal, fraction"}
        raise UserError(f"distribution of {path!r}: {kind!r} takes ({names[kind]}), got "
                         f"{args!r}")
    a, b = (number(x, f"distribution of {path!r}") for x in args)
    if kind in ("uniform", "loguniform") and not a <= b:
        raise UserError(f"distribution of {path!r}: low = {a} must be <= high = {b}")
    if kind == "loguniform" and not a > 0:
        raise UserError(f"distribution of {path!r}: loguniform needs low > 0, got {a}")
    if kind == "normal" and b < 0:
        raise UserError(f"distribution of {path!r}: std = {b} must be >= 0")
    if relative and b < 0:
        raise UserError(f"distribution of {path!r}: fraction = {b} must be >= 0")
    return kind, a, b


def _draw(rng: np.random.Generator, kind: str, a: float, b: float) -> float:
    if kind == "uniform":
        return float(rng.uniform(a, b))
    if kind == "loguniform":
        return float(math.exp(rng.uniform(math.log(a), math.log(b))))
    if kind == "normal":
        return float(rng.normal(a, b))
    if kind == "relative_uniform":
        return float(a * (1.0 + rng.uniform(-b, b)))
    return float(a * (1.0 + b * rng.standard_normal()))


def sample(distributions: Mapping[str, Any], n: int, seed: int | np.random.SeedSequence | None
           = None, *, vehicle: Vehicle | None = None) -> list[dict[str, float]]:
    """Random parameter sets, one dictionary per run.

    Parameters
    ----------
    distributions
        ``{path: spec}``, a spec being a tuple ``(kind, a, b)`` or a mapping (as in sweep
        files):

        ``("uniform", low, high)`` or ``{kind = "uniform", low, high}``;
        ``("loguniform", low, high)`` (0 < low), uniform in log;
        ``("normal", mean, std)`` or ``{kind = "normal", mean, std}``;
        ``("relative_uniform", nominal, fraction)``: nominal * (1 + U(-fraction, fraction));
        ``("relative_normal", nominal, fraction)``: nominal * (1 + fraction * N(0, 1)).
        For the relative kinds the nominal may be left out, ``("relative_uniform", 0.2)``
        or ``{kind = "relative_uniform", nominal_fraction = 0.2}``, to take it from
        ``vehicle``.
    n
        Number of runs.
    seed
        Seed of ``numpy.random.SeedSequence(seed).spawn(n)``: run k draws from its own
        child sequence, in the order of ``distributions``, so its values depend only on
        the seed and k (not on n, nor on how the runs are later scheduled).
    vehicle
        Source of the nominal values of relative distributions.

    Returns
    -------
    list of dict
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 0:
        raise UserError(f"n = {shown(n)} must be a whole number >= 0")
    check("HUGSIM_MAX_RUNS", n, "the random samples (runs)")
    specs = {}
    for path, spec in distributions.items():
        resolve_path(path)
        specs[path] = _distribution(path, spec, vehicle)
    root = seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(seed)
    out = []
    for child in root.spawn(int(n)):
        rng = np.random.default_rng(child)
        out.append({path: _draw(rng, *spec) for path, spec in specs.items()})
    return out
