"""The built-in events bound to the model: with actuator states (which move nothing of
the body's state vector but lengthen it) and with the free surface (where a buoyant
vehicle floats with its centre below z = 0, so "surfaced" is the hull's top breaking the
surface, z = diameter / 2, where the buoyancy starts to fall)."""

from __future__ import annotations

import numpy as np
import pytest

from hugsim import GliderModel, Inputs, Problem, simulate, simulate_many
from hugsim.core.rhs import submerged_fraction
from hugsim.events import bind_event, depth_reached, surfaced

BACKENDS = ("scipy", "compiled")


def _from_depth(model, depth_m):
    x0 = model.initial_state()
    x0[model.state_names.index("z")] = depth_m
    return x0


@pytest.mark.parametrize("kind", ["longitudinal", "6dof"])
@pytest.mark.parametrize("actuators", [False, True])
@pytest.mark.parametrize("free_surface", [False, True])
def test_surfaced_fires_at_the_surface_level_on_both_backends(hug, kind, actuators,
                                                              free_surface):
    model = GliderModel(hug, kind, actuators=actuators, free_surface=free_surface)
    level = hug.diameter_m / 2 if free_surface else 0.0
    assert model.surfacing_depth_m == level
    iz = model.state_names.index("z")
    t_event = {}
    for backend in BACKENDS:
        r = simulate(model, Inputs(buoyancy_change=1.0), 600.0, _from_depth(model, 5.0),
                     dt_s=1.0, events=[surfaced()], backend=backend)
        assert r.status == "event" and list(r.event_times) == ["surfaced"], r.message
        assert r.x_final[iz] == pytest.approx(level, abs=1e-6)
        assert np.all(r.states[:, iz] >= level)
        t_event[backend] = r.t_final
    assert t_event["scipy"] == pytest.approx(t_event["compiled"], rel=1e-4)


def test_surface_level_is_where_the_buoyancy_starts_to_fall(hug):
    model = GliderModel(hug, "longitudinal", free_surface=True)
    level = model.surfacing_depth_m
    assert submerged_fraction(level, model.params) == 1.0
    assert submerged_fraction(level - 1e-6, model.params) < 1.0


def test_floating_vehicle_without_the_event_rests_below_the_surface_level(hug):
    """Why z = 0 cannot be the free-surface event: the buoyant vehicle floats with its
    centre at d (W / B - 1/2) > 0 and never crosses it."""
    model = GliderModel(hug, "longitudinal", free_surface=True)
    r = simulate(model, Inputs(buoyancy_change=1.0), 1500.0, _from_depth(model, 5.0),
                 dt_s=10.0)
    weight = hug.weight_N
    z_float = hug.diameter_m * (weight / (weight + 1.0) - 0.5)
    assert r.state("z")[-1] == pytest.approx(z_float, abs=1e-4)
    assert 0 < z_float < model.surfacing_depth_m


@pytest.mark.parametrize("backend", BACKENDS)
def test_depth_event_with_actuator_states(hug, backend):
    model = GliderModel(hug, "6dof", actuators=True)
    r = simulate(model, Inputs(buoyancy_change=-1.0), 2000.0, dt_s=1.0,
                 events=[depth_reached(5.0)], backend=backend)
    assert r.status == "event"
    assert r.x_final[model.state_names.index("z")] == pytest.approx(5.0, abs=1e-6)


@pytest.mark.parametrize("executor", ["serial", "compiled"])
def test_ensemble_runs_fire_the_free_surface_event(hug, executor):
    model = GliderModel(hug, "longitudinal", free_surface=True)
    problem = Problem(model, Inputs(buoyancy_change=1.0), 600.0, _from_depth(model, 5.0),
                      dt_s=1.0, events=(surfaced(),))
    ds = simulate_many(problem, [{}, {"vehicle.diameter_m": 0.4}], executor=executor)
    assert list(ds["status"].values) == ["event", "event"]
    # the larger hull breaks the surface deeper down, so earlier
    t_final = ds["t_final"].values
    assert t_final[1] < t_final[0]


def test_bind_event():
    def custom(t, x):
        return x[0]

    assert bind_event(custom, None) is custom
    with pytest.raises(TypeError, match="bind_event"):
        surfaced()(0.0, np.zeros(6))
