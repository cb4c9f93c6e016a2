"""Figures of a :class:`~hugsim.results.SimResult`, after Latifah et al. (2023).

The paper's simulation figures are reproduced for any run:

- Fig. 2, position response x, y, z against time: :func:`plot_position`;
- Fig. 3, translational and rotational speed response u, v, w, p, q, r: :func:`plot_velocities`;
- Fig. 4, the 3D trajectory: :func:`plot_trajectory_3d`;
- Fig. 5, the side view, depth against horizontal distance: :func:`plot_side_view`;

plus :func:`plot_attitude_and_inputs` (attitude and actuator commands, not in the paper),
and :func:`save_figures`, which writes all five as PNG files.

Every function takes an optional set of existing axes and returns the
:class:`matplotlib.figure.Figure` it drew on. Without axes, a new figure is made with
:mod:`matplotlib.pyplot` (so that it shows in notebooks and under ``plt.show()``; the
caller closes it). :func:`save_figures` draws on bare :class:`~matplotlib.figure.Figure`
objects instead, which never touch pyplot or an interactive backend and leave no open
figures behind.

Only the units change for display: rotational rates, angles and fin deflections are shown
in degrees, thrust in percent; everything else in the SI units of the result. A figure of
a diverged run says ``DIVERGED`` and the time in its title.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from ..errors import UserError

__all__ = [
    "FIGURE_FILES",
    "plot_attitude_and_inputs",
    "plot_position",
    "plot_side_view",
    "plot_trajectory_3d",
    "plot_velocities",
    "save_figures",
]

#: File names written by :func:`save_figures`, by figure name.
FIGURE_FILES = {
    "position": "position.png",
    "velocities": "velocities.png",
    "trajectory_3d": "trajectory_3d.png",
    "side_view": "side_view.png",
    "attitude_inputs": "attitude_inputs.png",
}

_PAPER = "Latifah et al. 2023"
_DIVERGED_COLOR = "tab:red"
_NOT_MODELLED = "not in the longitudinal model (zero)"

# state: (axis label, unit shown, factor from the result's SI unit / radians)
_POSITION = {
    "x": ("x (north)", "m", 1.0),
    "y": ("y (east)", "m", 1.0),
    "z": ("z (depth, positive down)", "m", 1.0),
}
_VELOCITY = {
    "u": ("u (surge)", "m/s", 1.0),
    "v": ("v (sway)", "m/s", 1.0),
    "w": ("w (heave)", "m/s", 1.0),
    "p": ("p (roll rate)", "deg/s", 180.0 / math.pi),
    "q": ("q (pitch rate)", "deg/s", 180.0 / math.pi),
    "r": ("r (yaw rate)", "deg/s", 180.0 / math.pi),
}
_ATTITUDE = {
    "phi": ("roll angle φ", "deg", 180.0 / math.pi),
    "theta": ("pitch angle θ", "deg", 180.0 / math.pi),
    "psi": ("yaw angle ψ", "deg", 180.0 / math.pi),
}
# input: (axis label, unit shown, factor from the result's SI unit / radians / fraction)
_INPUT_DISPLAY = {
    "buoyancy_change": ("buoyancy change ΔB", "N", 1.0),
    "mass_shift": ("mass shift Δl_mx", "m", 1.0),
    "elevator": ("elevator δe", "deg", 180.0 / math.pi),
    "rudder": ("rudder δr", "deg", 180.0 / math.pi),
    "thrust": ("main thrust %T", "%", 100.0),
    "stern_thrust": ("stern thruster", "N", 1.0),
    "bow_thrust": ("bow thruster", "N", 1.0),
}
_TIME_LABEL = "time [s]"


# ----------------------------------------------------------------------------- public API


def plot_position(result, axes: Sequence[Axes] | None = None) -> Figure:
    """Position response: x, y and z against time (Latifah et al. 2023, Fig. 2).

    Parameters
    ----------
    result : SimResult
        The run to plot.
    axes : sequence of 3 matplotlib Axes, optional
        Where to draw x, y and z (top to bottom). By default a new figure with three
        stacked subplots sharing the time axis.

    Returns
    -------
    matplotlib.figure.Figure
        The figure drawn on.

    Notes
    -----
    z is the NED depth, positive down, plotted as the state (the axis is not inverted, as
    in the paper). States that a longitudinal model does not have (y) are drawn as zeros
    and marked as not modelled.
    """
    return _plot_position(result, axes)


def plot_velocities(result, axes: Sequence[Axes] | None = None) -> Figure:
    """Translational and rotational speed response (Latifah et al. 2023, Fig. 3).

    Parameters
    ----------
    result : SimResult
        The run to plot.
    axes : sequence of 6 matplotlib Axes, optional
        Where to draw u, v, w, p, q, r in that order (any array shape, flattened in C
        order). By default a new 3 x 2 grid: u, v, w in the left column, p, q, r in the
        right.

    Returns
    -------
    matplotlib.figure.Figure
        The figure drawn on.

    Notes
    -----
    u, v, w are in m/s; the rates p, q, r are converted from rad/s to deg/s. Body-frame
    velocities that a longitudinal model does not have (v, p, r) are drawn as zeros and
    marked as not modelled.
    """
    return _plot_velocities(result, axes)


def plot_trajectory_3d(result, ax: Axes | None = None) -> Figure:
    """The 3D trajectory (x, y, z) in the NED earth frame (Latifah et al. 2023, Fig. 4).

    Parameters
    ----------
    result : SimResult
        The run to plot.
    ax : mpl_toolkits.mplot3d.axes3d.Axes3D, optional
        A 3D axes to draw on (made with ``projection="3d"``). By default a new figure.

    Returns
    -------
    matplotlib.figure.Figure
        The figure drawn on.

    Notes
    -----
    The z axis is inverted so that depth increases downwards. The y (east) axis is
    inverted as well: together the two inversions are a rotation of the NED frame, so the
    view is not a mirror image (a turn to starboard looks like one). The start and end
    points are marked.
    """
    return _plot_trajectory_3d(result, ax)


def plot_side_view(result, ax: Axes | None = None, *, equal_aspect: bool = False) -> Figure:
    """Side view: depth against horizontal distance (Latifah et al. 2023, Fig. 5).

    Parameters
    ----------
    result : SimResult
        The run to plot.
    ax : matplotlib Axes, optional
        Where to draw. By default a new figure.
    equal_aspect : bool, optional
        Draw with equal scales on both axes (true glide angles). Default False.

    Returns
    -------
    matplotlib.figure.Figure
        The figure drawn on.

    Notes
    -----
    For a longitudinal run the horizontal axis is the position x, as in the paper; for a
    6-DOF run it is the horizontal path length travelled,
    ``result.outputs()["horizontal_distance"]``. The depth axis is inverted (increasing
    downwards) and the surface z = 0 is drawn as a dashed line.
    """
    return _plot_side_view(result, ax, equal_aspect=equal_aspect)


def plot_attitude_and_inputs(result, axes: Sequence[Axes] | None = None) -> Figure:
    """Attitude and actuator commands against time.

    Not a figure of Latifah et al. (2023); it shows what drove the responses of Figs. 2-5.

    Parameters
    ----------
    result : SimResult
        The run to plot.
    axes : sequence of matplotlib Axes, optional
        One axes per panel, in order: the pitch angle (roll, pitch and yaw for a 6-DOF
        run), then each actuator command that is non-zero at some time, in
        ``result.input_names`` order. By default a new figure: one column, or two filled
        column by column when there are more than four panels.

    Returns
    -------
    matplotlib.figure.Figure
        The figure drawn on.

    Notes
    -----
    Angles and fin deflections (elevator, rudder) are in degrees, buoyancy change and
    thruster forces in N, mass shift in m, main thrust in percent of the maximum. If all
    commands are zero, the first panel says so.
    """
    return _plot_attitude_and_inputs(result, axes)


def save_figures(result, directory, *, dpi: int = 120) -> dict[str, Path]:
    """Write the five figures of a run as PNG files.

    Parameters
    ----------
    result : SimResult
        The run to plot.
    directory : str or os.PathLike
        Where to write; created if missing. Existing files are overwritten.
    dpi : int, optional
        Resolution of the PNG files. Default 120.

    Returns
    -------
    dict of str to pathlib.Path
        The files written, by figure name: ``position`` (Fig. 2), ``velocities``
        (Fig. 3), ``trajectory_3d`` (Fig. 4), ``side_view`` (Fig. 5) and
        ``attitude_inputs`` (see :data:`FIGURE_FILES`).

    Notes
    -----
    The figures are bare :class:`matplotlib.figure.Figure` objects rendered with the Agg
    canvas: no interactive backend is needed, pyplot is not used and no figure stays open.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    makers: dict[str, Callable[[Figure], Figure]] = {
        "position": lambda fig: _plot_position(result, None, figure=fig),
        "velocities": lambda fig: _plot_velocities(result, None, figure=fig),
        "trajectory_3d": lambda fig: _plot_trajectory_3d(result, None, figure=fig),
        "side_view": lambda fig: _plot_side_view(result, None, figure=fig),
        "attitude_inputs": lambda fig: _plot_attitude_and_inputs(result, None, figure=fig),
    }
    written = {}
    for name, make in makers.items():
        fig = Figure()
        FigureCanvasAgg(fig)
        try:
            make(fig)
            _fixed_margins(fig)
            path = directory / FIGURE_FILES[name]
            fig.savefig(path, dpi=dpi, format="png")
            written[name] = path
        finally:
            fig.clear()
    return written


def _fixed_margins(fig: Figure) -> None:
    """Margins in inches for the saved figures: an automatic layout engine draws each figure
    twice (once to measure), which was half the time of writing the five PNG files."""
    w, h = fig.get_size_inches()
    fig.subplots_adjust(left=0.95 / w, right=1 - 0.3 / w, bottom=0.6 / h, top=1 - 0.8 / h,
                        hspace=0.55, wspace=0.3)


# ------------------------------------------------------------------------ the figure bodies


def _plot_position(result, axes, *, figure=None) -> Figure:
    fig, axs, owned = _axes(axes, 3, figure, nrows=3, ncols=1, figsize=(8.0, 7.5))
    t = np.asarray(result.t)
    for ax, name in zip(axs, _POSITION, strict=True):
        label, unit, factor = _POSITION[name]
        _time_line(ax, t, factor * result.state(name), name, label, unit)
        _mark_not_modelled(ax, result, name)
    _title(fig, axs, owned, result, f"position response (cf. {_PAPER}, Fig. 2)")
    return fig


def _plot_velocities(result, axes, *, figure=None) -> Figure:
    fig, axs, owned = _axes(axes, 6, figure, nrows=3, ncols=2, figsize=(11.0, 7.5),
                            order="F")
    t = np.asarray(result.t)
    for ax, name in zip(axs, _VELOCITY, strict=True):
        label, unit, factor = _VELOCITY[name]
        _time_line(ax, t, factor * result.state(name), name, label, unit)
        _mark_not_modelled(ax, result, name)
    _title(fig, axs, owned, result,
           f"translational and rotational speed response (cf. {_PAPER}, Fig. 3)")
    return fig


def _plot_trajectory_3d(result, ax, *, figure=None) -> Figure:
    if ax is None:
        fig = figure if figure is not None else new_figure((8.0, 7.0))
        fig.set_size_inches(8.0, 7.0)
        ax = fig.add_subplot(projection="3d")
        owned = True
    else:
        if getattr(ax, "name", None) != "3d":
            raise UserError("plot_trajectory_3d needs a 3D axes, made with "
                             "fig.add_subplot(projection='3d')")
        fig, owned = root_figure(ax), False
    x, y, z = (np.asarray(result.state(n)) for n in ("x", "y", "z"))
    (line,) = ax.plot(x, y, z, color="tab:blue", lw=1.2, label="trajectory")
    line.set_gid("trajectory")
    if len(x):
        (start,) = ax.plot(x[:1], y[:1], z[:1], "o", color="tab:green", label="start")
        (end,) = ax.plot(x[-1:], y[-1:], z[-1:], "s", color="tab:red", label="end")
        start.set_gid("start")
        end.set_gid("end")
        ax.legend(loc="upper left", fontsize="small")
    ax.set_xlabel("x (north) [m]")
    ax.set_ylabel("y (east) [m]")
    ax.set_zlabel("z (depth) [m]")
    if result.model.kind == "longitudinal":
        # y stays zero: give the flat axis a small symmetric extent instead of matplotlib's
        # default, so that the vertical plane is visibly a plane
        half = 0.05 * max(np.ptp(x) if len(x) else 1.0, 1e-9)
        ax.set_ylim(-half, half)
    if not ax.zaxis_inverted():
        ax.invert_zaxis()
    if not ax.yaxis_inverted():
        ax.invert_yaxis()
    ax.grid(True)
    _title(fig, [ax], owned, result, f"3D trajectory (cf. {_PAPER}, Fig. 4)")
    return fig


def _plot_side_view(result, ax, *, figure=None, equal_aspect: bool = False) -> Figure:
    fig, axs, owned = _axes(None if ax is None else [ax], 1, figure, nrows=1, ncols=1,
                            figsize=(9.0, 5.0))
    ax = axs[0]
    horizontal, xlabel = _horizontal_coordinate(result)
    depth = np.asarray(result.state("z"))
    (line,) = ax.plot(horizontal, depth, color="tab:blue", lw=1.2)
    line.set_gid("side_view")
    surface = ax.axhline(0.0, color="tab:cyan", ls="--", lw=0.8, label="surface z = 0")
    surface.set_gid("surface")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("depth z [m]")
    if not ax.yaxis_inverted():
        ax.invert_yaxis()
    if equal_aspect:
        ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True)
    ax.legend(loc="best", fontsize="small")
    _title(fig, axs, owned, result, f"side view (cf. {_PAPER}, Fig. 5)")
    return fig


def _plot_attitude_and_inputs(result, axes, *, figure=None) -> Figure:
    angles = ("phi", "theta", "psi") if result.model.kind == "6dof" else ("theta",)
    commands = [name for name in result.input_names
                if name in _INPUT_DISPLAY and np.any(result.input(name) != 0)]
    n = len(angles) + len(commands)
    ncols = 1 if n <= 4 else 2
    nrows = math.ceil(n / ncols)
    fig, axs, owned = _axes(axes, n, figure, nrows=nrows, ncols=ncols,
                            figsize=(8.0 if ncols == 1 else 12.0, 1.0 + 2.0 * nrows),
                            order="F")
    t = np.asarray(result.t)
    for ax, name in zip(axs[:len(angles)], angles, strict=True):
        label, unit, factor = _ATTITUDE[name]
        _time_line(ax, t, factor * result.state(name), name, label, unit)
    for ax, name in zip(axs[len(angles):], commands, strict=True):
        label, unit, factor = _INPUT_DISPLAY[name]
        _time_line(ax, t, factor * result.input(name), name, label, unit,
                   color="tab:orange")
    if not commands:
        axs[0].text(0.99, 0.03, "all actuator commands are zero", transform=axs[0].transAxes,
                    ha="right", va="bottom", fontsize="small", color="0.4")
    _title(fig, axs, owned, result, "attitude and actuator commands")
    return fig


# ------------------------------------------------------------------------------- helpers


def new_figure(figsize) -> Figure:
    """A new pyplot figure (shown by the caller's backend; the caller closes it)."""
    import matplotlib.pyplot as plt

    return plt.figure(figsize=figsize, layout="constrained")


def _axes(axes, n, figure, *, nrows, ncols, figsize, order="C"):
    """(figure, flat list of n axes, whether this module made the figure)."""
    if axes is None:
        fig = figure if figure is not None else new_figure(figsize)
        fig.set_size_inches(*figsize)
        grid = np.asarray(fig.subplots(nrows, ncols, squeeze=False, sharex=True))
        flat = list(grid.ravel(order=order))
        for extra in flat[n:]:
            extra.remove()
        return fig, flat[:n], True
    flat = list(np.ravel(np.asarray(axes, dtype=object)))
    if len(flat) != n or not all(isinstance(a, Axes) for a in flat):
        raise UserError(f"this figure needs {n} matplotlib Axes, got {len(flat)} "
                         f"object(s) in axes")
    return root_figure(flat[0]), flat, False


def _time_line(ax, t, values, gid, label, unit, color="tab:blue"):
    (line,) = ax.plot(t, values, color=color, lw=1.2)
    line.set_gid(gid)
    ax.set_xlabel(_TIME_LABEL)
    ax.tick_params(labelbottom=True)  # shared time axes: keep every panel readable alone
    ax.set_ylabel(f"{label} [{unit}]")
    ax.grid(True)
    return line


def _mark_not_modelled(ax, result, name):
    if name not in result.state_names:
        ax.text(0.5, 0.78, _NOT_MODELLED, transform=ax.transAxes, ha="center", va="center",
                color="0.35", fontsize="small", gid="not_modelled",
                bbox=dict(boxstyle="round", facecolor="white", edgecolor="0.8"))


def _horizontal_coordinate(result):
    """The side view's abscissa and its label (see :func:`plot_side_view`)."""
    if result.model.kind == "longitudinal":
        return np.asarray(result.state("x")), "horizontal position x [m]"
    if len(result.t) == 0:
        return np.zeros(0), "horizontal distance travelled [m]"
    return result.outputs()["horizontal_distance"], "horizontal distance travelled [m]"


def root_figure(ax) -> Figure:
    """The top-level Figure of ``ax`` (also when it sits in a SubFigure)."""
    fig = ax.figure
    while not isinstance(fig, Figure):
        fig = fig.figure
    return fig


def status_lines(result) -> list[str]:
    """The first lines of a figure's title: a diverged run's reason, an event's message."""
    lines = []
    if result.status == "diverged":
        lines.append(f"DIVERGED at t = {result.t_final:.4g} s: not a valid result")
        reason = result.message.removeprefix("diverged: ").split(";")[0].strip()
        if reason:
            lines.append(f"({reason})")
    elif result.status == "event":
        lines.append(result.message)
    return lines


def put_title(fig, ax, owned, result, text, pad=6.0) -> None:
    """The title in red and bold for a diverged run: the figure's suptitle if we own the
    figure, else the axes' title (the caller's figure may have its own suptitle)."""
    color = _DIVERGED_COLOR if result.status == "diverged" else "black"
    weight = "bold" if result.status == "diverged" else "normal"
    if owned:
        fig.suptitle(text, color=color, fontweight=weight, fontsize="medium")
    else:
        ax.set_title(text, color=color, fontweight=weight, fontsize="medium", pad=pad)


def _title_text(result, what: str = "") -> str:
    """A figure's title: validity, vehicle, scenario, model kind and what is shown."""
    lines = status_lines(result)
    run = [f"vehicle {result.vehicle.name}"]
    scenario = getattr(result.scenario, "name", None) if result.scenario is not None else None
    if scenario:
        run.append(f"scenario {scenario}")
    run.append(f"{result.model.kind} model")
    lines.append(", ".join(run))
    if what:
        lines.append(what[0].upper() + what[1:])
    return "\n".join(lines)


def _title(fig, axs, owned, result, what):
    put_title(fig, axs[0], owned, result, _title_text(result, what))

