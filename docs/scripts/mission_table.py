"""Print the hug-survey table of docs/missions.md from a fresh run, and the same mission
in a following and an opposing 0.1 m/s current.

    python docs/scripts/mission_table.py
"""

import dataclasses

from hugsim.mission import load_mission, run_mission


def check(leg: dict) -> str:
    if leg["mode"] == "glide":
        reached = ", ".join(f"{t['reached_m']:.2f}" for t in leg["turns"])
        limits = sorted({t["limit_m"] for t in leg["turns"]}, reverse=True)
        return f"turns at {reached} m (limits {' / '.join(f'{x:g}' for x in limits)} m)"
    if leg["mode"] == "propelled":
        return (f"settled after {leg['settled_after_s']:.0f} s; then depth within "
                f"{leg['max_depth_error_after_settling_m']:.2f} m (RMS "
                f"{leg['rms_depth_error_after_settling_m']:.2f} m), speed within "
                f"{100 * leg['max_speed_error_after_settling']:.2f} %")
    if leg["mode"] == "surface":
        return f"surfaced at {leg['surfaced_at_s']:.0f} s"
    return ""


flown = run_mission("hug-survey")
print(f"status: {flown.result.status}; {flown.result.t[-1]:.0f} s")
print("| leg | mode | time [s] | check | energy [J] |")
print("|---|---|---|---|---|")
for leg in flown.legs:
    print(f"| {leg['label']} | {leg['mode']} | {leg['start_s']:.0f}-{leg['end_s']:.0f} | "
          f"{check(leg)} | {leg['total_energy_J']:.0f} |")
energy = flown.summary()["energy"]
print(f"total {energy['total_J']:.0f} J ({energy['total_Wh']:.2f} Wh), cost of transport "
      f"{energy['cost_of_transport_J_per_m']:.2f} J/m")

for current in (0.1, -0.1):
    m = dataclasses.replace(load_mission("hug-survey"), current_ms=(current, 0.0, 0.0))
    f = run_mission(m)
    transect = f.legs[1]
    e = f.summary()["energy"]
    print(f"current {current:+g} m/s north: {f.result.status}, transect "
          f"{transect['end_s'] - transect['start_s']:.0f} s and "
          f"{transect['total_energy_J']:.0f} J; total {e['total_J']:.0f} J, cost of transport "
          f"{e['cost_of_transport_J_per_m']:.2f} J/m")
