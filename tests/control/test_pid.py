"""PID with explicit state and the sampled (zero-order-hold) closed loop."""

import math

import numpy as np
import pytest

from hugsim import Inputs, simulate
from hugsim.control import PID, simulate_sampled


def test_proportional_integral_and_filtered_derivative_by_hand():
    pid = PID(kp=2.0, ki=0.5, kd=1.0, derivative_tau_s=0.0, bias=0.1)
    assert pid.update(1.0, 0.0, 0.1) == pytest.approx(0.1 + 2.0 + 0.5 * 0.1)  # no derivative yet
    # measurement rises by 0.2 in 0.1 s: derivative 2.0, subtracted with kd = 1
    out = pid.update(1.0, 0.2, 0.1)
    assert out == pytest.approx(0.1 + 2.0 * 0.8 + 0.5 * (0.1 + 0.08) - 2.0)
    filtered = PID(kp=0.0, kd=1.0, derivative_tau_s=0.3)
    filtered.update(0.0, 0.0, 0.1)
    filtered.update(0.0, 0.2, 0.1)  # first-order filter: a = dt / (tau + dt) = 0.25
    assert filtered.derivative == pytest.approx(0.25 * 2.0)


def test_anti_windup_stops_integrating_in_saturation():
    pid = PID(kp=1.0, ki=1.0, output_min=-1.0, output_max=1.0)
    for _ in range(100):
        assert pid.update(10.0, 0.0, 0.1) == 1.0  # saturated high
    assert pid.integral == pytest.approx(0.0)  # nothing wound up
    # once the error reverses, the output leaves the limit at once
    assert pid.update(-0.5, 0.0, 0.1) < 1.0
    pid.reset()
    assert (pid.integral, pid.derivative, pid.last_measurement) == (0.0, 0.0, None)


def test_bad_settings_are_refused():
    with pytest.raises(ValueError, match="output_min"):
        PID(kp=1.0, output_min=1.0, output_max=0.0)
    with pytest.raises(ValueError, match="dt"):
        PID(kp=1.0).update(0.0, 0.0, 0.0)


def test_sampled_loop_with_a_constant_law_is_the_open_loop_run(hug_long):
    """The zero-order hold of a constant command is the open-loop run, sample by sample."""
    t, xs, us, outcome = simulate_sampled(hug_long, lambda t, x, dt: {"thrust": 0.6}, 50.0,
                                      sample_s=0.5)
    ref = simulate(hug_long, Inputs(thrust=0.6), 50.0, dt_s=0.5, rtol=1e-9, atol=1e-12)
    assert outcome.status == "completed" and t.size == ref.t.size
    np.testing.assert_allclose(xs, ref.states, atol=2e-6)


@pytest.mark.parametrize("backend", ["compiled", "scipy"])
def test_pitch_autopilot_step_of_10_deg(hug, hug_long, backend):
    """hug-consistent at rest, moving-mass pitch autopilot, 10 deg step: at most 10 %
    overshoot, settles within 2 % (values in docs/control.md); on either path."""
    setpoint = math.radians(10.0)
    # feedforward: the static pitch of a shift, tan(theta) = -(m_mm / m) shift / z_G
    bias = -math.tan(setpoint) * hug.rigid_body.cg_m[2] * hug.rigid_body.mass_kg \
        / hug.moving_mass.mass_kg
    pid = PID(kp=-0.2, ki=-0.003, kd=-2.0, output_min=hug.moving_mass.stroke_min_m,
              output_max=hug.moving_mass.stroke_max_m, derivative_tau_s=0.2, bias=bias)
    i = hug_long.state_names.index("theta")
    t, xs, us, outcome = simulate_sampled(
        hug_long, lambda t, x, dt: {"mass_shift": pid.update(setpoint, x[i], dt)}, 200.0,
        sample_s=0.2, backend=backend)
    theta = np.degrees(xs[:, i])
    assert outcome.status == "completed"
    assert (theta.max() - 10.0) / 10.0 <= 0.10
    outside = np.flatnonzero(np.abs(theta - 10.0) > 0.2)
    assert outside.size and t[outside[-1] + 1] < 150.0  # settled within 2 % for the rest
    shift = us[:, hug_long.input_names.index("mass_shift")]
    assert np.all(shift <= hug.moving_mass.stroke_max_m + 1e-12)
    assert np.all(shift >= hug.moving_mass.stroke_min_m - 1e-12)


def test_both_paths_fly_the_same_sampled_loop(hug_long):
    """The same PID loop on the compiled path and on scipy's RK45 (the same method and
    tolerances, independent code) gives the same closed-loop trajectory."""
    i = hug_long.state_names.index("theta")
    runs = []
    for backend in ("compiled", "scipy"):
        pid = PID(kp=-0.2, ki=-0.003, kd=-2.0, output_min=-0.15, output_max=0.15,
                  derivative_tau_s=0.2)
        runs.append(simulate_sampled(
            hug_long, lambda t, x, dt, pid=pid: {"mass_shift": pid.update(0.1, x[i], dt)},
            60.0, sample_s=0.5, rtol=1e-9, atol=1e-12, backend=backend))
    (t1, x1, u1, m1), (t2, x2, u2, m2) = runs
    assert m1.status == m2.status == "completed"
    np.testing.assert_allclose(x1, x2, atol=1e-7)
    np.testing.assert_allclose(u1, u2, atol=1e-7)
    with pytest.raises(ValueError, match="backend = 'fortran'"):
        simulate_sampled(hug_long, lambda t, x, dt: {}, 1.0, backend="fortran")


def test_sampled_loop_reports_divergence_and_limits(printed, hug_long):
    from hugsim import GliderModel, InputLimitError
    model = GliderModel(printed, "longitudinal")
    t, xs, us, outcome = simulate_sampled(model, lambda t, x, dt: {"thrust": 1.0}, 60.0,
                                      sample_s=0.5)
    assert outcome.status == "diverged" and t[-1] < 60.0 and np.all(np.isfinite(xs))
    with pytest.raises(InputLimitError, match="elevator"):
        simulate_sampled(hug_long, lambda t, x, dt: {"elevator": 1.0}, 5.0, sample_s=0.5)
