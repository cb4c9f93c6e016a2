"""The mission figure: depth coloured by phase, leg boundaries, cumulative energy."""

import dataclasses

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.colors import to_rgba  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.image import imread  # noqa: E402

from hugsim.energy import CONSUMERS, energy_budget  # noqa: E402
from hugsim.mission import PHASES, run_mission  # noqa: E402
from hugsim.plotting import DOUBLE_COLUMN_IN, mission_figure, save_mission_figure  # noqa: E402
from hugsim.plotting.mission import PHASE_COLORS  # noqa: E402


@pytest.fixture(scope="module")
def flown():
    return run_mission("hug-survey")


@pytest.fixture
def drawn(flown):
    """The figure drawn on bare axes: (figure, depth axes, energy axes)."""
    fig = Figure()
    top, bottom = fig.subplots(2, 1, sharex=True)
    assert mission_figure(flown, ax=[top, bottom]) is fig
    return fig, top, bottom


def _phase_collections(ax):
    return {c.get_gid().removeprefix("phase:"): c for c in ax.collections
            if (c.get_gid() or "").startswith("phase:")}


def test_two_axes_depth_inverted_and_labelled(drawn):
    fig, top, bottom = drawn
    assert len(fig.axes) == 2
    assert top.yaxis_inverted() and not bottom.yaxis_inverted()
    assert "depth" in top.get_ylabel() and "[m]" in top.get_ylabel()
    assert bottom.get_ylabel() == "cumulative energy [Wh]"
    assert bottom.get_xlabel() == "horizontal distance travelled [m]"


def test_pyplot_figure_has_two_axes(flown):
    fig = mission_figure(flown)
    try:
        assert len(fig.axes) == 2 and fig.axes[0].yaxis_inverted()
        assert "hug-survey" in fig.get_suptitle()
    finally:
        plt.close(fig)


def test_legend_lists_exactly_the_phases_flown(drawn, flown):
    _, top, _ = drawn
    present = set(flown.phase_names().tolist())
    assert {"descent", "ascent", "propelled", "surface"} <= present
    labels = [t.get_text() for t in top.get_legend().get_texts()]
    assert len(labels) == len(present) and set(labels) == present
    assert labels == [p for p in PHASES if p in present]  # in PHASES order


def test_line_colours_and_points_follow_the_phases(drawn, flown):
    _, top, _ = drawn
    distance = flown.result.outputs()["horizontal_distance"]
    depth = flown.result.state("z")
    names = flown.phase_names()
    collections = _phase_collections(top)
    assert set(collections) == set(names.tolist())
    n = len(distance)
    for name, coll in collections.items():
        assert np.allclose(coll.get_colors()[0], to_rgba(PHASE_COLORS[name]))
        # each interval is drawn in the phase of its first sample: the polylines' points
        # without their last one are exactly the samples of this phase (but the final one)
        starts = np.concatenate([p[:-1] for p in coll.get_segments()])
        rows = np.flatnonzero(names[:-1] == name)
        assert len(starts) == len(rows)
        np.testing.assert_allclose(starts[:, 0], distance[rows])
        np.testing.assert_allclose(starts[:, 1], depth[rows])
    total = sum(len(p) - 1 for c in collections.values() for p in c.get_segments())
    assert total == n - 1  # every interval drawn once


def test_an_extra_phase_gets_its_own_legend_entry(flown):
    # the same run, its last 50 samples relabelled as drifting
    phase = flown.phase.copy()
    phase[-50:] = PHASES.index("drift")
    fig = Figure()
    top, _ = fig.subplots(2)
    mission_figure(dataclasses.replace(flown, phase=phase), ax=[top, fig.axes[1]])
    labels = [t.get_text() for t in top.get_legend().get_texts()]
    assert "drift" in labels
    assert len(labels) == len(set(np.array(PHASES)[phase].tolist()))


def test_leg_boundaries_at_the_leg_starts(drawn, flown):
    _, top, bottom = drawn
    distance = flown.result.outputs()["horizontal_distance"]
    starts = [distance[np.argmax(flown.leg == k)] for k in range(2, len(flown.legs) + 1)]
    for ax in (top, bottom):
        lines = [ln for ln in ax.lines if (ln.get_gid() or "").startswith("leg_boundary:")]
        np.testing.assert_allclose(sorted(ln.get_xdata()[0] for ln in lines), starts)
    labels = [t.get_text() for t in top.texts if (t.get_gid() or "").startswith("leg_label:")]
    assert len(labels) == len(flown.legs)
    # in full where the name fits over the leg at 7 pt, else shortened
    assert "leg 2 (propelled 'transect')" in labels
    for k, label in enumerate(labels, 1):
        assert label in (flown.plan.legs[k - 1].label, f"leg {k}", str(k))
    assert labels[-1] == "4"  # the short surfacing leg


def test_energy_panel_total_and_consumers(drawn, flown):
    _, _, bottom = drawn
    lines = {ln.get_gid(): ln for ln in bottom.lines if ln.get_gid()}
    assert {"energy:total"} | {f"energy:{c}" for c in CONSUMERS} <= set(lines)
    budget = energy_budget(flown.result)
    assert lines["energy:total"].get_ydata()[-1] == pytest.approx(budget.total_J / 3600)
    np.testing.assert_allclose(lines["energy:thruster"].get_ydata(),
                               budget.cumulative["thruster"] / 3600)
    assert all("Wh)" in t.get_text() for t in bottom.get_legend().get_texts())


def test_saved_png_a_page_wide_at_200_dpi_without_pyplot(flown, tmp_path):
    before = plt.get_fignums()
    path = save_mission_figure(flown, tmp_path / "mission.png")
    assert path == tmp_path / "mission.png"
    assert plt.get_fignums() == before
    height, width = imread(path).shape[:2]
    assert width == round(DOUBLE_COLUMN_IN * 200)  # a page wide at 200 dpi
    assert 500 < height < 1200
    path = save_mission_figure(flown, tmp_path / "small.png", dpi=50)
    assert imread(path).shape[1] == round(DOUBLE_COLUMN_IN * 50)


def test_wrong_axes_are_refused(flown):
    fig = Figure()
    with pytest.raises(ValueError, match="2 matplotlib Axes"):
        mission_figure(flown, ax=[fig.add_subplot()])
