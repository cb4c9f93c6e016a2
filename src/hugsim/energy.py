"""Energy accounting of a run: power and energy per consumer, battery, endurance, range,
cost of transport.

Consumers (parameters in the vehicle's ``[energy]`` table, :class:`~hugsim.params.Energy`):

- buoyancy pump: the hydraulic work of pushing oil out against the absolute ambient
  pressure, (rho g z + p_atm) dV / eta_pump, for every increase dV of the bladder volume
  (letting oil back in is free); pumping at depth costs more;
- thruster: the thrust power T u over the propulsive efficiency, plus a standby power while
  it runs;
- moving mass and fins: energy per metre of moving-mass travel and per radian of fin
  travel;
- hotel load: a constant power.

The actuators' positions are taken from the result (:meth:`SimResult.actuator`): their
states with actuator dynamics, the commands themselves without; the bladder volume follows
from the buoyancy change by the vehicle's buoyancy-engine model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

CONSUMERS = ("pump", "thruster", "moving_mass", "fins", "hotel")


def bladder_volume_m3(vehicle, buoyancy_change_N):
    """The bladder volume change [m^3] that gives a buoyancy change (inverse of the
    vehicle's buoyancy-engine model)."""
    db = np.asarray(buoyancy_change_N, dtype=float)
    env, eng = vehicle.environment, vehicle.buoyancy_engine
    if eng.model == "latifah-eq15":  # Delta_B = sqrt(dV g) / (c_D A)
        return np.sign(db) * (db * eng.drag_coefficient * eng.area_m2) ** 2 / env.gravity_ms2
    return db / (env.water_density_kgm3 * env.gravity_ms2)


@dataclass
class EnergyBudget:
    """Cumulative energy per consumer on the run's output grid [J], and totals."""

    t: np.ndarray
    cumulative: dict[str, np.ndarray]
    battery_Wh: float
    distance_m: float

    @property
    def totals_J(self) -> dict[str, float]:
        return {k: float(v[-1]) if v.size else 0.0 for k, v in self.cumulative.items()}

    @property
    def total_J(self) -> float:
        return float(sum(self.totals_J.values()))

    def summary(self) -> dict:
        """Energy per consumer, remaining battery, endurance and range at the run's average
        power, and the cost of transport."""
        duration = float(self.t[-1] - self.t[0]) if self.t.size > 1 else 0.0
        total = self.total_J
        power = total / duration if duration > 0 else math.nan
        speed = self.distance_m / duration if duration > 0 else math.nan
        endurance_h = self.battery_Wh / power if power > 0 else math.inf
        return {
            "energy_J": self.totals_J,
            "total_J": total,
            "total_Wh": total / 3600.0,
            "average_power_W": power,
            "battery_remaining_Wh": self.battery_Wh - total / 3600.0,
            "endurance_h": endurance_h,
            "range_km": endurance_h * 3600.0 * speed / 1000.0 if math.isfinite(speed) else
            math.nan,
            "cost_of_transport_J_per_m": total / self.distance_m if self.distance_m > 0 else
            math.inf,
        }


def energy_budget(result) -> EnergyBudget:
    """The energy a run used, per consumer (see the module docstring)."""
    v = result.vehicle
    e, env = v.energy, v.environment
    t = np.asarray(result.t)
    z = result.state("z")
    u = result.state("u")
    n = t.size
    dt = np.diff(t)
    cum = {}
    # pump: each increase of the bladder volume between samples, at the mean depth there
    vol = bladder_volume_m3(v, result.actuator("buoyancy_change"))
    dv = np.diff(vol)
    depth = np.maximum(0.5 * (z[1:] + z[:-1]), 0.0)  # above the surface: atmospheric only
    pressure = env.water_density_kgm3 * env.gravity_ms2 * depth + e.atmospheric_pressure_Pa
    pump = np.where(dv > 0, pressure * dv, 0.0) / e.pump_efficiency
    # thruster: T u / eta over each interval (trapezoid), plus standby while it runs
    thrust = result.actuator("thrust") * v.thruster.max_thrust_N
    # standby while the thruster is commanded on (its spin-down tail is not "on")
    power = np.maximum(thrust * u, 0.0) / e.propulsive_efficiency \
        + np.where(result.input("thrust") > 0, e.thruster_standby_W, 0.0)
    thr = 0.5 * (power[1:] + power[:-1]) * dt
    mm = e.moving_mass_J_per_m * np.abs(np.diff(result.actuator("mass_shift")))
    fins = e.fin_J_per_rad * (np.abs(np.diff(result.actuator("elevator")))
                              + np.abs(np.diff(result.actuator("rudder"))))
    hotel = e.hotel_W * dt
    for name, steps in zip(CONSUMERS, (pump, thr, mm, fins, hotel), strict=True):
        cum[name] = np.concatenate([[0.0], np.cumsum(steps)]) if n else np.zeros(0)
    distance = float(result.outputs()["horizontal_distance"][-1]) if n else 0.0
    return EnergyBudget(t, cum, e.battery_Wh, distance)
