"""Numbers behind docs/analysis.md other than the LQR example.

Run:  python docs/scripts/analysis_tables.py      (a few seconds)

1. The graver2005-slocum steady glide at -25 deg, 0.3 m/s against the published values,
   and the shallowest glide against its closed form.
2. Physical estimates of the modes of hug-consistent in level flight at 0.79 m/s, and the
   source of the small roll damping.
3. The python-control adapters: to_statespace() and to_nlsys() against linearize().
4. The linear range (how small a step is small) at several trims, and with the q|q| pitch
   damping scaled or removed.
Units: SI and radians inside, degrees in the printout, named so.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

import hugsim
from hugsim.analysis import (
    TrimError,
    compare_step,
    find_operating_point,
    format_linear_ranges,
    linear_range,
    linear_ranges,
    linearize,
    shallowest_glide,
    trim_glide,
    trim_level_flight,
)
from hugsim.analysis.linearize import to_nlsys

# Graver (2005) / Leonard and Graver (2001): steady glide at -25 deg, 0.3 m/s
PUBLISHED = {"angle_of_attack_deg": 2.023, "pitch_deg": -22.977, "net_ballast_g": 47.3,
             "moving_mass_r_p1_cm": 1.983}


def graver():
    print("== 1. graver2005-slocum, glide at -25 deg, 0.3 m/s")
    veh = hugsim.load_vehicle("graver2005-slocum")
    model = hugsim.GliderModel(veh, "longitudinal")
    op = trim_glide(model, -25.0, 0.3)
    s = op.summary()
    ours = {"angle_of_attack_deg": s["angle_of_attack_deg"],
            "pitch_deg": s["states"]["theta_deg"],
            "net_ballast_g": 1000 * s["net_ballast_kg"],
            # neutral-point formula: x_G = (m_mm / m) r_p1, so mass_shift is r_p1
            "moving_mass_r_p1_cm": 100 * op.input("mass_shift")}
    for k, pub in PUBLISHED.items():
        print(f"  {k:<22s} published {pub:9.3f}   hugsim {ours[k]:10.4f}   "
              f"difference {ours[k] - pub:+.4f}")
    print(f"  residual {op.residual_norm:.2g}")
    ld = veh.lift_drag
    gamma, alpha, ratio = shallowest_glide(model, 0.3)
    a_star = math.sqrt(ld.K_D0 / ld.K_D)
    ratio_star = ld.K_L / (2 * math.sqrt(ld.K_D0 * ld.K_D))
    print(f"  shallowest glide: {math.degrees(gamma):.4f} deg at alpha "
          f"{math.degrees(alpha):.4f} deg, L/D {ratio:.4f}")
    print(f"  closed form alpha* = sqrt(K_D0/K_D) = {math.degrees(a_star):.4f} deg, "
          f"(L/D)max = K_L/(2 sqrt(K_D0 K_D)) = {ratio_star:.4f}, "
          f"gamma = -atan(1/(L/D)) = {-math.degrees(math.atan(1 / ratio_star)):.4f} deg")
    for v in (0.2, 0.5):
        print(f"  at {v} m/s: {math.degrees(shallowest_glide(model, v)[0]):.4f} deg")
    # the two angle-of-attack branches of a glide just steeper than the shallowest
    gamma = math.radians(-6.5)
    low = trim_glide(model, -6.5, 0.3)
    a0 = math.radians(22.0)
    x0 = np.zeros(model.n_states)
    x0[[2, 3, 4]] = gamma + a0, 0.3 * math.cos(a0), 0.3 * math.sin(a0)
    u0 = np.zeros(model.n_inputs)
    u0[model.input_names.index("buoyancy_change")] = -1.0
    high = find_operating_point(model, x0, u0, free_states=("theta", "u", "w"),
                                free_inputs=("buoyancy_change", "mass_shift"),
                                constraints={"speed": 0.3, "flight_path_angle": gamma})
    for name, o in (("trim_glide (guess 2 deg)", low),
                    ("find_operating_point, guess 22 deg", high)):
        alpha = math.degrees(o.outputs()["angle_of_attack"])
        print(f"  -6.5 deg, 0.3 m/s, {name}: alpha {alpha:.3f} deg, buoyancy_change "
              f"{o.input('buoyancy_change'):.4f} N, mass_shift {o.input('mass_shift'):.5f} m")


def thrust_assisted():
    print("\n== 1b. hug-consistent, thrust-assisted glide at -10 deg, 0.5 m/s, thrust 0.2")
    model = hugsim.GliderModel(hugsim.load_vehicle("hug-consistent"), "longitudinal")
    gamma = math.radians(-10.0)
    for a in (1, 3, 5, 8, 12):
        a0 = math.radians(a)
        x0 = np.zeros(model.n_states)
        x0[[2, 3, 4]] = gamma + a0, 0.5 * math.cos(a0), 0.5 * math.sin(a0)
        u0 = np.zeros(model.n_inputs)
        u0[model.input_names.index("thrust")] = 0.2
        u0[model.input_names.index("buoyancy_change")] = -1.0
        try:
            find_operating_point(model, x0, u0, free_states=("theta", "u", "w"),
                                 free_inputs=("buoyancy_change", "mass_shift"),
                                 constraints={"speed": 0.5, "flight_path_angle": gamma},
                                 check_limits=False)
            print(f"  guess alpha {a} deg: converged")
        except TrimError as exc:
            print(f"  guess alpha {a} deg: {exc}")


def mode_estimates():
    print("\n== 2. hug-consistent, level flight at 0.79 m/s: physical estimates of the modes")
    veh = hugsim.load_vehicle("hug-consistent")
    V = 0.79
    rb, am = veh.rigid_body, veh.added_mass.derivatives
    d = veh.damping.coefficients
    zgw = rb.cg_m[2] * veh.weight_N
    Iy, Ix, Iz = (rb.inertia.Iyy - am["M_qdot"], rb.inertia.Ixx - am["K_pdot"],
                  rb.inertia.Izz - am["N_rdot"])
    m = rb.mass_kg
    print(f"  z_G W = {rb.cg_m[2]} m x {veh.weight_N:.3f} N = {zgw:.4f} N m")
    wp, wr = math.sqrt(zgw / Iy), math.sqrt(zgw / Ix)
    print(f"  pitch pendulum sqrt(z_G W/(I_y - M_qdot)) = sqrt({zgw:.4f}/{Iy:.2f}) = "
          f"{wp:.4f} rad/s, period {2 * math.pi / wp:.3f} s; "
          f"damping M_uq |u| / (2 (I_y - M_qdot)) = {d['M_uq'] * V / (2 * Iy):.4f} 1/s")
    print(f"  roll pendulum sqrt(z_G W/(I_x - K_pdot)) = sqrt({zgw:.4f}/{Ix:.4f}) = "
          f"{wr:.4f} rad/s, period {2 * math.pi / wr:.4f} s; linear roll damping 0 "
          f"(K_pp = {d['K_pp']} acts on p|p| only)")
    print(f"  surge 2 X_uu |u| / (m - X_udot) = {2 * d['X_uu'] * V / (m - am['X_udot']):.5f} 1/s")
    print(f"  heave Z_uw |u| / (m - Z_wdot)   = {d['Z_uw'] * V / (m - am['Z_wdot']):.5f} 1/s")
    print(f"  sway  Y_uv |u| / (m - Y_vdot)   = {d['Y_uv'] * V / (m - am['Y_vdot']):.5f} 1/s")
    print(f"  yaw   N_ur |u| / (I_z - N_rdot) = {d['N_ur'] * V / Iz:.5f} 1/s")

    lon = linearize(trim_level_flight(hugsim.GliderModel(veh, "longitudinal"), V))
    pq = lon.subsystem(states=("theta", "q", "w"))
    A11, A12, A21, A22 = pq.A[:2, :2], pq.A[:2, 2:], pq.A[2:, :2], pq.A[2:, 2:]
    ev2 = np.linalg.eigvals(A11)[0]
    evr = np.linalg.eigvals(A11 - A12 @ np.linalg.solve(A22, A21))[0]
    print(f"  pitch mode from the (theta, q) block alone: {ev2.real:+.5f} +-{abs(ev2.imag):.5f}j;"
          f" with heave residualized: {evr.real:+.5f} +-{abs(evr.imag):.5f}j")

    def roll_eig(vehicle):
        lin = linearize(trim_level_flight(hugsim.GliderModel(vehicle, "6dof"), V))
        return next(md.eigenvalue for md in lin.modes() if "roll" in md.label)

    six = linearize(trim_level_flight(hugsim.GliderModel(veh, "6dof"), V))
    rv = six.subsystem(states=("r", "v")).A
    print(f"  yaw rate alone: {rv[0, 0]:+.5f} 1/s; with sway residualized: "
          f"{rv[0, 0] - rv[0, 1] * rv[1, 0] / rv[1, 1]:+.5f} 1/s")
    ev = roll_eig(veh)
    print(f"  6-DOF roll mode {ev.real:+.5f} +-{ev.imag:.5f}j")
    for name in ("Y_uv", "K_pp"):
        c = dict(d)
        c[name] = 0.0
        v2 = dataclasses.replace(veh, damping=dataclasses.replace(veh.damping, coefficients=c))
        ev = roll_eig(v2)
        print(f"    with {name} = 0: {ev.real:+.6f} +-{ev.imag:.5f}j")
    inertia = dataclasses.replace(rb.inertia, Ixz=0.0)
    v3 = dataclasses.replace(veh, rigid_body=dataclasses.replace(rb, inertia=inertia))
    ev = roll_eig(v3)
    print(f"    with I_xz = 0: {ev.real:+.6f} +-{ev.imag:.5f}j")


def control_adapters():
    print("\n== 3. python-control adapters")
    try:
        import control
    except ImportError:
        print("  python-control not installed: pip install 'hugsim[control]'")
        return
    model = hugsim.GliderModel(hugsim.load_vehicle("hug-consistent"), "longitudinal")
    op = trim_level_flight(model, 0.79)
    lin = linearize(op)
    ss = lin.to_statespace()
    print(f"  to_statespace(): {type(ss).__name__}, states {ss.state_labels}, "
          f"inputs {ss.input_labels}")
    nl = to_nlsys(model)
    lin_c = nl.linearize(op.x, op.u)
    print(f"  to_nlsys(): {type(nl).__name__} {nl.name!r}; its python-control linearization "
          f"differs from hugsim's A by {np.max(np.abs(lin_c.A - lin.A)):.2g}, B by "
          f"{np.max(np.abs(lin_c.B - lin.B)):.2g} (estimated error {lin.step_error:.2g})")
    resp = control.input_output_response(nl, np.linspace(0, 50, 51), np.tile(op.u, (51, 1)).T,
                                         op.x)
    drift = np.max(np.abs(resp.states[1:, -1] - op.x[1:]))
    print(f"  input_output_response from the trim, 50 s: largest drift of z, theta, u, w, q "
          f"{drift:.2g}")


def _ranges(op):
    return format_linear_ranges(linear_ranges(op))


def linear_range_tables():
    print("\n== 4. linear range (within 2 % over 200 s)")
    vehicle = hugsim.load_vehicle("hug-consistent")
    model = hugsim.GliderModel(vehicle, "longitudinal")
    for label, op in (("level flight 0.79 m/s", trim_level_flight(model, 0.79)),
                      ("level flight 0.5 m/s", trim_level_flight(model, 0.5)),
                      ("glide -30 deg, 0.2 m/s", trim_glide(model, -30.0, 0.2))):
        print(f"  hug-consistent, {label}:\n{_ranges(op)}")
    graver_model = hugsim.GliderModel(hugsim.load_vehicle("graver2005-slocum"), "longitudinal")
    print(f"  graver2005-slocum, glide -25 deg, 0.3 m/s:\n"
          f"{_ranges(trim_glide(graver_model, -25.0, 0.3))}")
    op = trim_level_flight(model, 0.79)
    travel = np.ptp(model.input_limits()["elevator"])
    step = compare_step(op, "elevator", 0.001 * travel).mismatch()
    print("  elevator step of 0.1 % of the travel, mismatch per state [%]: "
          + ", ".join(f"{k} {100 * v:.3g}" for k, v in step.items()))
    k = model.state_names.index("q")
    peak_q = np.max(np.abs(compare_step(op, "elevator", 0.01 * travel).nonlinear[:, k]))
    d = vehicle.damping.coefficients
    m_uq, m_qq = d["M_uq"] * 0.79, d["M_qq"]
    print(f"  elevator step of 1 %: peak pitch rate {math.degrees(peak_q):.3f} deg/s; there "
          f"|M_qq q| = {abs(m_qq * peak_q):.3f} against |M_uq| |u| = {abs(m_uq):.3f} N m s "
          f"({abs(m_qq * peak_q / m_uq):.0%})")
    for m_qq_new in (-63.0, 0.0):
        c = dict(d, M_qq=m_qq_new)
        v2 = dataclasses.replace(vehicle, damping=dataclasses.replace(vehicle.damping,
                                                                      coefficients=c))
        op2 = trim_level_flight(hugsim.GliderModel(v2, "longitudinal"), 0.79)
        f = linear_range(op2, "elevator").fractions
        print(f"  M_qq = {m_qq_new:g}: elevator range theta {100 * f['theta']:.2g} %, "
              f"w {100 * f['w']:.2g} %, q {100 * f['q']:.2g} %")


if __name__ == "__main__":
    graver()
    thrust_assisted()
    mode_estimates()
    control_adapters()
    linear_range_tables()
