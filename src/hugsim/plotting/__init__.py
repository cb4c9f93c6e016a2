"""Figures of simulation results (matplotlib), after Latifah et al. (2023), Figs. 2-5.

This subpackage is the only part of hugsim that imports matplotlib; ``import hugsim`` does
not load it. Import it when plotting::

    from hugsim.plotting import plot_side_view, save_figures
    fig = plot_side_view(result)                 # Fig. 5: depth against horizontal distance
    paths = save_figures(result, "figures/")     # all five figures as PNG files

    from hugsim.plotting import mission_figure
    fig = mission_figure(run_mission("hug-survey"))  # depth by phase and energy, per leg

See :mod:`hugsim.plotting.figures` and :mod:`hugsim.plotting.mission` for the functions.
"""

from .figures import (
    FIGURE_FILES,
    plot_attitude_and_inputs,
    plot_position,
    plot_side_view,
    plot_trajectory_3d,
    plot_velocities,
    save_figures,
)
from .mission import mission_figure, save_mission_figure

__all__ = [
    "FIGURE_FILES",
    "mission_figure",
    "plot_attitude_and_inputs",
    "plot_position",
    "plot_side_view",
    "plot_trajectory_3d",
    "plot_velocities",
    "save_figures",
    "save_mission_figure",
]
