"""What ``hugsim mission`` prints: a table of the legs (times, energy, cost of transport and
each leg's own check) and the mission's totals."""

from __future__ import annotations

from collections.abc import Sequence

from ..results import aligned_rows


def leg_check(entry: dict) -> str:
    """One line of a leg's own check (see :func:`hugsim.mission.run_mission`)."""
    if entry["mode"] == "glide":
        turns = entry.get("turns", [])
        if not turns:
            return f"no turn checked; {entry.get('yoyos_completed', 0)} yo-yo(s)"
        worst = max(abs(t["error_m"]) for t in turns)
        return (f"{len(turns)} turns, max |error| {worst:.2f} m; "
                f"{entry.get('yoyos_completed', 0)} yo-yo(s)")
    if entry["mode"] == "propelled":
        if "settled" not in entry:
            return "-"
        if not entry["settled"]:
            return "did not settle (depth within 1 m, speed within 5 %)"
        return (f"settled after {entry['settled_after_s']:.4g} s, then max depth error "
                f"{entry['max_depth_error_after_settling_m']:.2f} m")
    if entry["mode"] == "surface":
        t = entry.get("surfaced_at_s")
        return "did not surface" if t is None else f"surfaced at {t:.6g} s"
    return "-"


def mission_report(flown, extra_rows: Sequence[tuple[str, str]] = ()) -> str:
    """The legs' table, a blank line, and the totals (with ``extra_rows`` after them)."""
    result = flown.result
    s = flown.summary()
    header = ("leg", "mode", "name", "start-end [s]", "energy [Wh]", "CoT [J/m]", "check")
    rows = []
    for entry in s["legs"]:
        energy = entry.get("total_energy_J")
        cot = entry.get("cost_of_transport_J_per_m")
        rows.append((str(entry["leg"]), entry["mode"],
                     flown.mission.legs[entry["leg"] - 1].name or "-",
                     f"{entry['start_s']:.6g}-{entry['end_s']:.6g}",
                     "-" if energy is None else f"{energy / 3600.0:.4g}",
                     "-" if cot is None else f"{cot:.4g}",
                     leg_check(entry)))
    widths = [max(len(r[k]) for r in [header, *rows]) for k in range(len(header) - 1)]
    lines = ["  ".join(f"{c:<{w}}" for c, w in zip(row, widths, strict=False)) + "  " + row[-1]
             for row in [header, *rows]]
    totals = [
        ("mission", s["mission"]), ("vehicle", s["vehicle"]), ("model", s["model"]),
        ("status", s["status"] if result.valid else f"{s['status']} (INVALID RESULT)"),
        ("message", s["message"]), ("simulated time", f"{s['t_final_s']:.6g} s"),
    ]
    if s["horizontal_distance_m"] is not None:
        totals += [("depth range", "{:.2f} .. {:.2f} m".format(*s["depth_range_m"])),
                   ("horizontal distance", f"{s['horizontal_distance_m']:.2f} m")]
    margin = s.get("buoyancy_margin")
    if margin:
        totals.append(("buoyancy margin", (
            f"{margin['climb_N']:+.3g} N to climb, {margin['dive_N']:+.3g} N to dive at the "
            f"deepest point ({margin['depth_m']:.1f} m, {margin['density_kgm3']:.2f} kg/m^3)")))
    if s.get("energy"):
        en = s["energy"]
        per = ", ".join(f"{k} {v / 3600.0:.3g}" for k, v in en["energy_J"].items())
        totals += [("energy used", f"{en['total_Wh']:.4g} Wh ({per} Wh)"),
                   ("cost of transport", f"{en['cost_of_transport_J_per_m']:.4g} J/m")]
    return "\n".join(lines) + "\n\n" + aligned_rows([*totals, *extra_rows])


__all__ = ["leg_check", "mission_report"]
