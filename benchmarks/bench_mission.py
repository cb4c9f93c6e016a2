"""Wall-clock time of missions on the compiled path (warm cache): a 10-yo-yo glide
mission, and the built-in hug-survey and hug-survey-stratified (the same legs in a water
column with a current) as multiples of real time.

    python benchmarks/bench_mission.py [--repeat 5]

Reports the best and median of the repeats, and, as the baseline measured in the same run,
the time of one plain 1000 s compiled simulation of the same vehicle (so that the ratio
means something on a noisy shared machine). Issue 6 asks for under 1 s for the yo-yos;
"Win back the speed" asks for hug-survey at >= 1e5x real time and the stratified survey
within 1.3x of it. The two surveys alternate, so that a change in the machine's speed
hits both.
"""

from __future__ import annotations

import argparse
import statistics
import time

from hugsim import Inputs, load_vehicle, simulate
from hugsim.mission import mission_from_dict, run_mission
from hugsim.mission.plan import plan_mission
from hugsim.model import GliderModel

MISSION = {
    "name": "yoyo-10", "vehicle": "hug-consistent",
    "legs": [{"mode": "glide", "yoyos": 10, "top_depth_m": 5.0, "bottom_depth_m": 30.0,
              "glide_angle_deg": 25.0, "speed_ms": 0.18}],
}


def _best_of(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return times, out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    mission = mission_from_dict(MISSION)
    model = GliderModel(load_vehicle("hug-consistent"), "longitudinal")
    inputs = Inputs({"thrust": 1.0})

    def baseline():
        return simulate(model, inputs, 1000.0, backend="compiled")

    run_mission(mission)  # warm the numba caches
    baseline()
    t_mission, flown = _best_of(lambda: run_mission(mission), args.repeat)
    t_base, _ = _best_of(baseline, args.repeat)
    n = flown.result.t.size
    print(f"10-yo-yo mission: {flown.result.t[-1]:.0f} s simulated, {n} samples, "
          f"{len(flown.legs[0]['turns'])} turns, status {flown.result.status}")
    print(f"  mission   best {min(t_mission):.3f} s  median {statistics.median(t_mission):.3f} s")
    print(f"  baseline  best {min(t_base):.4f} s  (1000 s compiled simulate)")
    print(f"  ratio mission / baseline (best): {min(t_mission) / min(t_base):.1f}")
    plans = {name: plan_mission(name) for name in ("hug-survey", "hug-survey-stratified")}
    times = {name: [] for name in plans}
    flown = {name: run_mission(name, plan=plan) for name, plan in plans.items()}
    for _ in range(args.repeat):
        for name, plan in plans.items():
            t0 = time.perf_counter()
            run_mission(name, plan=plan)
            times[name].append(time.perf_counter() - t0)
    for name, ts in times.items():
        simulated = float(flown[name].result.t[-1])
        print(f"{name}: {simulated:.0f} s simulated, best {min(ts):.3f} s, median "
              f"{statistics.median(ts):.3f} s: {simulated / min(ts):.2e}x real time (best), "
              f"{simulated / statistics.median(ts):.2e}x (median)")
    a, b = (statistics.median(times[n]) for n in plans)
    print(f"  stratified / plain (medians): {b / a:.2f}")


if __name__ == "__main__":
    main()
