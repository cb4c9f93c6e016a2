"""Physical-consistency rules for a vehicle. Each violation is a :class:`Finding`.

The rules are those a physically realisable vehicle in an ideal-plus-viscous fluid must
obey (Fossen 2011, ch. 3 and 6): positive masses and volumes, an inertia tensor that a
mass distribution can have, symmetric positive (semi-)definite inertia matrices,
dissipative damping, ordered limits, and equations with Newton's signs. A rule on one
field is declared with the field (``schema.param(check=...)``: :data:`CHECKS`); the rules
here read several, or the rows of a table.
"""

from __future__ import annotations

import math
from functools import cache

import numpy as np

from ..core.layout import PUMP_ETA_MAX_ROWS
from .errors import Finding
from .schema import file_fields, value_at
from .schema import sections as all_sections
from .vehicle import DISSIPATIVE_TERMS, DOF_LETTERS, VELOCITY_LETTERS, Vehicle

_SYM_TOL = 1e-9


def validate_vehicle(vehicle: Vehicle, *, sections=None) -> list[Finding]:
    """Return every physical-consistency violation of ``vehicle`` (empty if none).

    ``sections`` (names of vehicle-file sections, e.g. ``{"damping"}``) restricts the
    checks to the rules that read those sections: an ensemble that varies only damping
    coefficients need not recompute mass-matrix eigenvalues for every run.
    """
    rules = RULES if sections is None else {
        name: rule for name, rule in RULES.items() if RULE_SECTIONS[name] & set(sections)}
    out: list[Finding] = _declared(vehicle, None if sections is None else set(sections))
    for name, rule in rules.items():
        try:
            with np.errstate(all="ignore"):  # absurd values make absurd eigenvalues, not noise
                out += rule(vehicle)
        except (ArithmeticError, ValueError, np.linalg.LinAlgError) as exc:
            # values so far out (a zero mass, 1e308) that the rule's arithmetic fails: the
            # vehicle is not valid, and the declared checks above usually say why
            out.append(Finding(f"({name} rule)", type(exc).__name__,
                               f"could not be evaluated ({exc}): check the values it reads "
                               f"({', '.join(sorted(RULE_SECTIONS[name]))})"))
    return out


# the declared checks of schema.param(check=...): (test, rule as a finding states it)
CHECKS = {
    "> 0": (lambda x: x > 0, "must be > 0"),
    ">= 0": (lambda x: x >= 0, "must be >= 0"),
    "(0, 1]": (lambda x: 0 < x <= 1, "must be in (0, 1]"),
}


@cache
def _checked_fields():
    return tuple(f for f in file_fields() if f.check is not None)


def _declared(v: Vehicle, sections=None) -> list[Finding]:
    """The checks that the vehicle's fields and sections declare (``declare.param(check=
    ...)``, ``declare.section(ordered=...)``)."""
    out = []
    for f in _checked_fields():
        if sections is not None and f.section.split(".")[0] not in sections:
            continue
        value = value_at(v, f.attrs)
        test, rule = CHECKS[f.check]
        if value is not None and not test(value):
            out.append(Finding(f.path, value, rule))
    for sec in all_sections():
        if sections is not None and sec.name.split(".")[0] not in sections:
            continue
        obj = value_at(v, sec.attrs)
        for lo_key, hi_key in sec.ordered:
            out += _ordered(f"{sec.name}.{lo_key}", getattr(obj, lo_key),
                            f"{sec.name}.{hi_key}", getattr(obj, hi_key))
    return out


def _lift_drag(v: Vehicle) -> list[Finding]:
    if v.hydrodynamic_model != "angle-of-attack":
        return []
    ld = v.lift_drag
    out = [Finding(f"lift_drag.{k}", getattr(ld, k), "drag coefficients must be >= 0")
           for k in ("K_D0", "K_D") if getattr(ld, k) < 0]
    if ld.K_beta > 0:
        out.append(Finding("lift_drag.K_beta", ld.K_beta,
                           "a side force along the sideslip (K_beta > 0) pushes the vehicle "
                           "further into it"))
    out += [Finding(f"lift_drag.{k}", getattr(ld, k),
                    "rotational damping must be <= 0 (a positive one feeds energy in)")
            for k in ("K_p", "K_q", "K_r") if getattr(ld, k) > 0]
    return out


def _inertia(v: Vehicle) -> list[Finding]:
    """Principal moments, about CO and about the CG, must be > 0 and obey the triangle
    inequality (I_1 <= I_2 + I_3), as for any real mass distribution."""
    rb = v.rigid_body
    r = np.asarray(rb.cg_m)
    i_o = rb.inertia.matrix()
    # I_g = I_o + m S(r_g)^2 (parallel-axis theorem, Fossen 2011 eq. 3.37)
    s = np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])
    field = "rigid_body.inertia_kgm2"
    value = {k: getattr(rb.inertia, k) for k in ("Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz")}
    out = []
    for where, tensor in (("about CO", i_o), ("about the CG", i_o + rb.mass_kg * s @ s)):
        lam = np.sort(np.linalg.eigvalsh(tensor))
        text = f"principal moments {where} {np.round(lam, 4).tolist()}"
        if lam[0] <= 0:
            out.append(Finding(field, value, f"{text} must all be > 0"))
        elif lam[2] > lam[0] + lam[1] * (1 + 1e-12):
            out.append(Finding(field, value, f"{text} violate the triangle inequality: "
                               f"{lam[2]:.4g} > {lam[0]:.4g} + {lam[1]:.4g}"))
    return out


def _mass_matrices(v: Vehicle) -> list[Finding]:
    out = []
    ma = v.added_mass.matrix()
    asym = np.max(np.abs(ma - ma.T))
    if asym > _SYM_TOL * max(1.0, np.max(np.abs(ma))):
        i, j = np.unravel_index(np.argmax(np.abs(ma - ma.T)), ma.shape)
        out.append(Finding("added_mass", f"M_A[{i},{j}] = {ma[i, j]:.6g}, M_A[{j},{i}] = "
                           f"{ma[j, i]:.6g}", "M_A must be symmetric in an ideal fluid"))
    lam_a = np.linalg.eigvalsh(0.5 * (ma + ma.T))
    if lam_a[0] < -1e-9 * max(1.0, np.max(np.abs(ma))):
        diagonal = [f"{f}_{q}dot" for f, q in zip(DOF_LETTERS, VELOCITY_LETTERS, strict=True)]
        bad = {k: x for k, x in v.added_mass.derivatives.items() if k in diagonal and x > 0}
        out.append(Finding("added_mass", bad or dict(v.added_mass.derivatives),
                           "M_A = -[derivatives] must be positive semi-definite "
                           f"(eigenvalues {np.round(lam_a, 3)}); diagonal derivatives "
                           "such as M_qdot must be <= 0"))
    mm = v.moving_mass
    shifts = sorted({mm.stroke_min_m, 0.0, mm.stroke_max_m})
    # v.mass_matrix(shift) for each, M_A built once, the eigenvalues in one call
    m = np.stack([v.rigid_body_mass_matrix(shift) + ma for shift in shifts])
    lams = np.linalg.eigvalsh(0.5 * (m + m.swapaxes(1, 2)))
    for shift, lam in zip(shifts, lams, strict=True):
        if lam[0] <= 0:
            out.append(Finding("mass matrix M_RB + M_A", f"eigenvalues {np.round(lam, 3)} "
                               f"at moving-mass shift {shift} m",
                               "must be symmetric positive definite"))
            break
    return out


def _damping(v: Vehicle) -> list[Finding]:
    c = v.damping.coefficients
    out = [Finding(f"damping.{k}", x, "anti-damping: a dissipative coefficient must be <= 0")
           for k, x in c.items() if k in DISSIPATIVE_TERMS and x > 0]
    # The lift terms proportional to u form, per unit u, the block -[[Z_uw, Z_uq], [M_uw,
    # M_uq]] acting on (w, q) (and its lateral twin on (v, r)). A lifting surface gives a
    # symmetric positive semi-definite block (k u [[1, -x], [-x, x^2]] for a fin at x);
    # a block whose symmetric part is indefinite feeds energy into the motion.
    for (fw, fq, mw, mq) in (("Z_uw", "Z_uq", "M_uw", "M_uq"), ("Y_uv", "Y_ur", "N_uv", "N_ur")):
        a, d = -c.get(fw, 0.0), -c.get(mq, 0.0)
        b = -0.5 * (c.get(fq, 0.0) + c.get(mw, 0.0))
        if a >= 0 and d >= 0 and b * b > a * d * (1 + 1e-12):
            out.append(Finding(f"damping.{fq}", c.get(fq, 0.0),
                               f"the lift block [[{fw}, {fq}], [{mw}, {mq}]] is not dissipative: "
                               f"({fq} + {mw})^2 / 4 = {b * b:.4g} > {fw} * {mq} = {a * d:.4g}"))
    return out


def _ordered(field_lo, lo, field_hi, hi):
    if lo > hi:
        return [Finding(field_hi, hi, f"limits in the wrong order: {field_lo} = {lo} > "
                        f"{field_hi} = {hi}")]
    return []


def _buoyancy_model(v: Vehicle) -> list[Finding]:
    out = []
    be = v.buoyancy_engine
    if be.model == "latifah-eq15":
        out.append(Finding("buoyancy_engine.model", be.model,
                           "eq. 15, sqrt(dV g)/(c_D A), is not dimensionally a force "
                           "(paper note 13); Archimedes gives rho g dV"))
        if not (be.drag_coefficient > 0 and be.area_m2 > 0):
            out.append(Finding("buoyancy_engine.area_m2", be.area_m2,
                               "eq. 15 needs drag_coefficient > 0 and area_m2 > 0"))
    return out


def _moving_mass(v: Vehicle) -> list[Finding]:
    mm, m = v.moving_mass, v.rigid_body.mass_kg
    out = []
    if not 0 <= mm.mass_kg < m:
        out.append(Finding("moving_mass.mass_kg", mm.mass_kg,
                           f"must be >= 0 and below the vehicle mass {m} kg"))
    if mm.cg_formula == "eq14-printed":
        if not mm.total_mass_kg > 0:
            out.append(Finding("moving_mass.total_mass_kg", mm.total_mass_kg,
                               "eq. 14 needs total_mass_kg > 0"))
        elif abs(mm.total_mass_kg - m) > 1e-9 * m:
            out.append(Finding("moving_mass.total_mass_kg", mm.total_mass_kg,
                               f"eq. 14's total mass differs from rigid_body.mass_kg = {m} "
                               "(paper note 7): one vehicle has one mass"))
        if abs(mm.hull_mass_kg + mm.mass_kg - mm.total_mass_kg) > 1e-9 * max(m, 1.0):
            out.append(Finding("moving_mass.hull_mass_kg", mm.hull_mass_kg,
                               "hull mass + moving mass must equal total_mass_kg"))
    return out


def _equations(v: Vehicle) -> list[Finding]:
    out = []
    if v.equations.coriolis == "eq13-printed":
        out.append(Finding("equations.coriolis", "eq13-printed",
                           "every Coriolis term of eq. 13 has the sign opposite to Newton's "
                           "law (paper note 1): centripetal forces and the Munk moment act "
                           "the wrong way"))
    if v.equations.restoring == "eq13-printed":
        out.append(Finding("equations.restoring", "eq13-printed",
                           "eq. 13 adds +g(eta): a heavy vehicle rises (paper note 2)"))
    return out


def _plausible(v: Vehicle) -> list[Finding]:
    """Values a hybrid glider or AUV cannot have: they are nearly always a unit slip (a
    length in mm, a volume in litres, a mass in grams, a density of 1.0) or a vehicle
    that capsizes. The ranges are wide: every real glider sits well inside them."""
    out = []
    length, diameter = v.length_m, v.diameter_m
    for field, value, lo, hi, hint in (
            ("vehicle.length_m", length, 0.3, 30.0, "a hull length in m (not mm)"),
            ("vehicle.diameter_m", diameter, 0.03, 3.0, "a hull diameter in m (not mm)"),
            ("environment.water_density_kgm3", v.environment.water_density_kgm3, 990.0,
             1060.0, "water: about 1000 fresh, 1020-1030 in the sea, in kg/m^3"),
            ("environment.gravity_ms2", v.environment.gravity_ms2, 9.7, 9.9,
             "the Earth's gravity, 9.78-9.83 m/s^2"),
            ("energy.atmospheric_pressure_Pa", v.energy.atmospheric_pressure_Pa, 8.0e4,
             1.1e5, "the sea-level air pressure, 87-108 kPa, in Pa (not bar or hPa)"),
            ("energy.internal_pressure_Pa", v.energy.internal_pressure_Pa, 1.0e4, 3.0e5,
             "the absolute pressure inside a sealed hull, in Pa (1 atm = 101325 Pa; a "
             "Slocum's partial vacuum about 78 kPa), not bar")):
        if not lo <= value <= hi:
            out.append(Finding(field, value, f"outside [{lo:g}, {hi:g}]: {hint}"))
    if diameter >= length:
        out.append(Finding("vehicle.diameter_m", diameter,
                           f"not below the length {length:g} m: a hull is slender"))
    cylinder = math.pi / 4 * diameter**2 * length
    volume = v.hydrostatics.displaced_volume_m3
    if cylinder > 0 and not 0.2 * cylinder <= volume <= 1.2 * cylinder:
        out.append(Finding("hydrostatics.displaced_volume_m3", volume,
                           f"{volume / cylinder:.3g} times the hull's cylinder "
                           f"(pi/4 D^2 L = {cylinder:.4g} m^3); a volume in m^3 (not litres)?"))
    mass, displaced = v.rigid_body.mass_kg, v.environment.water_density_kgm3 * volume
    if mass > 0 and abs(mass - displaced) > 0.1 * mass:
        out.append(Finding("rigid_body.mass_kg", mass,
                           f"differs from the displaced mass rho V = {displaced:.4g} kg by "
                           f"{100 * abs(mass - displaced) / mass:.3g} %: a glider is trimmed "
                           "near neutral (a mass in kg, not g?)"))
    for field, point in (("rigid_body.cg_m", v.rigid_body.cg_m),
                         ("hydrostatics.cb_m", v.hydrostatics.cb_m)):
        x, y, z = point  # within the hull's bounding box, about CO
        if abs(x) > length / 2 or max(abs(y), abs(z)) > diameter / 2:
            out.append(Finding(field, list(point),
                               f"outside the hull (|x| <= L/2 = {length / 2:g} m, |y|, |z| "
                               f"<= D/2 = {diameter / 2:g} m): a position in m (not mm)?"))
    z_g, z_b = v.rigid_body.cg_m[2], v.hydrostatics.cb_m[2]
    if z_g < z_b:
        out.append(Finding("rigid_body.cg_m[2]", z_g,
                           f"the CG is above the CB (z_G < z_B = {z_b:g} m, z down): the "
                           "vehicle is statically unstable and capsizes"))
    for name in ("elevator", "rudder"):
        fin = getattr(v, name)
        for key in ("min_deg", "max_deg"):
            if abs(getattr(fin, key)) > 90.0:
                out.append(Finding(f"{name}.{key}", getattr(fin, key),
                                   "beyond +-90 deg: a fin deflection in degrees?"))
    mm = v.moving_mass
    for key in ("stroke_min_m", "stroke_max_m"):
        if abs(getattr(mm, key)) > length / 2:
            out.append(Finding(f"moving_mass.{key}", getattr(mm, key),
                               f"beyond half the hull length ({length / 2:g} m): in m?"))
    be = v.buoyancy_engine
    for key in ("volume_min_L", "volume_max_L"):
        if abs(getattr(be, key)) * 1e-3 > 0.2 * volume:
            out.append(Finding(f"buoyancy_engine.{key}", getattr(be, key),
                               f"more than 20 % of the hull volume ({volume * 1e3:.4g} L): in "
                               "litres?"))
    return out


def _pump_efficiency_table(v: Vehicle) -> list[Finding]:
    """A table to interpolate: 2 to PUMP_ETA_MAX_ROWS rows (what the kernel's pump power
    limit holds), sea pressures strictly increasing, efficiencies in (0, 1]."""
    table = v.energy.pump_efficiency_table
    if table is None:
        return []
    field, value = "energy.pump_efficiency_table", [list(row) for row in table]
    out = []
    if not 2 <= len(table) <= PUMP_ETA_MAX_ROWS:
        out.append(Finding(field, value, f"needs 2 to {PUMP_ETA_MAX_ROWS} rows "
                           f"[sea_pressure_dbar, efficiency], has {len(table)}"))
    for k in range(1, len(table)):
        if not table[k][0] > table[k - 1][0]:
            out.append(Finding(field, value, "sea pressures must increase strictly: row "
                               f"{k + 1} ({table[k][0]:g} dbar) is not above row {k} "
                               f"({table[k - 1][0]:g} dbar)"))
            break
    for k, (_, eta) in enumerate(table, 1):
        if not 0 < eta <= 1:
            out.append(Finding(field, value, f"efficiencies must be in (0, 1]: row {k} has "
                               f"{eta:g}"))
            break
    return out


# the rules that read more than one field or a table's rows (the single-number ones are
# declared: CHECKS)
# (the plausible ranges first: a unit slip is the likely cause of what the others find)
RULES = {"plausible": _plausible, "inertia": _inertia, "mass_matrices": _mass_matrices,
         "damping": _damping, "buoyancy_model": _buoyancy_model, "moving_mass": _moving_mass,
         "equations": _equations, "lift_drag": _lift_drag,
         "pump_efficiency_table": _pump_efficiency_table}
# the vehicle-file sections each rule reads
RULE_SECTIONS = {
    "inertia": {"rigid_body"},
    "mass_matrices": {"rigid_body", "added_mass", "moving_mass"},
    "damping": {"damping"},
    "buoyancy_model": {"buoyancy_engine"},
    "moving_mass": {"moving_mass", "rigid_body"},
    "equations": {"equations"},
    "lift_drag": {"lift_drag", "hydrodynamics"},
    "plausible": {"vehicle", "environment", "hydrostatics", "rigid_body", "elevator", "rudder",
                  "moving_mass", "buoyancy_engine", "energy"},
    "pump_efficiency_table": {"energy"},
}

