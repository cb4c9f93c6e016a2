"""The sea at the vehicle: the water column and the current, read from the packed water
(:func:`pack_water`, one float64 array) at the vehicle's depth and time.

Between levels (knots) every quantity is linear in depth (and in time for the current);
beyond the table's ends density, temperature and current hold their end values and the
pressure continues hydrostatically, p = p_end + rho_end g (z - z_end), never below zero.
Water without levels is the vehicle's own uniform water (``layout.P_RHO``), with
p = rho g z and the hull at its reference temperature; without current knots it leaves
the model's constant current (``layout.P_CURRENT_*``).

The right-hand side looks the sea up once per evaluation (:func:`sea_at`, inlined where
the water is) and passes the numbers down.
"""

import numpy as np

from . import layout as L
from .jit import kernel
from .records import Sea
from .schedule import last_knot_at_or_before

# The packed water: one float64 array (passing it costs one reference count; a record of
# seven arrays cost seven at every use), a header of counts, then the tables:
#   [n_levels, n_times, n_depths,
#    depth (n_levels), density, temperature, pressure (n_levels each),
#    current_times (n_times), current_depths (n_depths),
#    current (n_times x n_depths x 3, C order: [time, depth, north/east/down])]
W_LEVELS, W_TIMES, W_DEPTHS = 0, 1, 2
W_HEADER = 3


def pack_water(depth=(), density=(), temperature=(), pressure=(), current_times=(),
               current_depths=(), current=None) -> np.ndarray:
    """The packed water of a water column (levels ``depth`` z [m], increasing, with their
    in-situ density [kg/m^3], temperature [deg C] and sea pressure [Pa]; none: the
    vehicle's uniform water) and a current table (``current[i, j]`` (north, east, down)
    [m/s] at ``current_times[i]`` [s] and ``current_depths[j]`` [m]; none: the model's
    constant current)."""
    column = [np.asarray(a, dtype=float).ravel() for a in (depth, density, temperature,
                                                           pressure)]
    times, depths = (np.asarray(a, dtype=float).ravel() for a in (current_times,
                                                                  current_depths))
    table = np.zeros((0, 0, 3)) if current is None else np.asarray(current, dtype=float)
    if len({a.size for a in column}) != 1 or table.shape != (times.size, depths.size, 3):
        raise ValueError("pack_water: the column's four tables must have one length and "
                         "the current table the shape (times, depths, 3)")
    header = [column[0].size, times.size, depths.size]
    return np.ascontiguousarray(np.concatenate([np.array(header, dtype=float), *column,
                                                times, depths, table.ravel()]))


def current_times_count(water) -> int:
    """The number of times of a packed current table (0: the model's constant current)."""
    return int(water[W_TIMES])


@kernel(inline="always")
def _cell(table, lo, n, value, hint):
    """(k, f, inside): ``value`` lies the fraction f of the way from table[lo + k] to
    table[lo + k + 1] of the n knots table[lo:lo + n] (n >= 2); outside the knots f is
    clamped to 0 or 1 and ``inside`` is False. ``hint``: the k of the last look-up (any
    int; -1 for none), tried before a binary search (the same k: the knots increase)."""
    if value <= table[lo]:
        return 0, 0.0, value == table[lo]
    if value >= table[lo + n - 1]:
        return n - 2, 1.0, value == table[lo + n - 1]
    if 0 <= hint < n - 1 and table[lo + hint] <= value < table[lo + hint + 1]:
        k = hint  # still in the cell of the last look-up: no search
    else:
        k = last_knot_at_or_before(table, lo, lo + n, value) - lo
    return k, (value - table[lo + k]) / (table[lo + k + 1] - table[lo + k]), True


@kernel(inline="always")
def _column(z, water, prm, hint):
    """((rho, T, p), the level cell found) at depth z: :func:`water_at`, the search
    starting at the cell ``hint``."""
    n = int(water[W_LEVELS])
    g = prm[L.P_G]
    if n == 0:
        rho = prm[L.P_RHO]
        return (rho, prm[L.P_HULL_T0], rho * g * max(z, 0.0)), hint
    depth = W_HEADER
    density, temperature, pressure = depth + n, depth + 2 * n, depth + 3 * n
    if n == 1 or z <= water[depth]:
        end = 0
    elif z >= water[depth + n - 1]:
        end = n - 1
    else:
        k, f, _ = _cell(water, depth, n, z, hint)
        rho = water[density + k] + f * (water[density + k + 1] - water[density + k])
        temp = water[temperature + k] + f * (water[temperature + k + 1]
                                             - water[temperature + k])
        p = water[pressure + k] + f * (water[pressure + k + 1] - water[pressure + k])
        return (rho, temp, p), k
    rho = water[density + end]
    p = water[pressure + end] + rho * g * (z - water[depth + end])
    return (rho, water[temperature + end], max(p, 0.0)), hint


@kernel(inline="always")
def water_at(z, water, prm):
    """(rho [kg/m^3], T [deg C], p [Pa]): in-situ density, temperature and sea pressure
    at depth z."""
    return _column(z, water, prm, -1)[0]


@kernel(inline="always")
def hull_volume(pressure, temperature, prm):
    """Displaced volume of the hull at sea pressure p and in-situ temperature T [m^3]:
    V0 (1 - epsilon p + alpha_T (T - T0)) (Merckelbach et al. 2019, eq. 6)."""
    return prm[L.P_VOLUME] * (1.0 - prm[L.P_HULL_COMPRESSIBILITY] * pressure
                              + prm[L.P_HULL_EXPANSION] * (temperature - prm[L.P_HULL_T0]))


@kernel(inline="always")
def has_current_table(water):
    return water[W_TIMES] > 0.0


@kernel(inline="always")
def current_at(t, z, water):
    """The tabulated current at time t and depth z: (v_c, dv_c/dt, dv_c/dz), each a
    (north, east, down) triple [m/s, m/s^2, 1/s], bilinear in (t, z); the derivatives
    are those of the interpolant, zero beyond the table."""
    return _current(t, z, water, -1, -1)[0]


@kernel(inline="always")
def _current(t, z, water, hint_t, hint_z):
    """(:func:`current_at`, the (time, depth) cell found), the searches starting at the
    cells of the hints."""
    nt, nd = int(water[W_TIMES]), int(water[W_DEPTHS])
    times = W_HEADER + 4 * int(water[W_LEVELS])
    depths = times + nt
    cur = depths + nd
    i = i1 = j = j1 = 0
    ft = fz = 0.0
    dt = dz = 0.0  # 1 / knot spacing inside the table, 0 outside (no slope)
    if nt > 1:
        i, ft, inside = _cell(water, times, nt, t, hint_t)
        i1 = i + 1
        if inside:
            dt = 1.0 / (water[times + i1] - water[times + i])
    if nd > 1:
        j, fz, inside = _cell(water, depths, nd, z, hint_z)
        j1 = j + 1
        if inside:
            dz = 1.0 / (water[depths + j1] - water[depths + j])
    v0 = v1 = v2 = a0 = a1 = a2 = s0 = s1 = s2 = 0.0
    for c in range(3):
        c00, c01 = water[cur + (i * nd + j) * 3 + c], water[cur + (i * nd + j1) * 3 + c]
        c10, c11 = water[cur + (i1 * nd + j) * 3 + c], water[cur + (i1 * nd + j1) * 3 + c]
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
    return ((v0, v1, v2), (a0, a1, a2), (s0, s1, s2)), (i, j)


@kernel(inline="always")
def _sea(t, z, water, prm, hints):
    """(the Sea at time t and depth z, the cells found): :func:`sea_at`, each search
    starting at its cell in ``hints`` (level, current time, current depth; -1: none)."""
    (rho, temperature, pressure), level = _column(z, water, prm, hints[0])
    if has_current_table(water):
        (vc, rate, shear), (i, j) = _current(t, z, water, hints[1], hints[2])
        return Sea(rho, temperature, pressure, vc, rate, shear, True), (level, i, j)
    still = (0.0, 0.0, 0.0)
    return (Sea(rho, temperature, pressure,
                (prm[L.P_CURRENT_N], prm[L.P_CURRENT_E], prm[L.P_CURRENT_D]), still, still,
                False), (level, hints[1], hints[2]))


@kernel(inline="always")
def sea_at(t, z, water, prm):
    """The :class:`~hugsim.core.records.Sea` at time t and depth z: :func:`water_at`, and
    :func:`current_at` where ``water`` has a current table, else the model's constant
    current (``layout.P_CURRENT_*``) with no rates."""
    return _sea(t, z, water, prm, (-1, -1, -1))[0]


@kernel(inline="always")
def sea_at_cells(t, z, water, prm, work):
    """:func:`sea_at`, the cells of the tables where the last look-up found them kept in
    ``work`` (``layout.WORK_CELLS``): along a trajectory the depth and the time rarely
    leave their cell between two evaluations, so most look-ups need no search."""
    c = L.WORK_CELLS
    sea, (level, i, j) = _sea(t, z, water, prm,
                              (int(work[c]), int(work[c + 1]), int(work[c + 2])))
    work[c], work[c + 1], work[c + 2] = level, i, j
    return sea
