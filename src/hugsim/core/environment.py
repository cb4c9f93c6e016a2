"""The sea at the vehicle: the water column and the current, read from the tables of a
:class:`~hugsim.core.records.Water` record at the vehicle's depth and time.

Between levels (knots) every quantity is linear in depth (and in time for the current);
beyond the table's ends density, temperature and current hold their end values and the
pressure continues hydrostatically, p = p_end + rho_end g (z - z_end), never below zero.
A record without levels is the vehicle's own uniform water (``layout.P_RHO``), with
p = rho g z and the hull at its reference temperature; one without current knots leaves
the model's constant current (``layout.P_CURRENT_*``).
"""

from . import layout as L
from .jit import kernel
from .schedule import last_knot_at_or_before


@kernel(inline="always")
def _cell(knots, value):
    """(k, f, inside): ``value`` lies the fraction f of the way from knots[k] to
    knots[k + 1] (at least two knots); outside the knots f is clamped to 0 or 1 and
    ``inside`` is False."""
    n = knots.shape[0]
    if value <= knots[0]:
        return 0, 0.0, value == knots[0]
    if value >= knots[n - 1]:
        return n - 2, 1.0, value == knots[n - 1]
    k = last_knot_at_or_before(knots, 0, n, value)
    return k, (value - knots[k]) / (knots[k + 1] - knots[k]), True


@kernel
def water_at(z, water, prm):
    """(rho [kg/m^3], T [deg C], p [Pa]): in-situ density, temperature and sea pressure
    at depth z."""
    depth = water.depth
    n = depth.shape[0]
    g = prm[L.P_G]
    if n == 0:
        rho = prm[L.P_RHO]
        return rho, prm[L.P_HULL_T0], rho * g * max(z, 0.0)
    if n == 1 or z <= depth[0]:
        end = 0
    elif z >= depth[n - 1]:
        end = n - 1
    else:
        k, f, _ = _cell(depth, z)
        rho = water.density[k] + f * (water.density[k + 1] - water.density[k])
        temp = water.temperature[k] + f * (water.temperature[k + 1] - water.temperature[k])
        p = water.pressure[k] + f * (water.pressure[k + 1] - water.pressure[k])
        return rho, temp, p
    rho = water.density[end]
    p = water.pressure[end] + rho * g * (z - depth[end])
    return rho, water.temperature[end], max(p, 0.0)


@kernel(inline="always")
def hull_volume(pressure, temperature, prm):
    """Displaced volume of the hull at sea pressure p and in-situ temperature T [m^3]:
    V0 (1 - epsilon p + alpha_T (T - T0)) (Merckelbach et al. 2019, eq. 6)."""
    return prm[L.P_VOLUME] * (1.0 - prm[L.P_HULL_COMPRESSIBILITY] * pressure
                              + prm[L.P_HULL_EXPANSION] * (temperature - prm[L.P_HULL_T0]))


@kernel(inline="always")
def has_current_table(water):
    return water.current_times.shape[0] > 0


@kernel
def current_at(t, z, water):
    """The tabulated current at time t and depth z: (v_c, dv_c/dt, dv_c/dz), each a
    (north, east, down) triple [m/s, m/s^2, 1/s], bilinear in (t, z); the derivatives
    are those of the interpolant, zero beyond the table."""
    times, depths, cur = water.current_times, water.current_depths, water.current
    i = i1 = j = j1 = 0
    ft = fz = 0.0
    dt = dz = 0.0  # 1 / knot spacing inside the table, 0 outside (no slope)
    if times.shape[0] > 1:
        i, ft, inside = _cell(times, t)
        i1 = i + 1
        if inside:
            dt = 1.0 / (times[i1] - times[i])
    if depths.shape[0] > 1:
        j, fz, inside = _cell(depths, z)
        j1 = j + 1
        if inside:
            dz = 1.0 / (depths[j1] - depths[j])
    v0 = v1 = v2 = a0 = a1 = a2 = s0 = s1 = s2 = 0.0
    for c in range(3):
        c00, c01 = cur[i, j, c], cur[i, j1, c]
        c10, c11 = cur[i1, j, c], cur[i1, j1, c]
        early = c00 + fz * (c01 - c00)  # at times[i]
        late = c10 + fz * (c11 - c10)  # at times[i1]
        value = early + ft * (late - early)
        rate = (late - early) * dt
        shear = ((c01 - c00) + ft * ((c11 - c10) - (c01 - c00))) * dz
        if c == 0:
            v0, a0, s0 = value, rate, shear
        elif c == 1:
            v1, a1, s1 = value, rate, shear
        else:
            v2, a2, s2 = value, rate, shear
    return (v0, v1, v2), (a0, a1, a2), (s0, s1, s2)
