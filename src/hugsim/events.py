"""Terminal events of a run: the built-in :func:`depth_reached` and :func:`surfaced`
(which both integration paths and the ensembles locate), and :func:`bind_event`.

Any callable ``g(t, x)`` with optional ``terminal`` and ``direction`` attributes (as for
``scipy.integrate.solve_ivp``) is an event on the scipy path; the compiled path and the
ensembles take only the built-in ones.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

from .errors import UserError


class _BuiltinEvent:
    """A terminal event that a run binds to its model (:func:`bind_event`); unbound it
    only says so. A plain object, so that problems holding it pickle (ensembles)."""

    terminal = True

    def __init__(self, name: str, direction: float, spec: tuple):
        self.__name__, self.direction, self.hugsim_event = name, direction, spec

    def __call__(self, t, x):
        raise TypeError("depth_reached() and surfaced() describe events for simulate() and "
                        "simulate_many(), which bind them to the model; to use one "
                        "elsewhere, bind it: hugsim.events.bind_event(event, model)")

    def __repr__(self) -> str:
        return f"<event {self.__name__!r}>"


def depth_reached(depth_m: float) -> Callable:
    """Terminal event: the depth z [m, positive down] reaches ``depth_m`` going down."""
    if isinstance(depth_m, bool) or not (isinstance(depth_m, (int, float))
                                         and math.isfinite(depth_m)):
        raise UserError(f"depth_reached: depth_m = {depth_m!r} must be a finite number [m]")
    return _BuiltinEvent(f"depth {depth_m:.10g} m reached", 1.0, ("depth", float(depth_m)))


def surfaced() -> Callable:
    """Terminal event: the vehicle reaches the surface from below. Without a free surface
    that is its centre rising through z = 0; with one (``free_surface=True``), the top
    of the hull breaking the surface, z = diameter / 2, where the buoyancy starts to
    fall (so that a buoyant vehicle, which floats with its centre below z = 0, fires it)."""
    return _BuiltinEvent("surfaced", -1.0, ("surface", None))


def bind_event(event: Callable, model) -> Callable:
    """``event`` as a function g(t, x) of ``model``'s state (a root g = 0 is the event):
    the built-in events read the model's depth and surface level; any other callable is
    returned as it is."""
    spec = getattr(event, "hugsim_event", None)
    if spec is None:
        return event
    iz = model.state_names.index("z")
    level = float(spec[1]) if spec[0] == "depth" else model.surfacing_depth_m

    def bound(t, x):
        return x[iz] - level
    bound.terminal, bound.direction, bound.__name__ = (event.terminal, event.direction,
                                                       event.__name__)
    bound.hugsim_event = spec
    return bound


def builtin_stops(events: Sequence[Callable]) -> tuple[float, bool, dict[str, str]] | None:
    """The built-in events as (depth [m] or NaN, surface, {"depth"/"surface": name}), or
    None if ``events`` holds any other event (then only the scipy path can run them).
    At most one depth event is allowed."""
    depth, surface, names = math.nan, False, {}
    for ev in events:
        spec = getattr(ev, "hugsim_event", None)
        if spec is None:
            return None
        names[spec[0]] = ev.__name__
        if spec[0] == "depth":
            if depth == depth:
                raise UserError("events: at most one depth_reached event per run")
            depth = float(spec[1])
        else:
            surface = True
    return depth, surface, names


__all__ = ["bind_event", "builtin_stops", "depth_reached", "surfaced"]
