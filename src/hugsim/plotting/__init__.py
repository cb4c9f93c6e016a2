"""Figures of simulation results (matplotlib), after Latifah et al. (2023), Figs. 2-5.

This subpackage is the only part of hugsim that imports matplotlib; ``import hugsim`` does
not load it. Import it when plotting::

    from hugsim.plotting import plot_side_view, save_figures
    fig = plot_side_view(result)                 # Fig. 5: depth against horizontal distance
    paths = save_figures(result, "figures/")     # all five figures as PNG files
    paths = save_figures(result, "figures/", fmt="pdf")   # ... or PDF (or SVG)

    from hugsim.plotting import mission_figure
    fig = mission_figure(run_mission("hug-survey"))  # depth by phase and energy, per leg

    from hugsim.plotting import save_sweep_figure, sweep_figure
    fig = sweep_figure(ds)                        # an ensemble: each metric against each
    path = save_sweep_figure(ds, "figures/")      # varied parameter; figures/sweep.png

The figures are drawn for a journal: one column (:data:`SINGLE_COLUMN_IN`) or a page
(:data:`DOUBLE_COLUMN_IN`) wide, every text at least :data:`MIN_FONT_PT` at that width.
See :mod:`hugsim.plotting.figures`, :mod:`hugsim.plotting.mission` and
:mod:`hugsim.plotting.sweep` for the functions,
:mod:`hugsim.plotting.style` for what they share.
"""

from .figures import (
    FIGURE_FILES,
    PAPER_SCENARIOS,
    plot_attitude_and_inputs,
    plot_position,
    plot_side_view,
    plot_trajectory_3d,
    plot_velocities,
    save_figures,
)
from .mission import mission_figure, save_mission_figure
from .style import (
    DEFAULT_DPI,
    DOUBLE_COLUMN_IN,
    FORMATS,
    MIN_FONT_PT,
    SINGLE_COLUMN_IN,
    wrap_degrees,
)
from .sweep import save_sweep_figure, sweep_figure

__all__ = [
    "DEFAULT_DPI",
    "DOUBLE_COLUMN_IN",
    "FIGURE_FILES",
    "FORMATS",
    "MIN_FONT_PT",
    "PAPER_SCENARIOS",
    "SINGLE_COLUMN_IN",
    "mission_figure",
    "plot_attitude_and_inputs",
    "plot_position",
    "plot_side_view",
    "plot_trajectory_3d",
    "plot_velocities",
    "save_figures",
    "save_mission_figure",
    "save_sweep_figure",
    "sweep_figure",
    "wrap_degrees",
]
