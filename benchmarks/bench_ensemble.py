"""Benchmark: a 10,000-run Monte Carlo of 1000 s 6-DOF runs on the compiled parallel kernel.

Run by hand (not part of the test suite):

    python benchmarks/bench_ensemble.py [--runs 10000] [--duration 1000] [--threads 2]

paper-thruster inputs (buoyancy change -1 N, thrust 100 %, elevator 0) on hug-consistent,
every non-zero damping coefficient and every added-mass derivative of the preset drawn
independently within +-20 % of its nominal value (``relative_uniform``, seed 2024).
Measured in one process:
  (a) the ensemble on ``simulate_many(problem, runs, executor="compiled")`` (numba prange
      over runs):
      wall time, runs per second, peak resident memory (``ru_maxrss``);
  (b) a subset (default 1000 runs) with 1 and with 2 numba threads: the Datasets must be
      identical bit for bit;
  (c) the baseline: a serial Python loop of ``hugsim.simulate(..., backend="scipy")``
      over the first 50 parameter sets, timed per run, and the ratio of its per-run time
      to (a)'s; plus the same 50 runs through the serial loop of the compiled path, and
      the largest difference of the metrics between the scipy and compiled results.
"""

from __future__ import annotations

import argparse
import resource
import time

import numba
import numpy as np

import hugsim
from hugsim import ensemble as E
from hugsim.scenario import inputs_from_table, load_scenario

METRICS = ("max_surge_speed", "max_speed", "min_pitch", "max_pitch", "max_depth",
           "horizontal_distance", "t_final")


def peak_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # kB on Linux


def identical(a, b) -> bool:
    for name in a.variables:
        va, vb = a[name].values, b[name].values
        same = (np.array_equal(va, vb, equal_nan=True) if va.dtype.kind == "f"
                else np.array_equal(va, vb))
        if not same:
            print(f"  differs: {name}")
            return False
    return True


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=10_000)
    ap.add_argument("--duration", type=float, default=1000.0)
    ap.add_argument("--threads", type=int, default=min(2, numba.config.NUMBA_NUM_THREADS))
    ap.add_argument("--subset", type=int, default=1000, help="runs of the thread check")
    ap.add_argument("--baseline", type=int, default=50, help="runs of the scipy baseline")
    ap.add_argument("--seed", type=int, default=2024)
    args = ap.parse_args()

    vehicle = hugsim.load_vehicle("hug-consistent")
    scenario = load_scenario("paper-thruster")
    inputs = inputs_from_table(scenario.inputs, vehicle)
    dists = {f"damping.{k}": ("relative_uniform", 0.2)
             for k, v in vehicle.damping.coefficients.items() if v != 0.0}
    dists.update({f"added_mass.{k}": ("relative_uniform", 0.2)
                  for k, v in vehicle.added_mass.derivatives.items() if v != 0.0})
    t0 = time.perf_counter()
    runs = E.sample(dists, args.runs, seed=args.seed, vehicle=vehicle)
    t_sample = time.perf_counter() - t0
    model6 = hugsim.GliderModel(vehicle, "6dof")
    problem = hugsim.Problem(model6, inputs, args.duration, dt_s=1.0)
    common = dict(progress=False)

    t0 = time.perf_counter()
    E.simulate_many(hugsim.Problem(model6, inputs, 1.0, dt_s=1.0), runs[:2],
                    executor="compiled", **common)
    t_compile = time.perf_counter() - t0
    rss_before = peak_rss_mb()

    t0 = time.perf_counter()
    ds = E.simulate_many(problem, runs, executor="compiled", n_jobs=args.threads, **common)
    wall = time.perf_counter() - t0
    counts = {s: int((ds.status == s).sum()) for s in E.RUN_STATUSES}

    print(f"hugsim {hugsim.__version__}, numba {numba.__version__}, "
          f"threading layer {numba.threading_layer()}, {args.threads} thread(s)")
    print(f"{args.runs} runs x {args.duration:g} s, 6-DOF, {len(dists)} coefficients +-20 %; "
          f"sampling {t_sample:.2f} s, kernel compile/cache load {t_compile:.2f} s")
    print(f"(a) compiled kernel: wall {wall:.2f} s, {args.runs / wall:.0f} runs/s, "
          f"{1e3 * wall / args.runs:.3f} ms/run; status {counts}")
    print(f"    peak RSS {peak_rss_mb():.0f} MB (before the ensemble {rss_before:.0f} MB)")
    print(f"    max_surge_speed over runs: {float(ds.max_surge_speed.min()):.4f} .. "
          f"{float(ds.max_surge_speed.max()):.4f} m/s; median nsteps "
          f"{float(ds.nsteps.median()):.0f}")

    sub = runs[:args.subset]
    old = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        t0 = time.perf_counter()
        one = E.simulate_many(problem, sub, executor="compiled", **common)
        t_one = time.perf_counter() - t0
        numba.set_num_threads(min(2, numba.config.NUMBA_NUM_THREADS))
        t0 = time.perf_counter()
        two = E.simulate_many(problem, sub, executor="compiled", **common)
        t_two = time.perf_counter() - t0
    finally:
        numba.set_num_threads(old)
    same = identical(one, two) and identical(one, ds.isel(run=slice(0, len(sub))))
    print(f"(b) {len(sub)}-run subset: 1 thread {t_one:.2f} s, "
          f"2 threads {t_two:.2f} s "
          f"(x{t_one / t_two:.2f}); identical for 1 and 2 threads and to (a): {same}")

    base = runs[:args.baseline]
    t0 = time.perf_counter()
    scipy_metrics = []
    for changes in base:
        model = hugsim.GliderModel(E.vary_vehicle(vehicle, changes), "6dof")
        res = hugsim.simulate(model, inputs, args.duration, dt_s=1.0, backend="scipy")
        s = res.summary()
        scipy_metrics.append((s["max_surge_speed_ms"], s["depth_range_m"][1],
                              s["horizontal_distance_m"]))
    t_scipy = (time.perf_counter() - t0) / len(base)
    t0 = time.perf_counter()
    serial = E.simulate_many(problem, base, executor="serial", **common)
    t_serial = (time.perf_counter() - t0) / len(base)
    scipy_metrics = np.array(scipy_metrics)
    ours = np.column_stack([ds[k].values[:len(base)]
                            for k in ("max_surge_speed", "max_depth", "horizontal_distance")])
    diff = np.max(np.abs(ours - scipy_metrics) / np.maximum(1.0, np.abs(scipy_metrics)))
    per_run = wall / args.runs
    print(f"(c) baseline, serial loop of hugsim.simulate(backend='scipy'), {len(base)} runs: "
          f"{1e3 * t_scipy:.2f} ms/run -> {t_scipy * args.runs:.0f} s for {args.runs} runs; "
          f"ensemble speed-up x{t_scipy / per_run:.0f}")
    print(f"    serial loop of the compiled path (executor='serial'): {1e3 * t_serial:.2f} "
          f"ms/run (kernel x{t_serial / per_run:.1f} faster per run)")
    print(f"    scipy vs compiled metrics, largest relative difference: {diff:.1e}; "
          f"serial executor identical to (a): "
          f"{identical(serial, ds.isel(run=slice(0, len(base))).assign_attrs(serial.attrs))}")


if __name__ == "__main__":
    main()
