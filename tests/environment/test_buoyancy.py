"""Buoyancy in a stratified sea: a float settles where its density equals the water's
(rigid hull), or where rho(z) V0 (1 - epsilon p(z)) = m (compressible hull), the depth
computed here from the profile's samples, independently of the kernel's interpolation;
and the vehicle's own uniform water still gives today's numbers."""

from __future__ import annotations

import dataclasses

import gsw
import numpy as np
import pytest
from scipy.optimize import brentq

from hugsim import GliderModel, Inputs, Schedule, simulate
from hugsim.core import layout as L
from hugsim.core.environment import sea_at
from hugsim.core.rhs import generalized_forces
from hugsim.environment import Environment, WaterColumn
from hugsim.params import Damping

LAT, LON = 54.0, 7.0


def summer_column(n: int = 50) -> WaterColumn:
    """A North Sea summer profile: a warm, slightly fresher mixed layer over a thermocline
    at 20-40 m."""
    z = np.linspace(0.0, 100.0, n)
    temperature = 9.0 + 7.0 * 0.5 * (1.0 - np.tanh((z - 30.0) / 6.0))
    salinity = 34.6 + 0.4 * 0.5 * (1.0 + np.tanh((z - 30.0) / 6.0))
    return WaterColumn.from_ts(z, temperature, salinity, latitude_deg=LAT, longitude_deg=LON)


def float_vehicle(hug, density_kgm3: float, compressibility: float = 0.0):
    """hug-consistent as a passive float of the given density at the surface (its mass
    unchanged, its volume m / density), with linear drag on every axis so that it
    settles in minutes instead of the 1/t decay of purely quadratic drag."""
    coefficients = dict(hug.damping.coefficients, X_u=-20.0, Y_v=-20.0, Z_w=-8.0,
                        K_p=-5.0, M_q=-5.0, N_r=-5.0)
    hydro = dataclasses.replace(hug.hydrostatics,
                                displaced_volume_m3=hug.rigid_body.mass_kg / density_kgm3,
                                compressibility_per_Pa=compressibility)
    return dataclasses.replace(hug, damping=Damping(coefficients), hydrostatics=hydro)


def _settle(vehicle, column, kind="longitudinal"):
    model = GliderModel(vehicle, kind, environment=Environment(water=column))
    x0 = np.zeros(model.n_states)  # released at rest at the surface
    run = simulate(model, Inputs(), 8000.0, x0, dt_s=100.0, rtol=1e-10, atol=1e-12)
    assert run.status == "completed"
    return run.state("z")


@pytest.mark.parametrize("kind", ["longitudinal", "6dof"])
def test_rigid_float_settles_where_its_density_is_the_waters(hug, kind):
    column = summer_column()
    target = 1026.0  # kg/m^3: inside the thermocline
    expected = brentq(lambda z: np.interp(z, column.depth_m, column.density_kgm3) - target,
                      0.0, 100.0)
    assert 20.0 < expected < 40.0
    z = _settle(float_vehicle(hug, target), column, kind)
    assert abs(z[-1] - expected) < 0.01
    assert abs(z[-2] - expected) < 0.01  # settled, not passing through


def test_compressible_float_settles_deeper_by_the_analytic_amount(hug):
    """With epsilon = 3e-10 1/Pa (below sea water's own 4.4e-10, so the float is stable)
    the hull shrinks with pressure: it settles where rho(z) (1 - epsilon p(z)) V0 = m."""
    column = summer_column()
    target, eps = 1026.0, 3e-10

    def excess(z):
        rho = np.interp(z, column.depth_m, column.density_kgm3)
        p = np.interp(z, column.depth_m, column.pressure_Pa)
        return rho * (1.0 - eps * p) - target

    expected = brentq(excess, 0.0, 100.0)
    rigid = brentq(lambda z: np.interp(z, column.depth_m, column.density_kgm3) - target,
                   0.0, 100.0)
    assert expected - rigid > 0.1  # the effect is far above the tolerance
    z = _settle(float_vehicle(hug, target, eps), column)
    assert abs(z[-1] - expected) < 0.01


def test_buoyancy_at_depth_uses_the_in_situ_density(hug):
    """The net vertical force on the vehicle at rest at 50 m minus that at the surface is
    g V0 (rho(50) - rho(0)) with rho from gsw at those depths (computed here); for this
    summer profile that is over 1 N, more than the buoyancy engine's 0.75 L stroke."""
    column = summer_column(n=51)  # a level every 2 m: 0 and 50 m are samples
    model = GliderModel(hug, "6dof", environment=Environment(water=column))
    force = []  # upward: minus tau_Z of the right-hand side (NED, z down)
    for z in (0.0, 50.0):
        work = np.zeros(L.N_WORK)
        generalized_forces(np.r_[0.0, 0.0, z, np.zeros(9)], np.zeros(L.N_INPUTS),
                           model.params, sea_at(0.0, z, model.water, model.params), work)
        force.append(-work[L.WORK_TAU + 2])
    rho = []
    for z in (0.0, 50.0):
        t = 9.0 + 7.0 * 0.5 * (1.0 - np.tanh((z - 30.0) / 6.0))
        sp = 34.6 + 0.4 * 0.5 * (1.0 + np.tanh((z - 30.0) / 6.0))
        p = gsw.p_from_z(-z, LAT)
        sa = gsw.SA_from_SP(sp, p, LON, LAT)
        rho.append(gsw.rho(sa, gsw.CT_from_t(sa, t, p), p))
    expected = model.gravity_ms2 * hug.hydrostatics.displaced_volume_m3 * (rho[1] - rho[0])
    assert force[1] - force[0] == pytest.approx(expected, rel=1e-9)
    assert expected > 1.0


def test_uniform_water_of_the_vehicle_gives_todays_numbers(hug):
    """A one-level column of the vehicle's own density and no compressibility: the same
    states, bit for bit, as no environment (pressure is unused by a rigid hull)."""
    inputs = Inputs(buoyancy_change=-1.0, mass_shift=0.05, thrust=0.4)
    a = simulate(GliderModel(hug, "longitudinal"), inputs, 300.0, dt_s=5.0)
    column = WaterColumn.uniform(hug.environment.water_density_kgm3,
                                 hug.hydrostatics.reference_temperature_C)
    b = simulate(GliderModel(hug, "longitudinal", environment=Environment(water=column)),
                 inputs, 300.0, dt_s=5.0)
    np.testing.assert_array_equal(a.states, b.states)


def test_energy_in_the_vehicles_own_water_is_todays(hug):
    """The energy budget reads the water column's density and pressure for the pump; in a
    one-level column of the vehicle's own density it gives today's numbers exactly, and in
    the stratified sea the pump works against the column's in-situ pressure."""
    from hugsim.energy import energy_budget
    inputs = Inputs(buoyancy_change=Schedule.piecewise_constant([0.0, 100.0, 200.0],
                                                                [-1.0, 1.0, -1.0]))
    plain = GliderModel(hug, "longitudinal", actuators=True)
    column = WaterColumn.uniform(hug.environment.water_density_kgm3,
                                 hug.hydrostatics.reference_temperature_C,
                                 gravity_ms2=hug.environment.gravity_ms2)
    same = GliderModel(hug, "longitudinal", actuators=True,
                       environment=Environment(water=column))
    x0 = np.zeros(plain.n_states)
    x0[1] = 30.0
    a = energy_budget(simulate(plain, inputs, 300.0, x0, dt_s=1.0)).totals_J
    b = energy_budget(simulate(same, inputs, 300.0, x0, dt_s=1.0)).totals_J
    assert a == b and a["pump"] > 0.0
    # in the summer column: each volume increase dV = d(Delta_B / (rho(z) g)) costs
    # (p(z) + p_atm - p_int) dV / eta at the in-situ density and pressure, not the vehicle's
    sea = summer_column()
    model = GliderModel(float_vehicle(hug, 1026.0), "longitudinal", actuators=True,
                        environment=Environment(water=sea))
    run = simulate(model, inputs, 300.0, x0, dt_s=1.0)
    z, db = run.state("z"), run.actuator("buoyancy_change")
    g, eng = model.gravity_ms2, model.vehicle.energy
    dv = np.diff(db / (np.interp(z, sea.depth_m, sea.density_kgm3) * g))
    mid = 0.5 * (z[1:] + z[:-1])
    p = (np.interp(mid, sea.depth_m, sea.pressure_Pa) + eng.atmospheric_pressure_Pa
         - eng.internal_pressure_Pa)
    expected = np.sum(np.where(dv > 0, p * dv, 0.0)) / eng.pump_efficiency
    assert energy_budget(run).totals_J["pump"] == pytest.approx(expected, rel=1e-12)
