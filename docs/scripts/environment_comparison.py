"""The table and figure of docs/environment.md: the hug-survey-stratified mission flown in
still fresh water (the vehicle's own 1000 kg/m^3, as in the paper), in the stratified
subtropical-summer sea, and in that sea with a sheared current.

    python docs/scripts/environment_comparison.py [--figure docs/images/environment-comparison.png]
"""

from __future__ import annotations

import argparse
import dataclasses

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from hugsim.mission import load_mission, run_mission  # noqa: E402

BASE = load_mission("hug-survey-stratified")
SEAS = {
    "still fresh water": dataclasses.replace(BASE, environment=None, ballast_depth_m=None),
    "stratified sea": BASE,
    "stratified sea, sheared current": dataclasses.replace(
        BASE, environment="subtropical-summer-sheared"),
}


def turn_depths(flown) -> str:
    reached = [t["reached_m"] for leg in flown.legs if leg["mode"] == "glide"
               for t in leg["turns"]]
    return ", ".join(f"{z:.2f}" for z in reached)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--figure", default="docs/images/environment-comparison.png")
    args = parser.parse_args()
    flown = {name: run_mission(m) for name, m in SEAS.items()}
    print("| sea | status | duration [s] | energy [Wh] | pump [Wh] | ground track [m] | "
          "turn depths [m] | margin at the deepest point |")
    print("|---|---|---|---|---|---|---|---|")
    for name, f in flown.items():
        s = f.summary()
        e, margin = s["energy"], s["buoyancy_margin"]
        x = f.result.state("x")
        print(f"| {name} | {s['status']} | {s['t_final_s']:.0f} | {e['total_Wh']:.3f} | "
              f"{e['energy_J']['pump'] / 3600:.3f} | {x[-1] - x[0]:.0f} | {turn_depths(f)} | "
              f"{margin['climb_N']:+.2f} N climb, {margin['dive_N']:+.2f} N dive at "
              f"{margin['depth_m']:.1f} m |")
    fig, (side, pump) = plt.subplots(2, 1, figsize=(10, 7), sharex=False)
    for name, f in flown.items():
        r = f.result
        side.plot(r.state("x"), r.state("z"), label=name)
        pump.plot(r.t, r.states[:, r.state_names.index("buoyancy_change_actual")], label=name)
    side.invert_yaxis()
    side.set(xlabel="north x over ground [m]", ylabel="depth z [m] (down)",
             title="hug-survey-stratified in three seas (side view)")
    pump.set(xlabel="time [s]", ylabel="buoyancy change [N] (+ buoyant)",
             title="the buoyancy engine: the stratified sea takes more of its stroke")
    pump.legend(loc="upper left", fontsize=8)
    pump.axhline(1.0, color="0.6", lw=0.8, ls=":")
    pump.axhline(-1.0, color="0.6", lw=0.8, ls=":")
    fig.tight_layout()
    fig.savefig(args.figure, dpi=150)
    print(f"figure: {args.figure}")
    for name, f in flown.items():
        db = f.result.states[:, f.result.state_names.index("buoyancy_change_actual")]
        print(f"{name}: buoyancy change {np.min(db):+.3f} .. {np.max(db):+.3f} N")


if __name__ == "__main__":
    main()
