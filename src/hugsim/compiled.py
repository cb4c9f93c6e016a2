"""The compiled simulation path: ``simulate(..., backend="compiled")``.

Packs the model, schedules and options into arrays, calls
:func:`hugsim.core.integrate.integrate_dp54` once, and turns its status codes into the same
:class:`~hugsim.results.SimResult` (and messages) as the scipy path.
"""

from __future__ import annotations

import math

import numpy as np

from .core import integrate as I
from .results import SimResult
from .simulate import guard_message

_TABLEAU = (I.DP_A, I.DP_B, I.DP_C, I.DP_E, I.DP_P)


def simulate_compiled(model, inputs, y0, cuts, grid, events, rtol, atol, max_step, guard,
                      scenario, method="RK45") -> SimResult:
    """Run the whole integration in compiled code (see :func:`hugsim.simulate`)."""
    inputs.check_limits(model)
    times, values, offsets, modes = inputs.pack()
    depth, surface = math.nan, False
    names = {}
    for ev in events:
        what, value = ev.hugsim_event
        names[what] = ev.__name__
        if what == "depth":
            depth = float(value)
        else:
            surface = True
    kind = model.kernel_kind
    out = np.full((grid.size, model.n_states), np.nan)
    y0 = np.asarray(y0, dtype=float)
    if method == "RK4":
        result = I.integrate_rk4(kind, y0, cuts, grid, times, values, offsets, modes,
                                 model.params, float(max_step), guard.max_speed_ms,
                                 guard.max_rate_rads, depth, surface, out)
    else:
        A, B, C, E, P = _TABLEAU
        result = I.integrate_dp54(kind, y0, cuts, grid, times, values, offsets, modes,
                                  model.params, rtol, atol, min(max_step, 1e300),
                                  guard.max_speed_ms, guard.max_rate_rads, depth, surface,
                                  A, B, C, E, P, out)
    (status, why, index, n_out, t_final, y_final, t_event, nfev, nsteps, nrejected,
     y_bad) = result
    run_status, message = run_outcome(status, why, n_out, t_final, t_event, y_bad,
                                      model.state_names, guard, names)
    event_times = {}
    if run_status == "event":
        event_times[names["depth" if why == I.EVENT_DEPTH else "surface"]] = [float(t_event)]
    t_out = grid[:n_out]
    return SimResult(
        t=t_out, states=out[:n_out], inputs=inputs.evaluate(t_out), model=model,
        status=run_status, message=message, t_final=float(t_final),
        x_final=np.array(y_final, dtype=float), event_times=event_times,
        solver=dict(method=method, backend="compiled", rtol=rtol, atol=atol, max_step=max_step,
                    nfev=int(nfev), njev=0, nlu=0, n_steps=int(nsteps),
                    n_rejected=int(nrejected), n_segments=int(cuts.size - 1)),
        scenario=scenario,
    )


def run_outcome(status, why, n_out, t_final, t_event, y_bad, state_names, guard,
                event_names) -> tuple[str, str]:
    """(status, message) of a compiled run from the kernel's codes, worded as the scipy
    path words them; ``event_names`` maps "depth"/"surface" to the events' names."""
    if status == I.RUN_COMPLETED:
        return "completed", "completed"
    if status == I.RUN_EVENT:
        name = event_names["depth" if why == I.EVENT_DEPTH else "surface"]
        return "event", f"stopped by event '{name}' at t = {t_event:.6g} s"
    reason = guard_message(state_names, guard, t_event, y_bad) or {
        I.WHY_STEP: "the step size fell below the spacing of floating-point numbers",
    }.get(why, "non-finite derivative or singular mass matrix M_RB + M_A")
    if n_out == 0:
        return "diverged", f"diverged: the initial state is invalid: {reason}"
    return "diverged", (f"diverged: {reason}; last valid state at t = {t_final:.6g} s "
                        "(output stops there)")
