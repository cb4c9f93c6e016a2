"""What every hugsim figure shares: journal widths, font sizes, layout in inches, file
formats, the pitch wrapping, and the notes (current, title) drawn on them.

The figures are drawn at the width of a journal column (:data:`SINGLE_COLUMN_IN`) or of a
full page (:data:`DOUBLE_COLUMN_IN`), with every text at least :data:`MIN_FONT_PT` points at
that width, so that they are printed at 100 % and stay legible. The font sizes are set on
the figure's own artists (and in a :func:`style` context while drawing and saving), never
in matplotlib's global ``rcParams``.
"""

from __future__ import annotations

import math
import textwrap
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import matplotlib as mpl
import numpy as np
from matplotlib.figure import Figure

from .._version import __version__
from ..errors import UserError
from ..outputs import FIGURE_DPI, FIGURE_FORMATS

__all__ = [
    "CREATOR",
    "DEFAULT_DPI",
    "DOUBLE_COLUMN_IN",
    "FORMATS",
    "MIN_FONT_PT",
    "SINGLE_COLUMN_IN",
    "check_format",
    "current_note",
    "full_turns",
    "wrap_degrees",
]

#: The creator every hugsim figure file names in its metadata.
CREATOR = "hugsim figure"
#: Width of a single journal column [in] (Elsevier 90 mm, IEEE 3.5 in, AGU 3.6 in).
SINGLE_COLUMN_IN = 3.5
#: Width of a full-page (two-column) figure [in] (Elsevier 190 mm, IEEE 7.16 in).
DOUBLE_COLUMN_IN = 7.2
#: The smallest text of any figure [pt], at its stated width (journals ask for 6-8 pt).
MIN_FONT_PT = 7.0
#: Axis labels and titles [pt].
LABEL_PT = 8.0
# the file formats and the default resolution live with the other output choices (the
# command line offers them without importing matplotlib)
FORMATS, DEFAULT_DPI = FIGURE_FORMATS, FIGURE_DPI

_RC = {
    "font.size": LABEL_PT,
    "axes.labelsize": LABEL_PT,
    "axes.titlesize": LABEL_PT,
    "figure.titlesize": LABEL_PT,
    "xtick.labelsize": MIN_FONT_PT,
    "ytick.labelsize": MIN_FONT_PT,
    "legend.fontsize": MIN_FONT_PT,
    "legend.title_fontsize": MIN_FONT_PT,
    "axes.linewidth": 0.6,
    "grid.linewidth": 0.4,
    "lines.linewidth": 1.0,
    "xtick.major.width": 0.6,
    "ytick.major.width": 0.6,
    "pdf.fonttype": 42,  # TrueType in the PDF: editable text, as journals ask (not Type 3)
    "figure.dpi": 100.0,
}


@contextmanager
def style():
    """Font sizes and line widths of the figures, for the drawing and saving inside it."""
    with mpl.rc_context(_RC):
        yield


def legible(axes) -> None:
    """Fix the tick labels' size on the axes themselves: ticks are made lazily, when the
    figure is drawn, which for a pyplot figure happens outside :func:`style`."""
    for ax in axes:
        ax.tick_params(labelsize=MIN_FONT_PT)
        axes = [ax.xaxis, ax.yaxis] + ([ax.zaxis] if ax.name == "3d" else [])
        for axis in axes:
            axis.offsetText.set_fontsize(MIN_FONT_PT)


def check_format(fmt: str) -> str:
    """The file format in lower case, or a UserError naming it and the allowed ones."""
    name = fmt.lower() if isinstance(fmt, str) else fmt
    if name not in FORMATS:
        raise UserError(f"fmt = {fmt!r} is not a figure format; allowed: {', '.join(FORMATS)}")
    return name


def check_dpi(dpi) -> float:
    """The resolution as a float, or a UserError if it is not a positive number."""
    if isinstance(dpi, bool) or not isinstance(dpi, int | float) or not math.isfinite(dpi) \
            or dpi <= 0:
        raise UserError(f"dpi = {dpi!r} must be a positive number of dots per inch")
    return float(dpi)


def write_figure(draw, path: Path, fmt: str, dpi: float) -> Path:
    """Draw a bare figure with ``draw(fig)`` and write it to ``path`` in ``fmt``, both
    under :func:`style` (which also sets the PDF font type), with :data:`CREATOR` in the
    file's metadata (who made it, for its readers). The figure is rendered by
    the Agg canvas (no pyplot, no interactive backend) and cleared afterwards."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig = Figure()
    FigureCanvasAgg(fig)
    key = "Software" if fmt == "png" else "Creator"
    try:
        with style():
            draw(fig)
            fig.savefig(path, dpi=dpi, format=fmt,
                        metadata={key: f"{CREATOR} ({__version__})"})
    finally:
        fig.clear()
    return path


# ----------------------------------------------------------------------------- layout


@dataclass(frozen=True)
class Grid:
    """A grid of panels laid out in inches (no layout engine: it would draw each figure
    twice to measure it, the larger part of the time of writing the files).

    ``left``/``right``/``bottom`` are the margins, ``vgap``/``hgap`` the space between
    rows/columns (room for the tick labels and axis labels of each panel), ``top`` the
    space above the panels that is not title (leg labels, say).
    """

    nrows: int
    ncols: int = 1
    width: float = SINGLE_COLUMN_IN
    panel_h: float = 1.05
    left: float = 0.8
    right: float = 0.12
    bottom: float = 0.4
    vgap: float = 0.46
    hgap: float = 0.85
    top: float = 0.1

    @property
    def panel_w(self) -> float:
        return (self.width - self.left - self.right - (self.ncols - 1) * self.hgap) / self.ncols

    def apply(self, fig: Figure, title_lines: int) -> None:
        """Size ``fig`` to the grid with ``title_lines`` of title, and place the panels."""
        top = self.top + title_height(title_lines)
        height = self.bottom + self.nrows * self.panel_h + (self.nrows - 1) * self.vgap + top
        fig.set_size_inches(self.width, height)
        fig.subplots_adjust(left=self.left / self.width, right=1 - self.right / self.width,
                            bottom=self.bottom / height, top=1 - top / height,
                            hspace=self.vgap / self.panel_h,
                            wspace=self.hgap / max(self.panel_w, 1e-3))


def title_height(lines: int) -> float:
    """Inches taken by a suptitle of ``lines`` lines (and the space under it)."""
    return 0.08 + lines * LABEL_PT * 1.25 / 72.0 if lines else 0.0


def text_width(text: str, size: float = LABEL_PT) -> float:
    """Width of one line of ``text`` in the default font [in] (no renderer needed)."""
    from matplotlib.font_manager import FontProperties
    from matplotlib.textpath import TextToPath

    width, _, _ = TextToPath().get_text_width_height_descent(text, FontProperties(size=size),
                                                             ismath=False)
    return width / 72.0


def wrap_lines(lines: list[str], width_in: float, size: float = LABEL_PT) -> list[str]:
    """``lines`` broken at spaces so that none is wider than ``width_in``."""
    out = []
    for line in lines:
        n = len(line)
        # shorten the wrap width until the widest piece fits (the font is proportional)
        while n > 10 and max(text_width(p, size) for p in textwrap.wrap(line, n)) > width_in:
            n -= 2
        out.extend(textwrap.wrap(line, n) or [""])
    return out


# ---------------------------------------------------------------------- angles, current


def wrap_degrees(angle_deg):
    """Angles wrapped to (-180, 180] degrees (190 -> -170, -180 -> 180, 540 -> 180).

    Parameters
    ----------
    angle_deg : float or array_like
        Angles in degrees, any range (an unwrapped pitch that looped).

    Returns
    -------
    float or numpy.ndarray
        The same angles in (-180, 180].
    """
    a = np.asarray(angle_deg, dtype=float)
    wrapped = 180.0 - np.mod(180.0 - a, 360.0)
    return float(wrapped) if wrapped.ndim == 0 else wrapped


def full_turns(angle_deg) -> int:
    """Signed number of full 360-degree turns away from the first angle, at the most: the
    loops a pitch angle made (negative: nose down). An oscillation that crosses +-180
    without a full turn is 0."""
    a = np.asarray(angle_deg, dtype=float)
    a = a[np.isfinite(a)]
    if a.size == 0:
        return 0
    excursion = a - a[0]
    k = int(np.argmax(np.abs(excursion)))
    return int(math.copysign(abs(excursion[k]) // 360.0, excursion[k]))


def wrapped_line(t, angle_deg):
    """(t, wrapped angle) with a NaN sample between two samples across the +-180 seam, so
    that the line is broken there instead of drawn across the panel."""
    t = np.asarray(t, dtype=float)
    w = wrap_degrees(np.asarray(angle_deg, dtype=float))
    if w.size < 2:
        return t, np.atleast_1d(w)
    jumps = np.flatnonzero(np.abs(np.diff(w)) > 180.0) + 1
    mid = 0.5 * (t[jumps - 1] + t[jumps])
    return np.insert(t, jumps, mid), np.insert(w, jumps, np.nan)


def applied_current(model):
    """The current a run was in: (north, east, down) [m/s] at the surface at t = 0, and
    whether it comes from a table (over depth and/or time); None without a current."""
    table = getattr(model.environment, "current", None)
    if table is not None:
        return tuple(float(c) for c in table.at(0.0, table.depth_m[0])), table
    constant = tuple(float(c) for c in model.current_ms)
    return (constant, None) if any(constant) else None


def current_note(model) -> str | None:
    """A one-line description of the current applied to ``model``, or None.

    E.g. ``"current: 0.1 m/s north, 0.05 m/s east (constant)"`` or ``"current: table over
    depth (subtropical.csv), at the surface 0.2 m/s north"``.
    """
    found = applied_current(model)
    if found is None:
        return None
    (north, east, down), table = found
    parts = [f"{abs(v):.3g} m/s {pos if v > 0 else neg}"
             for v, pos, neg in ((north, "north", "south"), (east, "east", "west"),
                                 (down, "down", "up")) if v != 0]
    speed = ", ".join(parts) or "0 m/s"
    if table is None:
        return f"current: {speed} (constant)"
    over = [name for name, knots in (("depth", table.depth_m), ("time", table.times_s))
            if len(knots) > 1]
    kind = f"table over {' and '.join(over)}" if over else "uniform table"
    source = "" if table.source == "inline table" else f" ({Path(table.source).name})"
    at = "at the surface at t = 0" if "time" in over else "at the surface"
    return f"current: {kind}{source}, {at} {speed}"


def nice_factor(minimum: float) -> float:
    """The smallest of ..., 0.5, 1, 2, 3, 5, 10, 20, ... that is at least ``minimum``."""
    exponent = math.floor(math.log10(minimum))
    for mantissa in (1.0, 2.0, 3.0, 5.0, 10.0):
        value = mantissa * 10.0 ** exponent
        if value >= minimum * (1 - 1e-12):
            return value
    return 10.0 ** (exponent + 1)
