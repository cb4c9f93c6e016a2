"""Pitch, depth, speed and heading autopilots, flown sampled on the nonlinear hug-consistent
model (measured numbers in docs/control.md, "Autopilots")."""

import math

import numpy as np
import pytest

from hugsim.analysis import OperatingPoint, trim_level_flight
from hugsim.control import simulate_sampled
from hugsim.control.autopilot import (
    DepthAutopilot,
    HeadingAutopilot,
    PitchAutopilot,
    SpeedAutopilot,
    wrap_angle,
)
from hugsim.model import GliderModel
from hugsim.params import load_vehicle


def trim_inputs(op):
    return {name: float(v) for name, v in zip(op.model.input_names, op.u, strict=True)}


def start(op, **states):
    x = op.x.copy()
    for name, value in states.items():
        x[op.model.state_names.index(name)] = value
    return x


def settling_time(t, y, target, band):
    """First time after which |y - target| <= band for the rest of the run (inf if never)."""
    outside = np.flatnonzero(np.abs(y - target) > band)
    if not outside.size:
        return t[0]
    return t[outside[-1] + 1] if outside[-1] + 1 < t.size else math.inf


def naive(autopilot):
    """The same autopilot without anti-windup: its PIDs integrate always (the command is
    still clipped to the actuator limits by the autopilot)."""
    pids = [autopilot.pid] + ([autopilot.pitch.pid] if getattr(autopilot, "pitch", None)
                              else [])
    for pid in pids:
        pid.output_min, pid.output_max = -math.inf, math.inf
    return autopilot


def fly_depth_change(model, speed, actuator, sample_s, depth=None, speed_ap=None,
                     duration=300.0):
    """Level trim at ``speed`` at z = 10 m, then z_ref = 20 m with the speed held."""
    op = trim_level_flight(model, speed, pitch_control=actuator)
    depth = depth or DepthAutopilot.for_operating_point(op, actuator)
    speed_ap = speed_ap or SpeedAutopilot.for_operating_point(op)

    def law(t, x, dt):
        return {**depth.command(20.0, x, dt), **speed_ap.command(speed, x, dt)}

    return simulate_sampled(model, law, duration, start(op, z=10.0), sample_s=sample_s,
                            base=trim_inputs(op))


@pytest.mark.parametrize("speed, actuator, sample_s, max_overshoot, max_settle", [
    (0.7, "elevator", 0.2, 0.15, 60.0),     # measured 0.129 m, 53.0 s
    (0.79, "elevator", 1.0, 0.15, 55.0),    # measured 0.135 m, 48.0 s
    (0.6, "elevator", 0.5, 0.15, 65.0),     # measured 0.110 m, 60.5 s
    (0.7, "mass_shift", 0.5, 0.10, 55.0),   # measured 0.063 m, 49.5 s
])
def test_depth_change_10_to_20_m(hug_long, speed, actuator, sample_s, max_overshoot,
                                 max_settle):
    """ACCEPTANCE (issue 6): from level trim at z = 10 m, z_ref = 20 m is reached and held
    within 0.2 m after the transient, with a bounded overshoot, the speed within 5 %."""
    t, xs, us, outcome = fly_depth_change(hug_long, speed, actuator, sample_s)
    names = hug_long.state_names
    z, theta, u = (xs[:, names.index(n)] for n in ("z", "theta", "u"))
    assert outcome.status == "completed"
    assert z.max() - 20.0 <= max_overshoot
    settle = settling_time(t, z, 20.0, 0.2)
    assert settle <= max_settle
    assert np.all(np.abs(z[t >= settle] - 20.0) <= 0.2)  # held for the rest of the 300 s
    assert np.all(np.abs(z[t >= 200.0] - 20.0) <= 0.05)  # measured 0.030-0.038 m
    assert np.all(np.abs(u - speed) <= 0.05 * speed)
    # the dive is flown at about the pitch limit (the inner loop overshoots it slightly)
    assert -23.0 <= np.degrees(theta.min()) <= -18.0
    lo, hi = hug_long.input_limits()[actuator]
    command = us[:, hug_long.input_names.index(actuator)]
    assert np.all((command >= lo) & (command <= hi))


@pytest.mark.parametrize("actuator, max_overshoot_deg, max_settle", [
    ("elevator", 0.1, 32.0),    # measured: no overshoot, 28.6 s
    ("mass_shift", 0.5, 26.0),  # measured 0.27 deg, 22.8 s
])
def test_pitch_step_of_10_deg_nose_down_at_0_7_m_s(hug_long, actuator, max_overshoot_deg,
                                                   max_settle):
    op = trim_level_flight(hug_long, 0.7, pitch_control=actuator)
    pitch = PitchAutopilot.for_operating_point(op, actuator)
    speed = SpeedAutopilot.for_operating_point(op)
    ref = math.radians(-10.0)
    t, xs, us, outcome = simulate_sampled(
        hug_long, lambda t, x, dt: {**pitch.command(ref, x, dt), **speed.command(0.7, x, dt)},
        150.0, op.x, sample_s=0.2, base=trim_inputs(op))
    theta = np.degrees(xs[:, hug_long.state_names.index("theta")])
    assert outcome.status == "completed"
    assert -10.0 - theta.min() <= max_overshoot_deg
    assert settling_time(t, theta, -10.0, 0.2) <= max_settle  # within 2 %
    assert abs(theta[-1] + 10.0) < 0.01


def test_depth_by_buoyancy_while_hovering(hug_long):
    """At rest, the buoyancy engine alone moves the vehicle from 10 to 12 m (slowly: 1 N
    makes at most 0.056 m/s of heave)."""
    depth = DepthAutopilot(hug_long, "buoyancy_change")
    x0 = np.zeros(hug_long.n_states)
    x0[hug_long.state_names.index("z")] = 10.0
    t, xs, us, outcome = simulate_sampled(hug_long, lambda t, x, dt: depth.command(12.0, x, dt),
                                      200.0, x0, sample_s=0.5)
    z = xs[:, hug_long.state_names.index("z")]
    assert outcome.status == "completed"
    assert z.max() - 12.0 <= 0.15  # measured 0.111 m
    assert settling_time(t, z, 12.0, 0.2) <= 50.0  # measured 41.5 s
    assert abs(z[-1] - 12.0) < 0.05  # measured 0.031 m at 200 s (the integral's slow tail)
    db = us[:, hug_long.input_names.index("buoyancy_change")]
    assert np.all(np.abs(db) <= 1.0) and db.min() == -1.0  # used the engine to its limit


def test_speed_step_from_0_5_to_0_7_m_s(hug_long):
    """ACCEPTANCE (issue 6): a speed reference step 0.5 -> 0.7 m/s at t = 10 s is held within
    2 % once settled, with the depth held by the elevator."""
    op = trim_level_flight(hug_long, 0.5)
    depth = DepthAutopilot.for_operating_point(op)
    speed = SpeedAutopilot.for_operating_point(op)

    def law(t, x, dt):
        return {**depth.command(10.0, x, dt), **speed.command(0.7 if t >= 10.0 else 0.5, x, dt)}

    t, xs, us, outcome = simulate_sampled(hug_long, law, 150.0, start(op, z=10.0), sample_s=0.2,
                                      base=trim_inputs(op))
    u = xs[:, hug_long.state_names.index("u")]
    z = xs[:, hug_long.state_names.index("z")]
    assert outcome.status == "completed"
    after = t >= 10.0
    settle = settling_time(t[after], u[after], 0.7, 0.02 * 0.7)
    assert settle - 10.0 <= 15.0  # measured 12.0 s after the step
    assert u.max() <= 0.7 * 1.01  # measured overshoot 0.2 %
    assert abs(u[-1] - 0.7) < 1e-3
    assert np.all(np.abs(z - 10.0) < 0.05)
    thrust = us[:, hug_long.input_names.index("thrust")]
    assert np.all((thrust >= 0.0) & (thrust <= 1.0))


def fly_heading(model, psi0_deg, psi_ref_deg, sample_s, duration=60.0):
    op = trim_level_flight(model, 0.7)
    depth = DepthAutopilot.for_operating_point(op)
    speed = SpeedAutopilot.for_operating_point(op)
    heading = HeadingAutopilot.for_operating_point(op)
    ref = math.radians(psi_ref_deg)

    def law(t, x, dt):
        return {**depth.command(10.0, x, dt), **speed.command(0.7, x, dt),
                **heading.command(ref, x, dt)}

    x0 = start(op, z=10.0, psi=math.radians(psi0_deg))
    return simulate_sampled(model, law, duration, x0, sample_s=sample_s, base=trim_inputs(op))


@pytest.mark.parametrize("sample_s, max_settle", [(0.2, 14.0), (1.0, 15.0)])
def test_heading_change_of_30_deg(hug_6dof, sample_s, max_settle):
    """ACCEPTANCE (issue 6): a 30 deg heading change at 0.7 m/s settles within 2 deg
    (measured 11.8 s at 0.2 s, 13.0 s at 1 s), without overshoot, depth held."""
    t, xs, us, outcome = fly_heading(hug_6dof, 0.0, 30.0, sample_s)
    names = hug_6dof.state_names
    psi = np.degrees(xs[:, names.index("psi")])
    assert outcome.status == "completed"
    assert settling_time(t, psi, 30.0, 2.0) <= max_settle
    assert psi.max() <= 30.5  # measured: no overshoot
    assert abs(psi[-1] - 30.0) < 0.1
    assert np.all(np.abs(xs[:, names.index("z")] - 10.0) < 0.05)
    assert np.all(np.abs(np.degrees(xs[:, names.index("phi")])) < 3.0)  # measured 1.1 deg
    rudder = us[:, hug_6dof.input_names.index("rudder")]
    assert rudder.min() < 0.0  # a negative rudder turns the nose to starboard (psi up)
    assert np.all(np.abs(rudder) <= math.radians(20.0) + 1e-12)


def test_heading_turns_the_short_way_across_180_deg(hug_6dof):
    """From +170 deg to -170 deg is a 20 deg turn to starboard through 180, not 340 deg."""
    t, xs, us, outcome = fly_heading(hug_6dof, 170.0, -170.0, 0.5)
    psi = np.degrees(xs[:, hug_6dof.state_names.index("psi")])  # continuous, not wrapped
    assert outcome.status == "completed"
    assert psi.min() >= 170.0 - 0.5 and psi.max() <= 190.5
    error = np.degrees([wrap_angle(math.radians(p + 170.0)) for p in psi])
    assert settling_time(t, error, 0.0, 2.0) <= 12.0  # measured 10.0 s
    assert abs(error[-1]) < 0.1


def test_wrap_angle_and_the_heading_error():
    assert wrap_angle(math.pi) == math.pi and wrap_angle(-math.pi) == math.pi
    assert wrap_angle(3 * math.pi) == pytest.approx(math.pi)
    assert wrap_angle(math.radians(-190.0)) == pytest.approx(math.radians(170.0))
    assert wrap_angle(math.radians(20.0)) == pytest.approx(math.radians(20.0))


def test_heading_derivative_has_no_kick_across_180_deg(hug_6dof):
    """The heading passes +-180 deg between samples (a wrapped measurement): the derivative
    sees the 0.2 deg step, not a 359.8 deg one."""
    ap = HeadingAutopilot(hug_6dof, kp=0.0, kd=1.0, derivative_tau_s=0.0)
    x = np.zeros(hug_6dof.n_states)
    i = hug_6dof.state_names.index("psi")
    x[i] = math.radians(179.9)
    ap.command(math.radians(179.9), x, 0.2)
    x[i] = math.radians(-179.9)
    ap.command(math.radians(-179.9), x, 0.2)
    assert ap.pid.derivative == pytest.approx(math.radians(0.2) / 0.2)


def test_anti_windup_speed_recovers_at_once_after_saturation(hug_long):
    """0.9 m/s is out of reach (thrust saturated at 1 for 100 s), then 0.7 m/s: with
    conditional integration the speed is within 2 % of 0.7 after 4 s; an integrator that
    winds up keeps the thrust at 1 for 116 s more (measured with 0.2 s samples)."""
    op = trim_level_flight(hug_long, 0.7)

    def run(speed):
        depth = DepthAutopilot.for_operating_point(op)
        integral = []

        def law(t, x, dt):
            c = {**depth.command(10.0, x, dt),
                 **speed.command(0.9 if t < 100.0 else 0.7, x, dt)}
            integral.append(speed.pid.integral)
            return c

        t, xs, us, outcome = simulate_sampled(hug_long, law, 300.0, start(op, z=10.0),
                                          sample_s=0.2, base=trim_inputs(op))
        assert outcome.status == "completed"
        after = t >= 100.0
        u = xs[:, hug_long.state_names.index("u")]
        return (settling_time(t[after], u[after], 0.7, 0.014) - 100.0,
                np.abs(np.array(integral)).max())

    recovery, integral = run(SpeedAutopilot.for_operating_point(op))
    naive_recovery, naive_integral = run(naive(SpeedAutopilot.for_operating_point(op)))
    assert recovery <= 8.0  # measured 4.0 s
    assert naive_recovery >= 100.0  # measured 134.8 s
    assert integral < 0.5 and naive_integral > 5.0  # m: measured 0.198 and 11.48


def test_anti_windup_depth_pitch_limit(hug_long):
    """The 10 m depth change flies at the +-20 deg pitch limit for 39 s: with
    conditional integration the overshoot is 0.13 m; an outer integrator that winds up
    overshoots by 1.36 m."""
    op = trim_level_flight(hug_long, 0.7)
    peaks = []
    for depth in (DepthAutopilot.for_operating_point(op),
                  naive(DepthAutopilot.for_operating_point(op))):
        integral = []
        speed = SpeedAutopilot.for_operating_point(op)

        def law(t, x, dt, depth=depth, speed=speed, integral=integral):
            integral.append(depth.pid.integral)
            return {**depth.command(20.0, x, dt), **speed.command(0.7, x, dt)}

        t, xs, us, outcome = simulate_sampled(hug_long, law, 300.0, start(op, z=10.0),
                                          sample_s=0.2, base=trim_inputs(op))
        assert outcome.status == "completed"
        z = xs[:, hug_long.state_names.index("z")]
        peaks.append((z.max() - 20.0, np.abs(integral).max()))
    (overshoot, integral), (naive_overshoot, naive_integral) = peaks
    assert overshoot < 0.15 and naive_overshoot > 1.0  # measured 0.129 m and 1.355 m
    assert integral < 20.0 and naive_integral > 200.0  # m s: measured 14.7 and 270.4


def test_trim_biases_hold_the_operating_point(hug_long):
    """At the trim, each autopilot commands the trim inputs (1 N heavy: elevator -0.2123 deg,
    thrust 0.786), and the pitch reference is the trim pitch."""
    op = trim_level_flight(hug_long, 0.7, buoyancy_change=-1.0)
    depth = DepthAutopilot.for_operating_point(op)
    speed = SpeedAutopilot.for_operating_point(op)
    assert depth.pitch_reference(0.0, op.x, 0.2) == pytest.approx(op.state("theta"), abs=1e-15)
    depth.reset()
    assert depth.command(0.0, op.x, 0.2)["elevator"] == pytest.approx(op.input("elevator"),
                                                                     abs=1e-15)
    # the speed loop holds the surge velocity u (0.69999 m/s here: 0.35 deg angle of attack)
    assert speed.command(op.state("u"), op.x, 0.2)["thrust"] == pytest.approx(
        op.input("thrust"), abs=1e-15)
    assert op.input("elevator") != 0.0


def test_signs_clipping_and_reset(hug_long):
    x = np.zeros(hug_long.n_states)
    for actuator in ("elevator", "mass_shift"):
        ap = PitchAutopilot(hug_long, actuator)
        lo, hi = hug_long.input_limits()[actuator]
        # nose up wanted: a negative elevator, a mass moved aft
        assert ap.command(math.radians(5.0), x, 0.2)[actuator] < 0.0
        ap.reset()
        assert ap.command(math.radians(80.0), x, 0.2)[actuator] == lo  # clipped
        assert ap.command(math.radians(-80.0), x, 0.2)[actuator] == hi
        assert ap.pid.last_measurement == 0.0
        ap.reset()
        assert (ap.pid.integral, ap.pid.derivative, ap.pid.last_measurement) == (0.0, 0.0, None)
    depth = DepthAutopilot(hug_long)
    # deeper wanted: nose down, so a positive elevator once the pitch reference is negative
    assert depth.pitch_reference(30.0, x, 0.2) == pytest.approx(-math.radians(20.0))
    assert depth.pitch.command(depth.pitch_reference(30.0, x, 0.2), x, 0.2)["elevator"] > 0
    depth.command(30.0, x, 0.2)
    depth.reset()
    assert depth.pid.last_measurement is None and depth.pitch.pid.last_measurement is None
    buoyancy = DepthAutopilot(hug_long, "buoyancy_change")
    assert buoyancy.command(30.0, x, 0.2) == {"buoyancy_change": -1.0}  # heavier to go down
    speed = SpeedAutopilot(hug_long, bias=0.5)
    assert speed.command(5.0, x, 0.2) == {"thrust": 1.0}


def test_bad_inputs_name_the_field(hug_long):
    with pytest.raises(ValueError, match="actuator = 'rudder' is not one of mass_shift, "
                                         "elevator"):
        PitchAutopilot(hug_long, "rudder")
    with pytest.raises(ValueError, match="actuator = 'thrust' is not one of elevator"):
        DepthAutopilot(hug_long, "thrust")
    with pytest.raises(ValueError, match="actuator = 'thrust'"):
        DepthAutopilot.for_operating_point(trim_level_flight(hug_long, 0.7), "thrust")
    with pytest.raises(ValueError, match=r"kp = -0.2 must be a finite number >= 0"):
        PitchAutopilot(hug_long, "mass_shift", kp=-0.2)
    with pytest.raises(ValueError, match="kd = -1.0"):
        SpeedAutopilot(hug_long, kd=-1.0)
    with pytest.raises(ValueError, match="ki = nan"):
        DepthAutopilot(hug_long, ki=math.nan)
    with pytest.raises(ValueError, match="derivative_tau_s = -0.1"):
        HeadingAutopilot(GliderModel(hug_long.vehicle, "6dof"), derivative_tau_s=-0.1)
    with pytest.raises(ValueError, match="HeadingAutopilot needs the 6-DOF model.*"
                                         "'longitudinal' model has no heading"):
        HeadingAutopilot(hug_long)
    with pytest.raises(ValueError, match="max_pitch_deg = 95"):
        DepthAutopilot(hug_long, max_pitch_deg=95)
    with pytest.raises(ValueError, match="bias = 0.3 is outside the mass_shift limits"):
        PitchAutopilot(hug_long, "mass_shift", bias=0.3)
    with pytest.raises(ValueError, match="bias = 1.5 is outside the thrust limits"):
        SpeedAutopilot(hug_long, bias=1.5)
    with pytest.raises(ValueError, match="pitch.actuator = 'mass_shift' differs from "
                                         "actuator = 'elevator'"):
        DepthAutopilot(hug_long, "elevator", pitch=PitchAutopilot(hug_long, "mass_shift"))
    with pytest.raises(ValueError, match="pitch must be None"):
        DepthAutopilot(hug_long, "buoyancy_change", pitch=PitchAutopilot(hug_long))
    with pytest.raises(ValueError, match="dt = 0"):
        SpeedAutopilot(hug_long).command(0.7, np.zeros(hug_long.n_states), 0.0)
    rest = OperatingPoint(hug_long, np.zeros(hug_long.n_states), np.zeros(hug_long.n_inputs),
                          np.zeros(0))
    with pytest.raises(ValueError, match=r"speed = 0.0 m/s must be > 0"):
        DepthAutopilot.for_operating_point(rest)
    assert DepthAutopilot.for_operating_point(rest, "buoyancy_change").bias == 0.0
    slocum = GliderModel(load_vehicle("graver2005-slocum"), "longitudinal")
    with pytest.raises(ValueError, match=r"no thruster \(thruster.max_thrust_N = 0"):
        SpeedAutopilot(slocum)
