"""Named records at the boundaries of the compiled kernels.

The kernels take and return these ``NamedTuple`` records instead of long positional
argument lists and result tuples; numba compiles them as (heterogeneous) named tuples,
with ``cache=True``, and reads their fields at no cost. The Python layer builds them once
per run (:mod:`hugsim.solve`).
"""

from typing import NamedTuple

import numpy as np


class Wrench(NamedTuple):
    """Generalized forces on the body axes: forces X, Y, Z [N] and moments K, M, N [N m]
    (Fossen's notation)."""

    X: float
    Y: float
    Z: float
    K: float
    M: float
    N: float


class Schedule(NamedTuple):
    """Input schedules packed for :func:`hugsim.core.schedule.evaluate_schedules`: channel
    c has knots ``times[offsets[c]:offsets[c + 1]]``, ``values[...]`` and interpolation
    ``modes[c]``."""

    times: np.ndarray  # float64
    values: np.ndarray  # float64
    offsets: np.ndarray  # int64, n_channels + 1
    modes: np.ndarray  # int64, n_channels


class Sea(NamedTuple):
    """The sea at the vehicle at one time and depth (:func:`hugsim.core.environment.sea_at`),
    looked up once per evaluation of the right-hand side and shared by every term that
    needs it: in-situ ``density`` [kg/m^3], ``temperature`` [deg C] and sea ``pressure``
    [Pa]; the ``current`` v_c (north, east, down) [m/s], its time rate dv_c/dt [m/s^2] and
    its vertical ``shear`` dv_c/dz [1/s]; ``tabulated``: False for the model's constant
    current (no rates). Plain numbers: passing it costs no reference counting."""

    density: float
    temperature: float
    pressure: float
    current: tuple[float, float, float]
    rate: tuple[float, float, float]
    shear: tuple[float, float, float]
    tabulated: bool


class Forcing(NamedTuple):
    """What acts on the vehicle from outside its state: the input schedules and the sea
    (the packed water of :func:`hugsim.core.environment.pack_water`)."""

    schedule: Schedule
    water: np.ndarray


class Span(NamedTuple):
    """Where a run restarts (``cuts``: 0, every schedule breakpoint inside the run, the end)
    and where it is sampled (``grid``, the output times) [s]."""

    cuts: np.ndarray
    grid: np.ndarray


class Tableau(NamedTuple):
    """An explicit Runge-Kutta method with a first-same-as-last evaluation, as data.

    ``s`` stages k_0 .. k_{s-1} (k_0 = f(t, y), k_i = f(t + c_i h, y + h sum_j a_ij k_j)),
    the step y_new = y + h sum_i b_i k_i, and the evaluation k_s = f(t + h, y_new), which is
    the next step's k_0. ``e`` (s + 1 weights) gives the error estimate h sum_i e_i k_i of
    an embedded pair of order ``error_order``; ``error_order = 0`` means a fixed-step
    method. The dense output on the step is y_old + h sum_c (K^T p)_c x^(c+1),
    x = (t - t_old) / h, with K the (s + 1) stages and ``p`` (s + 1, 4).
    """

    a: np.ndarray  # (s, s)
    b: np.ndarray  # (s,)
    c: np.ndarray  # (s,)
    e: np.ndarray  # (s + 1,)
    p: np.ndarray  # (s + 1, 4)
    error_order: int


class Scratch(NamedTuple):
    """The working arrays of one integration (:func:`hugsim.core.integrate.integrate`),
    allocated by its caller (:func:`hugsim.core.integrate.new_scratch`): the kernels
    allocate nothing (:mod:`hugsim.core.jit`). Every one is set before it is read, so a
    scratch can serve one run after another."""

    work: np.ndarray  # (N_WORK,): the right-hand side's caches and scratch (core.layout)
    inputs: np.ndarray  # (N_INPUTS,): the inputs at a stage
    stages: np.ndarray  # (s + 1, n): the stage derivatives k_0 .. k_s
    state: np.ndarray  # (n,): the state at the start of the step
    ends: np.ndarray  # (2, n): a stage's state, and the state at the step's end
    scale: np.ndarray  # (n,): the error scale atol + |y| rtol
    error: np.ndarray  # (n,): the scaled error estimate
    dense: np.ndarray  # (n, 4): the dense output's coefficients on the step
    probe: np.ndarray  # (n,): a state on the dense output (samples, events)
    outcome: np.ndarray  # (9,): an Outcome's numbers, for Python (integrate_fields)
    outcome_states: np.ndarray  # (2, n): an Outcome's y_final and y_bad, for Python


class StepControl(NamedTuple):
    """Step-size control: tolerances and the largest step [s] of an adaptive method, or the
    step [s] of a fixed-step one (each restart interval is divided into equal steps no
    longer than ``step``); the budget of step attempts (0: none); and the halt flag, an
    (1,) int64 array the caller may set while the kernel runs (HALT_* of
    :mod:`hugsim.core.integrate`), which the kernel reads every few steps."""

    rtol: float
    atol: float
    max_step: float
    step: float
    max_steps: int
    halt: np.ndarray


class Guard(NamedTuple):
    """The divergence guard: a run stops when the speed through the water exceeds
    ``max_speed`` [m/s] or an angular rate ``max_rate`` [rad/s] (and on non-finite states
    or the Euler-angle singularity)."""

    max_speed: float
    max_rate: float


class Stops(NamedTuple):
    """The built-in terminal events: the depth z [m] reached going down (NaN: none), and
    the surface reached from below."""

    depth: float
    surface: bool


class Outcome(NamedTuple):
    """How one integration ended (codes of :mod:`hugsim.core.integrate`).

    ``status``: RUN_COMPLETED, RUN_EVENT, RUN_DIVERGED or RUN_HALTED. ``reason``: the
    event (EVENT_DEPTH, EVENT_SURFACE), the divergence reason or why the run was halted
    (WHY_*). ``index``: the state
    that tripped the guard, or for WHY_RHS the right-hand side's status code; -1 if none.
    ``n_out``: output samples written. ``t_final``, ``y_final``: the last valid state (the
    event state after an event). ``t_event``: the event time, or for a divergence the end
    of the rejected step, whose state is ``y_bad``.
    """

    status: int
    reason: int
    index: int
    n_out: int
    t_final: float
    t_event: float
    nfev: int
    nsteps: int
    nrejected: int
    y_final: np.ndarray
    y_bad: np.ndarray


class Runs(NamedTuple):
    """The runs of :func:`hugsim.core.batch.integrate_many`: one packed parameter vector
    (R, N_PARAMS), one initial state (R, n_states) and one flag (R,) int64 (0: skip) per
    run."""

    params: np.ndarray
    y0: np.ndarray
    active: np.ndarray


class BatchResults(NamedTuple):
    """Per-run outputs of :func:`hugsim.core.batch.integrate_many`: the fields of
    :class:`Outcome` as arrays over runs (``y_final``, ``y_bad``: (R, n_states)), the
    trajectory metrics (R, N_METRICS), and the trajectories (R, n_grid, n_states), or
    (0, n_grid, n_states) to store none."""

    status: np.ndarray
    reason: np.ndarray
    index: np.ndarray
    n_out: np.ndarray
    t_final: np.ndarray
    t_event: np.ndarray
    nfev: np.ndarray
    nsteps: np.ndarray
    nrejected: np.ndarray
    y_final: np.ndarray
    y_bad: np.ndarray
    metrics: np.ndarray
    trajectories: np.ndarray


class BatchScratch(NamedTuple):
    """The working arrays of the B blocks of :func:`hugsim.core.batch.integrate_many`: the
    fields of :class:`Scratch` with a leading row dimension, ``samples`` (rows, n_grid, n),
    where a block's run writes its states when the trajectories are not stored, and
    ``spacing``: block b works in row ``spacing * b`` of each (rows = spacing B;
    :func:`hugsim.core.batch.new_batch_scratch`)."""

    work: np.ndarray
    inputs: np.ndarray
    stages: np.ndarray
    state: np.ndarray
    ends: np.ndarray
    scale: np.ndarray
    error: np.ndarray
    dense: np.ndarray
    probe: np.ndarray
    outcome: np.ndarray
    outcome_states: np.ndarray
    samples: np.ndarray
    spacing: int
