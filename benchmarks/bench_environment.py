"""Benchmark: the cost of the sea. One compiled 1000 s 6-DOF run (half thrust, as in
paper-thruster, on hug-consistent, with a slow dive) in uniform water against the same run
in a 50-level water column with a current table over depth and time (50 depths x 4
times).

Run by hand (not part of the test suite):

    python benchmarks/bench_environment.py [--repeat 15]

Both runs are measured in this process, interleaved, and reported as medians and their
ratio (the issue's bound: at most 1.5). The vehicle is ballasted neutral at 20 m in the
column; the uniform-water run uses the column's density at 20 m, so both fly about the
same path. Right-hand-side evaluations of each are printed too: the ratio of time per
evaluation separates the cost of the table look-ups from any change in the steps taken.

The third run adds a cross-track (east) current sheared with depth. That is another
problem, not the same one dearer: the water accelerating sideways as the vehicle dives
rocks hug-consistent's roll mode (3.6 rad/s, almost undamped: its only roll damping is
K_pp p|p|), by about 1e-6 rad, and the error control follows that oscillation for the
whole run (about 4x the steps). Its time per evaluation stays that of the others.
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import time

import numpy as np

import hugsim
from hugsim.environment import CurrentTable, Environment, WaterColumn
from hugsim.model import ballasted


def sea(levels: int = 50, cross_track: bool = False) -> Environment:
    """A 50-level summer column and a current over 50 depths and 4 times: along the track
    (north and down), or with a cross-track (east) component too."""
    z = np.linspace(0.0, 200.0, levels)
    temperature = 9.0 + 7.0 * 0.5 * (1.0 - np.tanh((z - 30.0) / 6.0))
    salinity = 34.6 + 0.4 * 0.5 * (1.0 + np.tanh((z - 30.0) / 6.0))
    water = WaterColumn.from_ts(z, temperature, salinity, latitude_deg=54.0, longitude_deg=7.0)
    times = np.array([0.0, 300.0, 600.0, 1000.0])
    north = 0.2 * np.exp(-z / 40.0)[None, :] * (1.0 + 0.1 * np.arange(4))[:, None]
    east = 0.1 * np.exp(-z / 60.0)[None, :] * np.ones((4, 1)) * cross_track
    down = 0.002 * np.sin(z / 20.0)[None, :] * np.ones((4, 1))
    return Environment(water, CurrentTable(times, z, np.stack([north, east, down], axis=-1)))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=15)
    args = ap.parse_args()
    env = sea()
    vehicle = ballasted(hugsim.load_vehicle("hug-consistent"), env, 20.0)
    rho20 = float(env.water.at(20.0)[0])
    uniform_vehicle = dataclasses.replace(
        vehicle, environment=dataclasses.replace(vehicle.environment,
                                                 water_density_kgm3=rho20))
    # paper-thruster's half thrust, with a little weight and the elevator down: a slow dive
    inputs = hugsim.Inputs(thrust=0.5, buoyancy_change=-0.5, elevator=np.radians(3.0))
    models = {"uniform water": hugsim.GliderModel(uniform_vehicle, "6dof"),
              "50-level column + current table": hugsim.GliderModel(vehicle, "6dof",
                                                                    environment=env),
              "  ... with a cross-track current": hugsim.GliderModel(
                  vehicle, "6dof", environment=sea(cross_track=True))}
    x0 = np.zeros(12)
    x0[2] = 20.0
    for model in models.values():  # compile outside the timing
        hugsim.simulate(model, inputs, 1.0, x0, backend="compiled")
    times = {name: [] for name in models}
    runs = {}
    for _ in range(args.repeat):
        for name, model in models.items():
            t0 = time.perf_counter()
            runs[name] = hugsim.simulate(model, inputs, 1000.0, x0, dt_s=1.0,
                                         backend="compiled")
            times[name].append(time.perf_counter() - t0)
    base = statistics.median(times["uniform water"])
    base_nfev = runs["uniform water"].solver["nfev"]
    for name, ts in times.items():
        med, nfev = statistics.median(ts), runs[name].solver["nfev"]
        z = runs[name].state("z")
        print(f"{name:<34} median {1e3 * med:7.2f} ms  ratio {med / base:5.2f}  "
              f"nfev {nfev:6d}  per evaluation {med / nfev / (base / base_nfev):5.2f}  "
              f"depth {z.min():.1f}..{z.max():.1f} m  status {runs[name].status}")


if __name__ == "__main__":
    main()
