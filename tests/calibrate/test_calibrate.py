"""Calibration: recovery of known parameters, the metrics, bounds, errors, the preset.

The acceptance tests generate "measurements" with hugsim itself (a vehicle with known
true parameters, written to a file and run through ``run_scenario``), add seeded Gaussian
noise of known sigma and fit from the nominal hug-consistent values: the fit must land
within 3 reported standard errors of the truth, with chi^2 per residual near 1. The
metrics are checked against closed forms (level thrust run from rest with neutral
buoyancy: m' du/dt = T - |X_uu| u^2, so u = V tanh(t / tau), V = sqrt(T / |X_uu|),
tau = m' / sqrt(T |X_uu|), m' = m - X_udot) and against numpy on the result arrays.
Scenarios are short (100-300 s, dt 0.25-1 s) so that each fit takes well under a second.
"""

from __future__ import annotations

import dataclasses
import datetime
import math
import tomllib
from importlib import resources

import numpy as np
import pytest
from scipy.signal import argrelextrema

from hugsim import __version__
from hugsim.calibrate import (
    METRICS,
    CalibrationError,
    FreeParameter,
    Target,
    calibrate,
    calibrate_from_config,
    load_config,
)
from hugsim.ensemble import vary_vehicle
from hugsim.params import load_vehicle
from hugsim.params.write import vehicle_to_toml
from hugsim.scenario import run_scenario, scenario_from_dict

THRUST_PATH, XUU_PATH, ZG_PATH = "thruster.max_thrust_N", "damping.X_uu", "rigid_body.cg_m[2]"
SURGE_TRUTH = {XUU_PATH: -10.0, THRUST_PATH: 6.2}
ZG_TRUTH = {ZG_PATH: 0.02}
SURGE_SIGMA = {"u": 0.005, "w": 0.002, "theta": 0.005}
GLIDE_SIGMA = {"u": 0.002, "w": 0.002, "theta": 0.005}

# sinking 1 N with full thrust, from rest: the surge transient (tau ~ 10 s) and the
# steady speed, so that both the ratio and the product of T and |X_uu| are seen
THRUST_TOML = """
[scenario]
name = "cal-thrust"
vehicle = "hug-consistent"
duration_s = 150.0
[inputs]
buoyancy_change_N = -1.0
thrust = 1.0
[solver]
rtol = 1e-10
atol = 1e-12
[output]
dt_s = 1.0
"""
# a dive and a climb of 100 s each on the moving mass: the pitch is set by z_G
GLIDE_TOML = """
[scenario]
name = "cal-glide"
vehicle = "hug-consistent"
duration_s = 200.0
[inputs]
mass_shift_m = { times_s = [0.0, 100.0], values = [0.15, -0.15] }
buoyancy_change_N = { times_s = [0.0, 100.0], values = [-1.0, 1.0] }
thrust = 0.0
[solver]
rtol = 1e-10
atol = 1e-12
[output]
dt_s = 1.0
"""
# neutral buoyancy, full thrust, from rest: level flight, u = V tanh(t / tau)
LEVEL_TOML = """
[scenario]
name = "cal-level"
vehicle = "hug-consistent"
duration_s = 300.0
[inputs]
thrust = 1.0
[solver]
rtol = 1e-10
atol = 1e-12
[output]
dt_s = 0.5
"""
# one dive leg on the moving mass: the pitch oscillates (period ~16 s) about ~-37 deg
DIVE_TOML = """
[scenario]
name = "cal-dive"
vehicle = "hug-consistent"
duration_s = 200.0
[inputs]
mass_shift_m = 0.15
buoyancy_change_N = -1.0
[solver]
rtol = 1e-10
atol = 1e-12
[output]
dt_s = 0.25
"""


def scenario(text: str, **changes):
    data = tomllib.loads(text)
    for key, value in changes.items():
        section, name = key.split("__")
        data.setdefault(section, {})[name] = value
    return scenario_from_dict(data)


def run_with(vehicle, scen, tmp_path):
    """Run a scenario on a vehicle object through a vehicle file and run_scenario."""
    path = tmp_path / f"{vehicle.name}-{abs(hash(repr(vehicle.to_dict())))}.toml"
    path.write_text(vehicle_to_toml(vehicle))
    result = run_scenario(scen, vehicle=path)
    assert result.status == "completed"
    return result


def noisy_series(result, sigma: dict, seed: int) -> dict:
    rng = np.random.default_rng(seed)
    return {"t": result.t.copy(),
            "states": {n: (result.state(n) + rng.normal(0.0, s, result.t.size), s)
                       for n, s in sigma.items()}}


def write_csv(path, series: dict) -> None:
    names = list(series["states"])
    columns = [series["t"]] + [series["states"][n][0] for n in names]
    np.savetxt(path, np.column_stack(columns), delimiter=",", header=",".join(["t"] + names),
               comments="", fmt="%.17g")


def z_scores(result, truth: dict) -> np.ndarray:
    true = np.array([truth[n] for n in result.names])
    return (result.values - true) / result.standard_errors


@pytest.fixture(scope="module")
def thrust():
    return scenario(THRUST_TOML)


@pytest.fixture(scope="module")
def glide():
    return scenario(GLIDE_TOML)


@pytest.fixture(scope="module")
def level():
    return scenario(LEVEL_TOML)


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    return tmp_path_factory.mktemp("calibrate")


@pytest.fixture(scope="module")
def surge_truth_run(hug, thrust, files):
    return run_with(dataclasses.replace(vary_vehicle(hug, SURGE_TRUTH), name="truth"),
                    thrust, files)


@pytest.fixture(scope="module")
def glide_truth_run(hug, glide, files):
    return run_with(dataclasses.replace(vary_vehicle(hug, ZG_TRUTH), name="truth"),
                    glide, files)


@pytest.fixture(scope="module")
def level_run(level):
    result = run_scenario(level)
    assert result.status == "completed"
    return result


@pytest.fixture(scope="module")
def dive_run():
    result = run_scenario(scenario(DIVE_TOML))
    assert result.status == "completed"
    return result


SURGE_FREE = [FreeParameter(XUU_PATH, -20.0, -5.0), FreeParameter(THRUST_PATH, 3.0, 10.0)]
ZG_FREE = [FreeParameter(ZG_PATH, 0.005, 0.05)]


# ---------------------------------------------------------------------------------------
# acceptance: recovering known parameters from noisy hugsim trajectories
# ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_recovers_surge_parameters_from_noisy_csv(hug, surge_truth_run, tmp_path, seed):
    """X_uu = -10 and T_max = 6.2 from noisy u, w, theta of a thrust run, through a CSV
    and a calibration file, starting from hug-consistent's -8.9 and 5.555."""
    series = noisy_series(surge_truth_run, SURGE_SIGMA, seed)
    write_csv(tmp_path / "data.csv", series)
    (tmp_path / "thrust.toml").write_text(THRUST_TOML)
    (tmp_path / "cal.toml").write_text(f"""
[calibration]
name = "recovered"
vehicle = "hug-consistent"
[free."{XUU_PATH}"]
lower = -20.0
upper = -5.0
[free."{THRUST_PATH}"]
lower = 3.0
upper = 10.0
[[target]]
scenario = "thrust.toml"
series = "data.csv"
states = ["u", "w", "theta"]
sigma = {{ u = {SURGE_SIGMA['u']}, w = {SURGE_SIGMA['w']}, theta = {SURGE_SIGMA['theta']} }}
""")
    res = calibrate_from_config(tmp_path / "cal.toml")
    assert res.success
    assert res.names == [XUU_PATH, THRUST_PATH]
    np.testing.assert_array_equal(res.initial, [hug.damping.coefficients["X_uu"],
                                                hug.thruster.max_thrust_N])
    n = 3 * surge_truth_run.t.size
    assert res.residuals.size == n
    assert np.all(np.abs(z_scores(res, SURGE_TRUTH)) < 3), (res.values, res.standard_errors)
    assert np.all(res.standard_errors < 0.05 * np.abs([-10.0, 6.2]))
    assert 0.7 < res.cost / n < 1.3
    assert res.active_bounds == []


def test_surge_z_scores_over_seeds(hug, thrust, surge_truth_run):
    """Over 20 noise seeds the standard errors are honest: the z-scores of the fitted
    values have mean ~0 and RMS ~1 (3-sigma ranges for 20 draws), chi^2/N ~1."""
    z, chi = [], []
    for seed in range(100, 120):
        target = Target(thrust, series=noisy_series(surge_truth_run, SURGE_SIGMA, seed))
        res = calibrate(hug, SURGE_FREE, [target])
        assert res.success
        z.append(z_scores(res, SURGE_TRUTH))
        chi.append(res.cost / res.residuals.size)
    z = np.array(z)
    assert np.all(np.abs(z.mean(axis=0)) < 3 / math.sqrt(len(z)))
    rms = np.sqrt(np.mean(z**2, axis=0))
    assert np.all((rms > 0.5) & (rms < 1.5)), rms
    # chi^2 over N residuals has mean (N - 2) / N and standard deviation sqrt(2 / N)
    n = 3 * surge_truth_run.t.size
    assert abs(np.mean(chi) - (n - 2) / n) < 3 * math.sqrt(2 / n) / math.sqrt(len(chi))


def test_noise_free_series_recovers_truth_exactly(hug, thrust, surge_truth_run, tmp_path):
    """Without noise the fit lands on the truth (to the solver tolerance), with chi^2 ~0;
    the series read from hugsim's own CSV ("time [s]", "u [m/s]" columns)."""
    surge_truth_run.to_csv(tmp_path / "truth.csv")
    (tmp_path / "thrust.toml").write_text(THRUST_TOML)
    (tmp_path / "cal.toml").write_text(f"""
[free."{XUU_PATH}"]
lower = -20.0
upper = -5.0
[free."{THRUST_PATH}"]
lower = 3.0
upper = 10.0
[[target]]
scenario = "thrust.toml"
series = "truth.csv"
states = ["u", "theta"]
sigma = 0.005
""")
    res = calibrate_from_config(tmp_path / "cal.toml")
    np.testing.assert_allclose(res.values, [-10.0, 6.2], rtol=1e-5)
    assert res.cost < 1e-4


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_recovers_zg_from_noisy_glide(hug, glide, glide_truth_run, seed):
    """z_G = 0.02 m from a dive-climb glide, starting from hug-consistent's 0.0113 m."""
    target = Target(glide, series=noisy_series(glide_truth_run, GLIDE_SIGMA, seed))
    res = calibrate(hug, ZG_FREE, [target])
    assert res.success
    assert res.initial[0] == pytest.approx(0.0113)
    assert abs(z_scores(res, ZG_TRUTH)[0]) < 3, (res.values, res.standard_errors)
    assert res.standard_errors[0] < 0.05 * 0.02
    assert 0.7 < res.cost / res.residuals.size < 1.3


def test_recovers_three_parameters_from_two_scenarios(hug, thrust, glide, surge_truth_run,
                                                      tmp_path):
    """X_uu, T_max and z_G together from a thrust run and a glide of the same true
    vehicle: two series targets on two scenarios, one run per scenario and evaluation."""
    truth = {**SURGE_TRUTH, **ZG_TRUTH}
    vehicle = dataclasses.replace(vary_vehicle(hug, truth), name="truth3")
    surge = run_with(vehicle, thrust, tmp_path)
    glide_run = run_with(vehicle, glide, tmp_path)
    targets = [Target(thrust, series=noisy_series(surge, SURGE_SIGMA, 7)),
               Target(glide, series=noisy_series(glide_run, GLIDE_SIGMA, 8))]
    res = calibrate(hug, SURGE_FREE + ZG_FREE, targets)
    assert res.success
    assert np.all(np.abs(z_scores(res, truth)) < 3), (res.values, res.standard_errors)
    n = 3 * (surge.t.size + glide_run.t.size)
    assert 0.7 < res.cost / n < 1.3
    corr = res.correlation()
    np.testing.assert_allclose(np.diag(corr), 1.0)
    np.testing.assert_allclose(corr, corr.T)
    # only the ratio and product of T and |X_uu| are seen: strongly anticorrelated fits
    assert corr[0, 1] < -0.5


# ---------------------------------------------------------------------------------------
# metric targets and the metrics themselves
# ---------------------------------------------------------------------------------------


def test_max_surge_speed_target_gives_analytic_thrust(hug, level):
    """Steady level flight: T = |X_uu| V^2. The 300 s run is ~30 time constants long, so
    its maximum is V to ~1e-20; the z_G pitch coupling of the start-up transient decays."""
    v_target = 0.75
    res = calibrate(hug, [FreeParameter(THRUST_PATH, 3.0, 10.0, reason="test")],
                    [Target(level, "max_surge_speed", v_target, 0.001)])
    assert res.success
    expected = abs(hug.damping.coefficients["X_uu"]) * v_target**2
    assert res.values[0] == pytest.approx(expected, rel=1e-4)
    assert res.active_bounds == []
    assert "AT BOUND" not in res.report()
    # d V / d T = 1 / (2 sqrt(T |X_uu|)): the standard error of T is sigma / (dV/dT)
    se = 0.001 * 2 * math.sqrt(expected * abs(hug.damping.coefficients["X_uu"]))
    assert res.standard_errors[0] == pytest.approx(se, rel=0.02)


def test_differential_evolution_finds_the_same_thrust(hug, level):
    target = Target(level, "max_surge_speed", 0.75, 0.001)
    free = [FreeParameter(THRUST_PATH, 3.0, 10.0)]
    de = calibrate(hug, free, [target], method="differential_evolution", seed=3)
    assert de.method == "differential_evolution"
    assert de.values[0] == pytest.approx(8.9 * 0.75**2, rel=1e-4)


def test_evaluations_that_cannot_run_are_penalised_and_recorded(hug, level):
    """Bounds that reach into invalid vehicles (a negative thrust): the global search
    tries them, each is recorded with its reason and steers the fit away, and the fit
    still finds the thrust of the analytic test above."""
    free = [FreeParameter(THRUST_PATH, -5.0, 10.0, initial=3.0)]
    res = calibrate(hug, free, [Target(level, "max_surge_speed", 0.75, 0.001)],
                    method="differential_evolution", seed=3)
    assert res.values[0] == pytest.approx(8.9 * 0.75**2, rel=1e-4)
    assert res.failures and all("max_thrust_N" in f for f in res.failures)
    assert f"{len(res.failures)} evaluation(s) could not be run" in res.report()


def _level_constants(hug):
    m = hug.rigid_body.mass_kg - hug.added_mass.derivatives["X_udot"]
    thrust, xuu = hug.thruster.max_thrust_N, abs(hug.damping.coefficients["X_uu"])
    return math.sqrt(thrust / xuu), m / math.sqrt(thrust * xuu)


def test_level_run_follows_tanh(hug, level_run):
    """The closed form the metric checks rely on (the z_G coupling is ~3e-5 m/s)."""
    speed, tau = _level_constants(hug)
    np.testing.assert_allclose(level_run.state("u"), speed * np.tanh(level_run.t / tau),
                               atol=1e-4)


def test_max_surge_speed_metric(level_run):
    assert METRICS["max_surge_speed"][0](level_run, {}) == np.max(level_run.state("u"))


@pytest.mark.parametrize("time_s", [7.3, 20.0, 41.75])
def test_surge_speed_at_metric(hug, level_run, time_s):
    speed, tau = _level_constants(hug)
    value = METRICS["surge_speed_at"][0](level_run, {"time_s": time_s})
    assert value == pytest.approx(speed * math.tanh(time_s / tau), abs=2e-4)
    k = int(time_s // 0.5)  # linear interpolation between the neighbouring samples
    t0, t1 = level_run.t[k], level_run.t[k + 1]
    u0, u1 = level_run.state("u")[k], level_run.state("u")[k + 1]
    assert value == pytest.approx(u0 + (u1 - u0) * (time_s - t0) / (t1 - t0), rel=1e-12)


@pytest.mark.parametrize("speed_ms", [0.2, 0.5, 0.7])
def test_time_to_speed_metric(hug, level_run, speed_ms):
    speed, tau = _level_constants(hug)
    value = METRICS["time_to_speed"][0](level_run, {"speed_ms": speed_ms})
    assert value == pytest.approx(tau * math.atanh(speed_ms / speed), abs=0.02)
    u, t = level_run.state("u"), level_run.t
    rising = np.flatnonzero(np.diff(u) <= 0)
    end = rising[0] if rising.size else u.size  # u rises monotonically up to here
    assert u[end - 1] > speed_ms
    assert value == pytest.approx(np.interp(speed_ms, u[:end], t[:end]), rel=1e-12)


def test_time_to_speed_edges(level_run):
    fn = METRICS["time_to_speed"][0]
    assert fn(level_run, {"speed_ms": 0.0}) == 0.0  # at rest at t = 0 already
    # never reached: a far-away value so that a fit moves toward reaching it
    assert fn(level_run, {"speed_ms": 2.0}) == pytest.approx(10 * level_run.t[-1])


def test_state_at_metric(level_run):
    fn = METRICS["state_at"][0]
    theta, z = level_run.state("theta"), level_run.state("z")
    assert fn(level_run, {"state": "theta", "time_s": 12.0}) == theta[24]
    assert fn(level_run, {"state": "z", "time_s": 12.25}) == pytest.approx(
        0.5 * (z[24] + z[25]), rel=1e-12)
    # a state the longitudinal model does not have is zero
    assert fn(level_run, {"state": "psi", "time_s": 12.0}) == 0.0
    with pytest.raises(CalibrationError, match="unknown state 'pitch'"):
        fn(level_run, {"state": "pitch", "time_s": 12.0})


def test_mean_state_metric(level_run):
    fn = METRICS["mean_state"][0]
    w = level_run.state("w")
    # [100, 150] s at dt 0.5 s: the 101 samples 200..300 inclusive
    assert fn(level_run, {"state": "w", "window_s": [100.0, 150.0]}) == pytest.approx(
        w[200:301].mean(), rel=1e-12)
    assert fn(level_run, {"state": "u", "window_s": [0.0, 300.0]}) == pytest.approx(
        level_run.state("u").mean(), rel=1e-12)
    with pytest.raises(CalibrationError, match="no output sample"):
        fn(level_run, {"state": "w", "window_s": [100.1, 100.4]})


def _with_state(result, name, values):
    states = result.states.copy()
    states[:, result.state_names.index(name)] = values
    return dataclasses.replace(result, states=states)


@pytest.mark.parametrize(("name", "mean"), [("w", 0.05), ("q", 0.0), ("theta", 0.0)])
def test_oscillation_period_of_a_sinusoid(level_run, name, mean):
    """A state replaced by mean + a sin(2 pi t / 37 s): the period is 37 s."""
    period = 37.0
    fake = _with_state(level_run, name,
                       mean + 0.01 * np.sin(2 * np.pi * level_run.t / period + 0.3))
    value = METRICS["oscillation_period"][0](fake, {"state": name, "window_s": [50, 280]})
    assert value == pytest.approx(period, rel=1e-3)


def test_oscillation_period_without_oscillation(level_run):
    fake = _with_state(level_run, "w", np.full(level_run.t.size, 0.01))
    assert METRICS["oscillation_period"][0](fake, {"state": "w", "window_s": [50, 250]}) \
        == pytest.approx(10 * 200)


def _peak_spacing(t, x):
    """Mean spacing of the local maxima, each refined by a parabola through 3 samples."""
    k = argrelextrema(x, np.greater)[0]
    y0, y1, y2 = x[k - 1], x[k], x[k + 1]
    peaks = t[k] + 0.5 * (y0 - y2) / (y0 - 2 * y1 + y2) * (t[1] - t[0])
    return float(np.mean(np.diff(peaks)))


def test_oscillation_period_of_pitch_rate_in_a_dive(dive_run):
    """The damped pitch oscillation after a moving-mass step: the zero-crossing period of
    q agrees with the spacing of its peaks (a different estimator) to 2 %."""
    window = (40.0, 200.0)
    mask = (dive_run.t >= window[0]) & (dive_run.t <= window[1])
    expected = _peak_spacing(dive_run.t[mask], dive_run.state("q")[mask])
    assert 10 < expected < 25
    value = METRICS["oscillation_period"][0](dive_run, {"state": "q", "window_s": window})
    assert value == pytest.approx(expected, rel=0.02)


def test_oscillation_period_of_pitch_in_a_dive(dive_run):
    window = (40.0, 200.0)
    mask = (dive_run.t >= window[0]) & (dive_run.t <= window[1])
    assert np.all(dive_run.state("theta")[mask] < math.radians(-30))
    expected = _peak_spacing(dive_run.t[mask], dive_run.state("theta")[mask])
    value = METRICS["oscillation_period"][0](dive_run, {"state": "theta", "window_s": window})
    assert value == pytest.approx(expected, rel=0.02)


def test_target_residual_and_label(level, level_run):
    target = Target(level, "surge_speed_at", 0.5, 0.01, {"time_s": 20.0})
    assert target.label == "cal-level: surge_speed_at (time_s=20.0)"
    u20 = level_run.state("u")[40]
    np.testing.assert_allclose(target.residuals(level_run), [(u20 - 0.5) / 0.01], rtol=1e-12)


def test_targets_on_one_scenario_share_its_run(hug, level):
    """Targets on the same scenario object cost one run per residual evaluation; on two
    equal but distinct scenario objects, two (the fit path is the same, so exactly 2x)."""
    free = [FreeParameter(THRUST_PATH, 3.0, 10.0)]
    twin = scenario(LEVEL_TOML)

    def targets(second):
        return [Target(level, "max_surge_speed", 0.75, 0.001),
                Target(second, "surge_speed_at", 0.75, 0.001, {"time_s": 290.0})]

    shared, separate = calibrate(hug, free, targets(level)), calibrate(hug, free, targets(twin))
    assert shared.residuals.size == 2
    np.testing.assert_array_equal(shared.values, separate.values)
    assert shared.values[0] == pytest.approx(8.9 * 0.75**2, rel=1e-4)
    assert separate.n_runs == 2 * shared.n_runs


# ---------------------------------------------------------------------------------------
# active bounds
# ---------------------------------------------------------------------------------------


@pytest.mark.parametrize(("v_target", "bounds", "bound"), [
    (0.79, (3.0, 5.0), 5.0),   # needs 8.9 * 0.79^2 = 5.55 N > 5 N
    (0.50, (3.0, 10.0), 3.0),  # needs 8.9 * 0.5^2 = 2.2 N < 3 N
])
def test_target_beyond_bound_ends_at_bound(hug, level, v_target, bounds, bound):
    res = calibrate(hug, [FreeParameter(THRUST_PATH, *bounds, initial=4.0)],
                    [Target(level, "max_surge_speed", v_target, 0.001)])
    assert res.values[0] == pytest.approx(bound, abs=1e-6 * (bounds[1] - bounds[0]))
    assert res.active_bounds == [THRUST_PATH]
    line = next(x for x in res.report().splitlines() if x.strip().startswith(THRUST_PATH))
    assert line.endswith("AT BOUND")


def test_only_the_bounded_parameter_is_listed(hug, level, glide):
    """T_max capped at 5 N (needs 5.55 N); z_G free to meet a glide pitch."""
    free = [FreeParameter(THRUST_PATH, 3.0, 5.0, initial=4.0), FreeParameter(ZG_PATH, 0.005, 0.05)]
    targets = [Target(level, "max_surge_speed", 0.79, 0.001),
               Target(glide, "mean_state", math.radians(-25.0), math.radians(0.2),
                      {"state": "theta", "window_s": [60.0, 100.0]})]
    res = calibrate(hug, free, targets)
    assert res.active_bounds == [THRUST_PATH]
    assert 0.005 < res.values[1] < 0.05
    report = res.report()
    assert report.count("AT BOUND") == 1
    assert "thruster.max_thrust_N~rigid_body.cg_m[2]" in report  # the correlation line


# ---------------------------------------------------------------------------------------
# clear errors
# ---------------------------------------------------------------------------------------


def _speed_target(scen, **kw):
    return Target(scen, kw.pop("metric", "max_surge_speed"), 0.75, kw.pop("sigma", 0.01),
                  kw.pop("options", {}))


@pytest.mark.parametrize(("path", "word"), [("damping.X_foo", "X_foo"),
                                            ("rigid_body.nope", "nope"),
                                            ("hull.mass_kg", "unknown section"),
                                            ("rigid_body.cg_m", "vector"),
                                            ("lift_drag.K_D0", "no effect")])
def test_unknown_free_parameter(hug, level, path, word):
    with pytest.raises(ValueError, match=word):
        calibrate(hug, [FreeParameter(path, 0.0, 1.0)], [_speed_target(level)])


@pytest.mark.parametrize("bounds", [(10.0, 3.0), (5.0, 5.0), (3.0, math.inf),
                                    (math.nan, 10.0)])
def test_bad_bounds(hug, level, bounds):
    with pytest.raises(CalibrationError, match=r"thruster.max_thrust_N: bounds .*lower < upper"):
        calibrate(hug, [FreeParameter(THRUST_PATH, *bounds)], [_speed_target(level)])


def test_initial_outside_bounds(hug, level):
    with pytest.raises(CalibrationError, match="initial value 12.0 is outside"):
        calibrate(hug, [FreeParameter(THRUST_PATH, 3.0, 10.0, initial=12.0)],
                  [_speed_target(level)])
    # no initial: the nominal 5.555 N is the start, outside [6, 10]
    with pytest.raises(CalibrationError, match="initial value 5.555 is outside"):
        calibrate(hug, [FreeParameter(THRUST_PATH, 6.0, 10.0)], [_speed_target(level)])


def test_unset_nominal_needs_initial():
    slocum = load_vehicle("graver2005-slocum")
    scen = scenario(LEVEL_TOML, scenario__vehicle="graver2005-slocum")
    with pytest.raises(CalibrationError, match="buoyancy_engine.max_change_N"):
        calibrate(slocum, [FreeParameter("buoyancy_engine.max_change_N", 0.5, 2.0)],
                  [_speed_target(scen)])


@pytest.mark.parametrize(("kw", "match"), [
    ({"metric": "max_speed"}, "unknown metric 'max_speed'"),
    ({"metric": "state_at", "options": {"state": "u"}}, "state_at needs time_s"),
    ({"metric": "mean_state", "options": {"state": "u"}}, "mean_state needs window_s"),
    ({"metric": "time_to_speed"}, "time_to_speed needs speed_ms"),
    ({"metric": "state_at", "options": {"state": "altitude", "time_s": 1.0}},
     "unknown state 'altitude'"),
    ({"sigma": 0.0}, "sigma = 0.0 must be > 0"),
    ({"sigma": -0.01}, "sigma = -0.01 must be > 0"),
])
def test_bad_metric_target(hug, level, kw, match):
    with pytest.raises(CalibrationError, match=match):
        calibrate(hug, [FreeParameter(THRUST_PATH, 3.0, 10.0)], [_speed_target(level, **kw)])


def test_unknown_method_and_empty_problems(hug, level):
    free, targets = [FreeParameter(THRUST_PATH, 3.0, 10.0)], [_speed_target(level)]
    with pytest.raises(CalibrationError, match="method = 'nelder-mead' is not one of"):
        calibrate(hug, free, targets, method="nelder-mead")
    with pytest.raises(CalibrationError, match="no free parameters"):
        calibrate(hug, [], targets)
    with pytest.raises(CalibrationError, match="no targets"):
        calibrate(hug, free, [])


def _config(tmp_path, text, csv_states=("u",)):
    (tmp_path / "level.toml").write_text(LEVEL_TOML)
    t = np.arange(0.0, 50.0, 1.0)
    write_csv(tmp_path / "data.csv",
              {"t": t, "states": {n: (np.zeros_like(t), 1.0) for n in csv_states}})
    path = tmp_path / "cal.toml"
    path.write_text(text)
    return path


FREE_TOML = f'[free."{THRUST_PATH}"]\nlower = 3.0\nupper = 10.0\n'
METRIC_TOML = ('[[target]]\nscenario = "level.toml"\nmetric = "max_surge_speed"\n'
               'value = 0.75\nsigma = 0.01\n')


def test_metric_target_with_unknown_state_in_config(tmp_path):
    path = _config(tmp_path, FREE_TOML + '[[target]]\nscenario = "level.toml"\n'
                   'metric = "mean_state"\nstate = "depth"\nwindow_s = [0.0, 10.0]\n'
                   'value = 1.0\nsigma = 0.1\n')
    with pytest.raises(CalibrationError, match="unknown state 'depth'"):
        calibrate_from_config(path)


@pytest.mark.parametrize(("text", "match"), [
    (FREE_TOML + '[[target]]\nscenario = "level.toml"\nseries = "data.csv"\n'
     'states = ["u", "speed"]\nsigma = 0.01\n', "unknown state 'speed'"),
    (FREE_TOML + '[[target]]\nscenario = "level.toml"\nseries = "data.csv"\n'
     'states = ["u", "w"]\nsigma = 0.01\n', "no column for state 'w'"),
    (FREE_TOML + '[[target]]\nscenario = "level.toml"\nseries = "data.csv"\n'
     'states = ["u"]\n', "needs states"),
    (FREE_TOML + METRIC_TOML + "[fre]\nx = 1\n", r"unknown section \[fre\]"),
    ('[calibration]\nsolver = "trf"\n' + FREE_TOML + METRIC_TOML,
     "unknown field calibration.solver"),
    ('[free."thruster.max_thrust_N"]\nlowr = 3.0\nupper = 10.0\n' + METRIC_TOML,
     "needs lower and upper"),
    (FREE_TOML + '[[target]]\nmetric = "max_surge_speed"\nvalue = 0.75\nsigma = 0.01\n',
     "needs scenario"),
    (FREE_TOML + '[[target]]\nscenario = "level.toml"\nmetric = "max_surge_speed"\n'
     'value = 0.75\n', "needs metric, value"),
    (FREE_TOML + "[[target\n", "not valid TOML"),
    # wrong types name the field instead of raising deep inside the fit
    (f'[free]\n"{THRUST_PATH}" = 5.0\n' + METRIC_TOML, "must be a table"),
    (f'[free."{THRUST_PATH}"]\nlower = "3"\nupper = 10.0\n' + METRIC_TOML,
     "lower = '3' must be a finite number"),
    (FREE_TOML + METRIC_TOML.replace("[[target]]", "[target]"), r"must be \[\[target\]\]"),
    (FREE_TOML + METRIC_TOML.replace("0.01", '"0.01"'), "sigma = '0.01' must be a finite"),
    (FREE_TOML + METRIC_TOML.replace("0.01", "0.0"), "sigma"),
    ("[calibration]\nmax_nfev = -3\n" + FREE_TOML + METRIC_TOML, "max_nfev = -3 must be > 0"),
    (FREE_TOML + '[[target]]\nscenario = "level.toml"\nmetric = "mean_state"\nstate = "u"\n'
     'window_s = [0.0]\nvalue = 1.0\nsigma = 0.1\n', r"window_s = \[0.0\] must be \[start, end\]"),
])
def test_bad_config(tmp_path, text, match):
    with pytest.raises(CalibrationError, match=match):
        load_config(_config(tmp_path, text))


def test_cli_reports_a_scalar_free_entry_as_bad_input(tmp_path, cli):
    """The reliability issue's example: a scalar in [free] ended in a traceback (exit 3)."""
    path = _config(tmp_path, f'[free]\n"{THRUST_PATH}" = 5.0\n' + METRIC_TOML)
    code, _, err = cli("calibrate", path)
    assert code == 2
    assert f"free.'{THRUST_PATH}' = 5.0 must be a table" in err
    assert "Traceback" not in err


@pytest.mark.parametrize("sigma", [0.0, -0.01])
def test_series_sigma_must_be_positive(tmp_path, sigma):
    path = _config(tmp_path, FREE_TOML + '[[target]]\nscenario = "level.toml"\n'
                   f'series = "data.csv"\nstates = ["u"]\nsigma = {sigma}\n')
    with pytest.raises(CalibrationError, match="sigma"):
        calibrate_from_config(path)


def test_unknown_target_field(tmp_path):
    path = _config(tmp_path, FREE_TOML + METRIC_TOML + "window_s = [0.0, 10.0]\n")
    with pytest.raises(CalibrationError, match="window_s"):
        load_config(path)


def test_series_beyond_the_run_is_rejected(hug, tmp_path):
    short = scenario(LEVEL_TOML, scenario__duration_s=30.0)
    t = np.arange(0.0, 60.0, 1.0)
    with pytest.raises(CalibrationError, match="series"):  # refused when the target is made
        Target(short, series={"t": t, "states": {"u": (np.zeros_like(t), 0.01)}})


def test_calibration_runs_honour_stop_events(hug):
    stopping = scenario(THRUST_TOML, stop__depth_m=0.1)
    reference = run_scenario(stopping)
    assert reference.status == "event"
    value = METRICS["max_surge_speed"][0](reference, {})
    res = calibrate(hug, [FreeParameter(THRUST_PATH, 3.0, 10.0)],
                    [Target(stopping, "max_surge_speed", value, 0.001)])
    # the nominal vehicle meets the target exactly, and the metric rises with T_max
    assert res.values[0] == pytest.approx(hug.thruster.max_thrust_N, rel=1e-3)


# ---------------------------------------------------------------------------------------
# acceptance: the committed calibration regenerates the committed preset
# ---------------------------------------------------------------------------------------

CONFIG = resources.files("hugsim") / "data/calibration/hug-paper-calibrated.toml"
PRESET = "hug-paper-calibrated"


@pytest.fixture(scope="module")
def regenerated():
    return calibrate_from_config(CONFIG)


def test_regenerated_values_match_committed_preset(regenerated):
    committed = load_vehicle(PRESET)
    assert regenerated.success
    assert regenerated.names == [THRUST_PATH, ZG_PATH]
    assert regenerated.values[0] == pytest.approx(committed.thruster.max_thrust_N, rel=1e-6)
    assert regenerated.values[1] == pytest.approx(committed.rigid_body.cg_m[2], rel=1e-6)
    assert regenerated.active_bounds == []
    regen = regenerated.vehicle()
    assert regen.name == PRESET
    assert regen.description == committed.description


def test_committed_preset_departs_from_hug_consistent_only_in_fitted_fields(hug):
    committed = load_vehicle(PRESET).to_dict()
    base = hug.to_dict()
    for d in (committed, base):
        for key in ("name", "description", "source"):
            d.pop(key)
    assert committed["thruster"]["max_thrust_N"] != base["thruster"]["max_thrust_N"]
    assert committed["rigid_body"]["cg_m"][2] != base["rigid_body"]["cg_m"][2]
    committed["thruster"]["max_thrust_N"] = base["thruster"]["max_thrust_N"]
    committed["rigid_body"]["cg_m"] = [*committed["rigid_body"]["cg_m"][:2],
                                       base["rigid_body"]["cg_m"][2]]
    base["rigid_body"]["cg_m"] = list(base["rigid_body"]["cg_m"])
    assert committed == base


def test_regenerated_file_body_matches_committed_file(regenerated, tmp_path):
    """Every value line of the regenerated file, except the two fitted ones, is the
    committed file's line; the fitted lines carry the CALIBRATED notes in both. (The
    [provenance] table, like the header, records when and by which version.)"""
    written = regenerated.write_preset(tmp_path / f"{PRESET}.toml").read_text()
    committed = (resources.files("hugsim") / f"data/vehicles/{PRESET}.toml").read_text()

    def body(text):
        text = text[:text.index("[provenance]")]
        return [x for x in text.splitlines() if x and not x.startswith("#")]

    new, old = body(written), body(committed)
    assert len(new) == len(old)
    differing = [(a, b) for a, b in zip(new, old, strict=True) if a != b]
    assert all("CALIBRATED" in a and "CALIBRATED" in b for a, b in differing)
    assert len(differing) <= 2


# ---------------------------------------------------------------------------------------
# acceptance: the preset reproduces the paper's section 3.4 outcomes
# ---------------------------------------------------------------------------------------


def test_preset_thruster_run():
    result = run_scenario("paper-thruster", vehicle=PRESET)
    assert result.status == "completed"
    u = result.state("u")
    assert u.max() == pytest.approx(0.79, abs=0.01)
    assert np.interp(20.0, result.t, u) >= 0.75


def test_preset_glide_pitch():
    result = run_scenario("paper-glide", vehicle=PRESET)
    assert result.status == "completed"
    theta = np.degrees(result.state("theta"))
    dive = theta[(result.t >= 200) & (result.t <= 250)].mean()
    climb = theta[(result.t >= 450) & (result.t <= 500)].mean()
    assert dive == pytest.approx(-21.0, abs=1.0)
    assert climb == pytest.approx(21.0, abs=1.0)


def test_preset_paper_34_is_bounded():
    result = run_scenario("paper-3.4", vehicle=PRESET)
    assert result.status == "completed"
    assert result.t[-1] == pytest.approx(1000.0)
    assert np.all(np.abs(result.outputs()["speed"]) < 2.0)
    assert np.all(np.isfinite(result.states))


# ---------------------------------------------------------------------------------------
# write_preset and the CLI
# ---------------------------------------------------------------------------------------


def test_write_preset_file(regenerated, tmp_path):
    path = regenerated.write_preset(tmp_path / "cal.toml")
    loaded = load_vehicle(path)
    got, expected = loaded.to_dict(), regenerated.vehicle().to_dict()
    got.pop("source"), expected.pop("source")
    assert got == expected
    text = path.read_text()
    lines = text.splitlines()
    header = [x for x in lines[:next(i for i, x in enumerate(lines) if not x.startswith("#"))]]
    head = "\n".join(header)
    assert f"hugsim {__version__}" in header[0]
    assert datetime.date.today().isoformat() in header[0]
    assert f"chi^2 = {regenerated.cost:.6g} over 4 weighted residuals" in head
    for name, value in zip(regenerated.names, regenerated.values, strict=True):
        assert f"{name} = {value:.7g}" in head
    for label in ("paper-thruster: max_surge_speed", "paper-thruster: surge_speed_at",
                  "paper-glide: mean_state (state=theta, window_s=[200.0, 250.0])",
                  "paper-glide: mean_state (state=theta, window_s=[450.0, 500.0])"):
        assert label in head
    assert "section 3.4: the maximum speed reaches 0.79 m/s" in head  # the claims
    noted = [x for x in lines if not x.startswith("#") and "CALIBRATED" in x]
    assert len(noted) == 2
    assert noted[0].startswith("cg_m = ") and "CALIBRATED from 0.0113" in noted[0]
    assert noted[1].startswith("max_thrust_N = ") and "CALIBRATED from 5.555" in noted[1]


def test_write_preset_for_parameter_unset_in_base(tmp_path):
    slocum = load_vehicle("graver2005-slocum")
    scen = scenario(GLIDE_TOML, scenario__vehicle="graver2005-slocum",
                    scenario__duration_s=50.0, inputs__mass_shift_m=0.0,
                    inputs__buoyancy_change_N=-0.3)
    res = calibrate(slocum, [FreeParameter("buoyancy_engine.max_change_N", 0.5, 2.0,
                                           initial=1.0)],
                    [Target(scen, "state_at", 0.1, 0.1, {"state": "w", "time_s": 40.0})])
    loaded = load_vehicle(res.write_preset(tmp_path / "slocum.toml"))
    assert loaded.buoyancy_engine.max_change_N == pytest.approx(res.values[0])


CLI_CONFIG = f"""
[calibration]
name = "cli-level"
description = "T_max for 0.75 m/s level"
vehicle = "hug-consistent"
[free."{THRUST_PATH}"]
lower = 3.0
upper = 10.0
reason = "test"
[[target]]
scenario = "level.toml"
metric = "max_surge_speed"
value = 0.75
sigma = 0.001
claim = "a level speed of 0.75 m/s"
"""


def test_cli_calibrate(cli, workdir):
    (workdir / "level.toml").write_text(LEVEL_TOML.replace("300.0", "100.0"))
    (workdir / "cal.toml").write_text(CLI_CONFIG)
    code, out, err = cli("calibrate", "cal.toml", "-o", "out.toml")
    assert code == 0, err
    assert "calibration 'cli-level' of 'hug-consistent' (least_squares): converged" in out
    assert THRUST_PATH in out and "cal-level: max_surge_speed" in out
    assert "wrote out.toml" in out
    vehicle = load_vehicle(workdir / "out.toml")
    assert vehicle.name == "cli-level"
    assert vehicle.description == "T_max for 0.75 m/s level"
    assert vehicle.thruster.max_thrust_N == pytest.approx(8.9 * 0.75**2, rel=1e-4)
    text = (workdir / "out.toml").read_text()
    assert "Regenerate: hugsim calibrate cal.toml -o out.toml" in text
    assert "[a level speed of 0.75 m/s]" in text


def test_cli_calibrate_default_output_and_errors(cli, workdir):
    (workdir / "level.toml").write_text(LEVEL_TOML.replace("300.0", "100.0"))
    (workdir / "cal.toml").write_text(CLI_CONFIG)
    code, out, _ = cli("calibrate", "cal.toml")
    assert code == 0
    assert (workdir / "results" / "cli-level.toml").is_file()
    (workdir / "bad.toml").write_text(CLI_CONFIG + "[extra]\n")
    code, out, err = cli("calibrate", "bad.toml")
    assert code == 2
    assert "hugsim: error:" in err and "unknown section [extra]" in err
