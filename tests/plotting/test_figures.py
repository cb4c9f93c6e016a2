"""Tests of hugsim.plotting: the figures show the result's data, labelled, and say DIVERGED."""

import dataclasses
import re
import subprocess
import sys
import warnings
from types import SimpleNamespace

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import hugsim  # noqa: E402
from hugsim.plotting import (  # noqa: E402
    FIGURE_FILES,
    plot_attitude_and_inputs,
    plot_position,
    plot_side_view,
    plot_trajectory_3d,
    plot_velocities,
    save_figures,
    wrap_degrees,
)

PLOTS = [plot_position, plot_velocities, plot_trajectory_3d, plot_side_view,
         plot_attitude_and_inputs]
UNIT = re.compile(r"\[[^\[\]]+\]")


@pytest.fixture(scope="module")
def longitudinal():
    """The saw-tooth glide of the development example (two dive-climb cycles)."""
    model = hugsim.GliderModel(hugsim.load_vehicle("hug-consistent"), "longitudinal")
    knots = [0, 250, 500, 750]
    inputs = hugsim.Inputs(
        mass_shift=hugsim.Schedule.piecewise_constant(knots, [0.15, -0.15, 0.15, -0.15]),
        buoyancy_change=hugsim.Schedule.piecewise_constant(knots, [-1, 1, -1, 1]))
    result = hugsim.simulate(model, inputs, 1000)
    assert result.status == "completed"
    return result


@pytest.fixture(scope="module")
def sixdof():
    """A 6-DOF turning dive under thrust, rudder and elevator (all lateral states move)."""
    model = hugsim.GliderModel(hugsim.load_vehicle("hug-consistent"), "6dof")
    inputs = hugsim.Inputs(thrust=0.5, rudder=0.2, elevator=-0.1, buoyancy_change=-1.0)
    result = hugsim.simulate(model, inputs, 120)
    assert result.status == "completed"
    assert np.ptp(result.state("y")) > 0.1 and np.ptp(result.state("r")) > 0
    return result


@pytest.fixture(scope="module")
def diverged():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hugsim.UnphysicalVehicleWarning)
        vehicle = hugsim.load_vehicle("latifah2023-printed", allow_unphysical=True)
    result = hugsim.simulate(hugsim.GliderModel(vehicle, "longitudinal"),
                             hugsim.Inputs(thrust=1.0), 60)
    assert result.status == "diverged"
    return result


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def lines_by_gid(fig):
    return {line.get_gid(): line for ax in fig.axes for line in ax.get_lines()
            if line.get_gid()}


def axis_by_gid(fig, gid):
    (ax,) = [ax for ax in fig.axes for line in ax.get_lines() if line.get_gid() == gid]
    return ax


# ------------------------------------------------------------------------------- data


@pytest.mark.parametrize("model, names", [("longitudinal", ("x", "z")),
                                          ("sixdof", ("x", "y", "z"))])
def test_position_lines_are_the_states(model, names, request):
    result = request.getfixturevalue(model)
    fig = plot_position(result)
    lines = lines_by_gid(fig)
    assert len(fig.axes) == len(names) and set(lines) == set(names)
    for name in names:
        np.testing.assert_array_equal(lines[name].get_xdata(), result.t)
        np.testing.assert_array_equal(lines[name].get_ydata(), result.state(name))
    # z is the depth, and it changes by metres
    assert np.ptp(lines["z"].get_ydata()) > 5
    # the top-to-bottom order is x, (y,) z
    tops = [axis_by_gid(fig, n).get_position().y0 for n in names]
    assert tops == sorted(tops, reverse=True)


def test_longitudinal_panels_are_only_its_states(longitudinal):
    """A longitudinal run has no v, p, r: no panels for them (not zeros marked as such)."""
    fig = plot_velocities(longitudinal)
    assert sorted(lines_by_gid(fig)) == ["q", "u", "w"] and len(fig.axes) == 3
    assert not [t for ax in fig.axes for t in ax.texts]


def test_velocities_translational_in_ms_rotational_in_degrees(sixdof):
    fig = plot_velocities(sixdof)
    lines = lines_by_gid(fig)
    assert len(fig.axes) == 6
    for name in ("u", "v", "w"):
        np.testing.assert_array_equal(lines[name].get_ydata(), sixdof.state(name))
        assert "[m/s]" in axis_by_gid(fig, name).get_ylabel()
    for name in ("p", "q", "r"):
        np.testing.assert_allclose(lines[name].get_ydata(), np.degrees(sixdof.state(name)),
                                   rtol=1e-12, atol=0)
        assert "[deg/s]" in axis_by_gid(fig, name).get_ylabel()
    # not the radians: the turn rate is visibly different in degrees
    assert np.max(np.abs(lines["r"].get_ydata())) > 10 * np.max(np.abs(sixdof.state("r")))


def test_trajectory_3d_data_and_inverted_depth(sixdof):
    fig = plot_trajectory_3d(sixdof)
    (ax,) = fig.axes
    assert ax.name == "3d"
    x, y, z = lines_by_gid(fig)["trajectory"].get_data_3d()
    np.testing.assert_array_equal(x, sixdof.state("x"))
    np.testing.assert_array_equal(y, sixdof.state("y"))
    np.testing.assert_array_equal(z, sixdof.state("z"))
    zlim = ax.get_zlim()
    assert ax.zaxis_inverted() and zlim[0] > zlim[1]
    # y and z both inverted: a rotation of the NED frame, not a mirror image
    assert ax.yaxis_inverted()


def test_side_view_longitudinal_uses_x_and_inverts_depth(longitudinal):
    # started 100 m north of the origin: the abscissa is the position x, not the distance
    states = longitudinal.states.copy()
    states[:, longitudinal.state_names.index("x")] += 100.0
    shifted = dataclasses.replace(longitudinal, states=states)
    fig = plot_side_view(shifted)
    (ax,) = fig.axes
    line = lines_by_gid(fig)["side_view"]
    np.testing.assert_array_equal(line.get_xdata(), shifted.state("x"))
    assert line.get_xdata()[0] == 100.0
    np.testing.assert_array_equal(line.get_ydata(), shifted.outputs()["depth"])
    ylim = ax.get_ylim()
    assert ylim[0] > ylim[1]


def test_side_view_6dof_uses_horizontal_distance(sixdof):
    fig = plot_side_view(sixdof, equal_aspect=True)
    (ax,) = fig.axes
    line = lines_by_gid(fig)["side_view"]
    distance = sixdof.outputs()["horizontal_distance"]
    np.testing.assert_array_equal(line.get_xdata(), distance)
    # a turning run travels further than its x displacement
    assert distance[-1] > 1.5 * np.ptp(sixdof.state("x"))
    np.testing.assert_array_equal(line.get_ydata(), sixdof.state("z"))
    assert ax.get_ylim()[0] > ax.get_ylim()[1]
    assert ax.get_aspect() == 1.0


def test_attitude_and_inputs_show_the_nonzero_commands_in_display_units(sixdof, longitudinal):
    fig = plot_attitude_and_inputs(sixdof)
    lines = lines_by_gid(fig)
    assert set(lines) == {"phi", "theta", "psi", "thrust", "rudder", "elevator",
                          "buoyancy_change"}
    assert len(fig.axes) == 7
    for name in ("phi", "theta", "psi"):
        # wrapped to (-180, 180], the line broken (a NaN) where it wraps
        y = lines[name].get_ydata()
        np.testing.assert_allclose(y[np.isfinite(y)],
                                   wrap_degrees(np.degrees(sixdof.state(name))))
        assert "[deg]" in axis_by_gid(fig, name).get_ylabel()
    # the steady turn to port takes the heading past -180 deg twice: two breaks
    psi = np.degrees(sixdof.state("psi"))
    assert np.all(np.diff(psi) <= 0) and psi[-1] < -540
    assert np.isnan(lines["psi"].get_ydata()).sum() == (abs(psi[-1]) + 180) // 360
    np.testing.assert_allclose(lines["rudder"].get_ydata(), np.degrees(sixdof.input("rudder")))
    np.testing.assert_allclose(lines["elevator"].get_ydata(),
                               np.degrees(sixdof.input("elevator")))
    np.testing.assert_allclose(lines["thrust"].get_ydata(), 100 * sixdof.input("thrust"))
    assert lines["thrust"].get_ydata()[0] == pytest.approx(50.0)
    assert "[%]" in axis_by_gid(fig, "thrust").get_ylabel()
    assert "[N]" in axis_by_gid(fig, "buoyancy_change").get_ylabel()

    fig = plot_attitude_and_inputs(longitudinal)
    lines = lines_by_gid(fig)
    assert set(lines) == {"theta", "buoyancy_change", "mass_shift"}
    np.testing.assert_array_equal(lines["mass_shift"].get_ydata(),
                                  longitudinal.input("mass_shift"))
    np.testing.assert_allclose(lines["theta"].get_ydata(),
                               longitudinal.outputs()["pitch_deg"])
    assert "[m]" in axis_by_gid(fig, "mass_shift").get_ylabel()


# --------------------------------------------------------------------- labels and titles


@pytest.mark.parametrize("plot", PLOTS, ids=lambda f: f.__name__)
def test_every_axis_is_labelled_with_units_and_gridded(plot, sixdof):
    fig = plot(sixdof)
    assert fig.axes
    for ax in fig.axes:
        labels = [ax.get_xlabel(), ax.get_ylabel()]
        if ax.name == "3d":
            labels.append(ax.get_zlabel())
        for label in labels:
            assert UNIT.search(label), f"{label!r} has no [unit]"
        if ax.name != "3d":  # a 3D axes draws its grid panes without gridline artists
            assert any(g.get_visible() for g in ax.xaxis.get_gridlines())
            assert any(g.get_visible() for g in ax.yaxis.get_gridlines())


@pytest.mark.parametrize("plot", PLOTS, ids=lambda f: f.__name__)
def test_title_names_vehicle_scenario_and_model(plot, longitudinal):
    named = dataclasses.replace(longitudinal, scenario=SimpleNamespace(name="sawtooth-demo"))
    title = plot(named).get_suptitle()
    assert "hug-consistent" in title and "sawtooth-demo" in title
    assert "longitudinal" in title
    assert "DIVERGED" not in title
    assert "scenario" not in plot(longitudinal).get_suptitle()


@pytest.mark.parametrize("plot", PLOTS, ids=lambda f: f.__name__)
def test_diverged_result_says_so_with_the_time(plot, diverged):
    fig = plot(diverged)
    title = fig.get_suptitle()
    assert "DIVERGED" in title
    assert f"t = {diverged.t_final:.4g} s" in title
    assert fig._suptitle.get_color() == "tab:red"


def test_existing_axes_are_used_and_titled(longitudinal, sixdof, diverged):
    fig, axes = plt.subplots(2, 1)  # x and z: a longitudinal run has no y
    fig.suptitle("mine")
    assert plot_position(longitudinal, axes=axes) is fig
    assert all(ax.get_lines() for ax in axes)
    assert fig.get_suptitle() == "mine"  # the caller's suptitle is kept
    assert "hug-consistent" in axes[0].get_title()

    fig, ax = plt.subplots()
    assert plot_side_view(diverged, ax=ax) is fig
    assert "DIVERGED" in ax.get_title() and ax.get_ylim()[0] > ax.get_ylim()[1]

    fig = plt.figure()
    ax3 = fig.add_subplot(projection="3d")
    assert plot_trajectory_3d(sixdof, ax=ax3) is fig
    fig, ax = plt.subplots()  # a longitudinal trajectory is drawn in its x-z plane
    assert plot_trajectory_3d(longitudinal, ax=ax) is fig and ax.yaxis_inverted()


def test_wrong_axes_are_rejected(longitudinal, sixdof):
    _, axes = plt.subplots(2, 1)
    with pytest.raises(ValueError, match=r"needs 3 .*\(x, y, z of the 6-DOF model\)"):
        plot_position(sixdof, axes=axes)
    with pytest.raises(ValueError, match="needs 6"):
        plot_velocities(sixdof, axes=axes)
    with pytest.raises(ValueError, match=r"needs 3 .*\(u, w, q of the longitudinal"):
        plot_velocities(longitudinal, axes=axes)
    with pytest.raises(ValueError, match="3D axes"):
        plot_trajectory_3d(sixdof, ax=axes[0])
    with pytest.raises(ValueError, match="no y"):
        plot_trajectory_3d(longitudinal, ax=plt.figure().add_subplot(projection="3d"))


# ---------------------------------------------------------------------------- save_figures


def test_save_figures_writes_five_pngs_and_leaves_no_open_figures(tmp_path, longitudinal,
                                                                  diverged):
    plt.close("all")
    for result, sub in ((longitudinal, "run"), (diverged, "diverged/nested")):
        paths = save_figures(result, tmp_path / sub, dpi=40)
        assert set(paths) == set(FIGURE_FILES)
        assert {p.name for p in paths.values()} == {
            "position.png", "velocities.png", "trajectory_3d.png", "side_view.png",
            "attitude_inputs.png"}
        for path in paths.values():
            assert path.parent == tmp_path / sub
            data = path.read_bytes()
            assert len(data) > 1000
            assert data.startswith(b"\x89PNG\r\n\x1a\n")
        assert plt.get_fignums() == []


def test_importing_hugsim_does_not_import_matplotlib():
    code = ("import sys, hugsim; assert 'matplotlib' not in sys.modules; "
            "import hugsim.plotting; assert 'matplotlib' in sys.modules; "
            "assert 'matplotlib.pyplot' not in sys.modules")
    subprocess.run([sys.executable, "-c", code], check=True, timeout=120)
