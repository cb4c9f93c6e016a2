"""Fly a mission: the legs' logic and autopilots at the mission's sample rate, the vehicle
with actuator dynamics and a free surface in between.

Every ``sample_s`` seconds the current leg looks at the state, decides its phase and its
commands, and says whether it is done; the commands are held (zero-order hold) while the
compiled integrator advances the model (:class:`hugsim.control.sampled.HoldStepper`). All
controller and mission state lives in the leg objects here, none in the ODE.

Glide legs fly the trimmed dive and climb set points open loop and switch between them at
the depth limits. The buoyancy pump needs time to turn the vehicle round, so a dive
inflects before the limit: when the depth it would still travel while the pump reverses
the net buoyancy, predicted from the current vertical speed and the pump's rate at that
depth, reaches the limit; what the prediction missed at one inflection corrects the next.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..control.autopilot import DepthAutopilot, HeadingAutopilot, SpeedAutopilot
from ..control.sampled import HoldStepper
from ..core import holds as H
from ..core import integrate as K
from ..core import transect as T
from ..core import yoyo as Y
from ..core.layout import N_INPUTS
from ..energy import CONSUMERS, energy_budget
from ..model import ACTUATOR_STATE_NAMES, GliderModel
from ..outcome import Outcome, StopReason
from ..results import SimResult
from .plan import LegPlan, MissionPlan, plan_mission
from .spec import GlideLeg, Mission, PropelledLeg, SurfaceLeg

PHASES = ("descent", "inflection", "ascent", "propelled", "surface", "drift")
FLY_ROWS = 20_000  # samples per compiled call of a leg (the output buffer's rows)
DEPTH_TOLERANCE_M = 1.0  # the hold and turn-round tolerances the leg reports check
SPEED_TOLERANCE = 0.05


class _State:
    """Named views of one state vector: the depth, the states of its rate (eq. 2), the
    horizontal position, the buoyancy actuator."""

    def __init__(self, model: GliderModel):
        names = model.state_names
        self.iz, self.iu = names.index("z"), names.index("u")
        # (phi, theta, psi, u, v, w) for eq. 2; states the model lacks are 0
        self.attitude_velocity = tuple(names.index(s) if s in names else None
                                       for s in ("phi", "theta", "psi", "u", "v", "w"))
        self.ix, self.iy = names.index("x"), (names.index("y") if "y" in names else None)
        self.ib = names.index("buoyancy_change_actual") if model.actuators else None

    def position(self, x) -> tuple[float, float]:
        return x[self.ix], (x[self.iy] if self.iy is not None else 0.0)


class _Leg:
    """One leg's logic: ``start(t, x)``, then ``step(t, x, dt) -> (commands, phase, done)``
    each sample; ``report()`` its checks after the run."""

    def __init__(self, plan: LegPlan, model: GliderModel, mission: Mission):
        self.plan, self.leg, self.model, self.mission = plan, plan.leg, model, mission
        self.s = _State(model)
        self.t0 = 0.0
        self.t_end: float | None = None  # set when the leg has been flown

    def start(self, t, x):
        self.t0 = t

    def compiled(self) -> bool:
        """Whether the leg can be flown by :meth:`fly`, a compiled loop of its samples."""
        return False

    def report(self) -> dict:
        return {}


class _Glide(_Leg):
    """Yo-yos: descent, a turn at the bottom (inflection), ascent, a turn at the top, ...

    ``yoyos`` dives each followed by a climb; the last climb ends the leg at
    ``top_depth_m``. A leg entered below its lower limit first climbs, and one entered
    while rising first turns down; those entry turns are the previous leg's doing, so they
    are neither checked nor learnt from.

    The decisions are :func:`hugsim.core.yoyo.glide_decide`, on the leg's state array;
    without a heading to steer, :meth:`fly` flies the whole leg in one compiled call.
    """

    def __init__(self, plan, model, mission):
        super().__init__(plan, model, mission)
        self.dive = _commands(plan.dive)
        self.climb = _commands(plan.climb)
        # a heading held in each direction by its own loop: the turn per unit of steering
        # (and for a roll mass even its sense) differs between dive and climb
        self.heading = None  # {climbing: its loop}
        if model.kind == "6dof" and self.leg.heading_deg is not None:
            steer = self.leg.steer_with
            self.heading = {False: HeadingAutopilot.for_operating_point(plan.dive, steer),
                            True: HeadingAutopilot.for_operating_point(plan.climb, steer)}
        lag, rate = model.actuator_dynamics()["buoyancy_change"]
        gp = np.zeros(Y.N_GLIDE_PARAMS)
        gp[Y.GP_BOTTOM], gp[Y.GP_TOP] = self._bottom(), self.leg.top_depth_m
        # beyond what the mission's samples can fly, any count is the same (and fits)
        gp[Y.GP_YOYOS] = min(self.leg.yoyos, math.ceil(mission.max_duration_s
                                                       / mission.sample_s) + 2)
        gp[Y.GP_DURATION] = math.nan if self.leg.duration_s is None else self.leg.duration_s
        # a climb that ends in the surface layer: floating counts as arrived
        gp[Y.GP_SURFACE_LAYER] = model.surfacing_depth_m
        gp[Y.GP_LAG], gp[Y.GP_RATE] = lag, rate
        gp[Y.GP_DIVE_B] = self.dive["buoyancy_change"]
        gp[Y.GP_CLIMB_B] = self.climb["buoyancy_change"]
        self.gp = gp
        self.idx = np.array([self.s.iz, self.s.ib] + [-1 if i is None else i
                                                      for i in self.s.attitude_velocity],
                            dtype=np.int64)
        self.gs = np.zeros(Y.N_GLIDE_STATE)
        self.turns = np.zeros((min(2 * self.leg.yoyos + 2, 64), 3))  # grown when full

    def start(self, t, x):
        super().start(t, x)
        for ap in (self.heading or {}).values():
            ap.reset()
        self.steering_climb = None
        gs = self.gs
        gs[:] = 0.0
        gs[Y.G_T0] = t
        z, rising = x[self.s.iz], Y.depth_rate(x, self.idx) < 0
        if z >= self._bottom():
            gs[Y.G_PHASE], gs[Y.G_TURNING] = Y.INFLECTION, Y.TURN_ENTRY_BOTTOM
        elif rising:
            gs[Y.G_PHASE], gs[Y.G_TURNING] = Y.INFLECTION, Y.TURN_ENTRY_TOP
        else:
            gs[Y.G_PHASE], gs[Y.G_TURNING] = Y.DESCENT, Y.TURN_NONE
        gs[Y.G_EXTREME] = z

    def _bottom(self) -> float:
        limit = self.leg.bottom_depth_m
        if self.leg.min_altitude_m is not None:
            limit = min(limit, self.mission.seafloor_depth_m - self.leg.min_altitude_m)
        return limit

    @property
    def phase(self) -> str:
        return PHASES[int(self.gs[Y.G_PHASE])]

    def compiled(self) -> bool:
        return self.heading is None  # a heading loop runs in Python

    def _room_for_a_turn(self):
        """Double the turns buffer if it is full (a decision records at most one turn)."""
        if int(self.gs[Y.G_N_TURNS]) == len(self.turns):
            self.turns = np.concatenate([self.turns, np.zeros_like(self.turns)])

    def step(self, t, x, dt):
        self._room_for_a_turn()
        climbing, done = Y.glide_decide(self.gs, self.gp, self.idx, self.turns, t, x,
                                        self.model.params, self.model.water)
        commands = self.climb if climbing else self.dive
        if self.heading is None or done:
            return commands, self.phase, done
        loop = self.heading[climbing]
        if climbing != self.steering_climb:  # the other loop takes over, afresh
            loop.reset()
            self.steering_climb = climbing
        steer = loop.command(math.radians(self.leg.heading_deg), x, dt)
        return {**commands, **steer}, self.phase, done

    def fly(self, t, x, dt, t_max, stepper, samples, number):
        """Fly the leg from (t, x) in compiled calls (:func:`hugsim.core.yoyo.fly_glide`;
        without a heading to steer, nothing in a sample needs Python); returns as
        :func:`_fly_compiled`."""
        model = self.model
        dive_u, climb_u = stepper.command_vector(self.dive), stepper.command_vector(self.climb)

        def call(x, t, hold, scratch, buffers):
            self._room_for_a_turn()
            leg = Y.GlideLeg(self.gs, self.gp, self.idx, self.turns, dive_u, climb_u)
            return Y.fly_glide(model.kernel_kind, model.params, model.water, leg, x, t, dt,
                               t_max, hold, scratch, buffers)
        return _fly_compiled(call, t, x, dt, t_max, stepper, samples, number)

    def report(self):
        turns = self.turns[:int(self.gs[Y.G_N_TURNS])]
        return {"turns": [{"at": "bottom" if kind == Y.AT_BOTTOM else "top",
                           "limit_m": float(limit), "reached_m": float(reached),
                           "error_m": float(reached - limit)}
                          for kind, limit, reached in turns],
                "yoyos_completed": int(self.gs[Y.G_YOYOS_DONE])}


class _Propelled(_Leg):
    def __init__(self, plan, model, mission):
        super().__init__(plan, model, mission)
        op = plan.level
        self.base = _commands(op)
        self.depth = DepthAutopilot.for_operating_point(op)
        self.speed = SpeedAutopilot.for_operating_point(op)
        self.heading = None
        if model.kind == "6dof" and self.leg.heading_deg is not None:
            self.heading = HeadingAutopilot.for_operating_point(op, self.leg.steer_with)
        self.samples: list[tuple[float, float, float]] = []  # (t, depth error, speed error)

    def start(self, t, x):
        super().start(t, x)
        self.distance = 0.0
        self.last_position = self.s.position(x)
        for ap in (self.depth, self.speed, self.heading):
            if ap is not None:
                ap.reset()

    def step(self, t, x, dt):
        p = self.s.position(x)  # the odometer: horizontal track since the leg's start
        self.distance += math.hypot(p[0] - self.last_position[0], p[1] - self.last_position[1])
        self.last_position = p
        leg, z = self.leg, x[self.s.iz]
        done = (leg.distance_m is not None and self.distance >= leg.distance_m) or \
            (leg.duration_s is not None and t - self.t0 >= leg.duration_s) or \
            (leg.min_altitude_m is not None
             and self.mission.seafloor_depth_m - z <= leg.min_altitude_m)
        commands = dict(self.base)
        commands.update(self.depth.command(leg.depth_m, x, dt))
        commands.update(self.speed.command(leg.speed_ms, x, dt))
        if self.heading is not None:
            commands.update(self.heading.command(math.radians(leg.heading_deg), x, dt))
        self.samples.append((t, x[self.s.iz] - leg.depth_m,
                             (x[self.s.iu] - leg.speed_ms) / leg.speed_ms))
        return commands, "propelled", done

    def compiled(self) -> bool:
        return self.heading is None  # a heading loop runs in Python

    def fly(self, t, x, dt, t_max, stepper, samples, number):
        """Fly the leg from (t, x) in compiled calls (:func:`hugsim.core.transect.fly_transect`,
        its autopilots' PIDs on arrays taken from and given back to the autopilot objects);
        returns as :func:`_fly_compiled`."""
        model, leg = self.model, self.leg
        names = model.input_names
        cascade = self.depth.pitch is not None
        # rows LOOP_DEPTH, LOOP_PITCH (a copy of the depth loop, unused, without a
        # cascade), LOOP_SPEED
        loops = [self.depth.pid, self.depth.pitch.pid if cascade else self.depth.pid,
                 self.speed.pid]
        gains, pids = (np.array(a) for a in zip(*(pid.arrays() for pid in loops), strict=True))
        tp = np.zeros(T.N_TRANSECT_PARAMS)
        none = math.nan
        tp[T.TP_DISTANCE] = none if leg.distance_m is None else leg.distance_m
        tp[T.TP_DURATION] = none if leg.duration_s is None else leg.duration_s
        tp[T.TP_MIN_ALTITUDE] = none if leg.min_altitude_m is None else leg.min_altitude_m
        tp[T.TP_SEAFLOOR] = self.mission.seafloor_depth_m
        tp[T.TP_DEPTH], tp[T.TP_SPEED], tp[T.TP_CASCADE] = leg.depth_m, leg.speed_ms, cascade
        ts = np.zeros(T.N_TRANSECT_STATE)
        ts[T.TS_DISTANCE], (ts[T.TS_LAST_X], ts[T.TS_LAST_Y]) = self.distance, self.last_position
        ts[T.TS_T0] = self.t0
        idx = np.array([self.s.ix, -1 if self.s.iy is None else self.s.iy, self.s.iz,
                        self.s.iu, self.depth.index,
                        self.depth.pitch.index if cascade else -1, self.speed.index,
                        names.index(self.depth.actuator), names.index("thrust")],
                       dtype=np.int64)
        report = np.empty((FLY_ROWS + 1, 3))
        transect = T.TransectLeg(ts, tp, idx, gains, pids, stepper.command_vector(self.base),
                                 np.zeros(N_INPUTS), report)

        def call(x, t, hold, scratch, buffers):
            ts[T.TS_N_REPORT] = 0
            found = T.fly_transect(model.kernel_kind, model.params, model.water, transect, x,
                                   t, dt, t_max, hold, scratch, buffers)
            self.samples.extend(map(tuple, report[:int(ts[T.TS_N_REPORT])].tolist()))
            return found
        try:
            return _fly_compiled(call, t, x, dt, t_max, stepper, samples, number)
        finally:  # the odometer and the controllers' state, back where Python reads them
            self.distance, self.last_position = float(ts[T.TS_DISTANCE]), (
                float(ts[T.TS_LAST_X]), float(ts[T.TS_LAST_Y]))
            self.depth.pid.set_state(pids[T.LOOP_DEPTH])
            if cascade:
                self.depth.pitch.pid.set_state(pids[T.LOOP_PITCH])
            self.speed.pid.set_state(pids[T.LOOP_SPEED])

    def report(self):
        """When the hold settled (depth within 1 m and speed within 5 % from then to the
        leg's end), and the largest errors after that."""
        if not self.samples:
            return {}
        t, dz, du = (np.array(c) for c in zip(*self.samples, strict=True))
        inside = (np.abs(dz) <= DEPTH_TOLERANCE_M) & (np.abs(du) <= SPEED_TOLERANCE)
        outside = np.flatnonzero(~inside)
        k = 0 if outside.size == 0 else outside[-1] + 1
        settled = k < t.size
        after = slice(k, None)
        return {"settled": bool(settled),
                "settled_after_s": float(t[k] - self.t0) if settled else None,
                "max_depth_error_after_settling_m": float(np.max(np.abs(dz[after])))
                if settled else None,
                "rms_depth_error_after_settling_m": float(np.sqrt(np.mean(dz[after] ** 2)))
                if settled else None,
                "max_speed_error_after_settling": float(np.max(np.abs(du[after])))
                if settled else None,
                "distance_m": self.distance}


class _Surface(_Leg):
    def start(self, t, x):
        super().start(t, x)
        self.t_surfaced = None

    def step(self, t, x, dt):
        if self.t_surfaced is None and x[self.s.iz] <= self.leg.surface_depth_m:
            self.t_surfaced = t
        if self.t_surfaced is None:
            return self.plan.commands, "ascent", False
        return self.plan.commands, "surface", t - self.t_surfaced >= self.leg.duration_s

    def report(self):
        return {"surfaced_at_s": self.t_surfaced}


class _Drift(_Leg):
    """Unpowered: thruster off, fins neutral, the bladder and the moving mass held where
    the previous leg left them (no pump energy), so the vehicle goes where its buoyancy
    takes it."""

    def start(self, t, x):
        super().start(t, x)
        self.z0 = x[self.s.iz]
        n = self.model.n_body_states
        held = dict(zip(ACTUATOR_STATE_NAMES, x[n:], strict=True))
        self.commands = dict(self.plan.commands)
        for name in ("buoyancy_change", "mass_shift"):
            self.commands[name] = float(held[f"{name}_actual"])

    def step(self, t, x, dt):
        leg, z = self.leg, x[self.s.iz]
        done = leg.duration_s is not None and t - self.t0 >= leg.duration_s
        if leg.depth_m is not None:
            done = done or (z - leg.depth_m) * (self.z0 - leg.depth_m) <= 0
        return self.commands, "drift", done


def _commands(op) -> dict[str, float]:
    return {name: float(v) for name, v in zip(op.model.input_names, op.u, strict=True)}


_LEGS = {GlideLeg: _Glide, PropelledLeg: _Propelled, SurfaceLeg: _Surface}


@dataclass
class MissionResult:
    """A flown mission: the run (with per-sample ``leg`` and ``phase``) and per-leg reports."""

    plan: MissionPlan
    result: SimResult
    leg: np.ndarray  # (n,) 1-based leg index of each sample
    phase: np.ndarray  # (n,) index into PHASES
    legs: list[dict]

    @property
    def mission(self) -> Mission:
        return self.plan.mission

    @property
    def phases(self) -> tuple[str, ...]:
        """The phase names that ``phase`` indexes (:data:`PHASES`)."""
        return PHASES

    def phase_names(self) -> np.ndarray:
        return np.array(PHASES)[self.phase]

    def summary(self) -> dict:
        out = self.result.summary()
        out["mission"] = self.mission.name
        out["legs"] = self.legs
        out["buoyancy_margin"] = self.buoyancy_margin()
        return out

    def buoyancy_margin(self) -> dict | None:
        """At the deepest point of the run: the net buoyancy [N] with the buoyancy engine
        fully out (positive: it can still climb) and fully in (negative: it can still
        dive), and the water's density there."""
        if not len(self.result.t):
            return None
        model = self.result.model
        z = float(np.max(self.result.state("z")))
        lo, hi = model.input_limits()["buoyancy_change"]
        return {"depth_m": z, "density_kgm3": model.density_at(z),
                "climb_N": model.net_buoyancy_N(z, hi), "dive_N": model.net_buoyancy_N(z, lo)}

    def report(self, extra_rows=()) -> str:
        """What ``hugsim mission`` prints (:func:`hugsim.mission.report.mission_report`)."""
        from .report import mission_report
        return mission_report(self, extra_rows)

    def write_files(self, directory: str | Path, *, figures: bool = True,
                    figure_format: str = "png", dpi: float | None = None) -> None:
        """Write the mission's files into ``directory``: ``run.nc``, ``run.csv`` (with the
        leg and phase of every sample), ``summary.json`` (with the legs' reports), the
        mission figure and the run's figures."""
        directory = Path(directory)
        self.result.write_files(directory, figures=False, summary=self.summary())
        if figures and len(self.result.t) > 1:
            from ..plotting import DEFAULT_DPI, save_figures
            from ..plotting.mission import MISSION_FIGURE_FILE, save_mission_figure
            dpi = dpi or DEFAULT_DPI
            save_mission_figure(self, directory / MISSION_FIGURE_FILE, fmt=figure_format,
                                dpi=dpi)
            save_figures(self.result, directory, fmt=figure_format, dpi=dpi)


def run_mission(mission: Mission | str, *, plan: MissionPlan | None = None,
                rtol: float = 1e-6, atol: float = 1e-9,
                backend: str = "compiled") -> MissionResult:
    """Fly a mission (a :class:`Mission`, a built-in name or a TOML path).

    The vehicle flies with actuator dynamics and a free surface
    (``GliderModel(actuators=True, free_surface=True)``) in the mission's current; the
    set points (trims through the water) come from
    :func:`~hugsim.mission.plan.plan_mission`. The run stops at the end of the last leg,
    at ``max_duration_s`` (status "event", message saying so) or on divergence.
    ``backend`` is that of :class:`~hugsim.control.sampled.HoldStepper` ("compiled", or
    "scipy" for scipy's RK45 on each hold interval: slower, for cross-checks).
    """
    plan = plan or plan_mission(mission)
    mission = plan.mission
    trim_model = plan.model
    model = GliderModel(trim_model.vehicle, trim_model.kind, actuators=True, free_surface=True,
                        current_ms=mission.current_ms, environment=trim_model.environment,
                        gravity_ms2=trim_model.gravity_ms2)
    stepper = HoldStepper(model, rtol=rtol, atol=atol, backend=backend)
    names = model.state_names
    body = np.zeros(model.n_body_states)
    body[names.index("z")] = mission.initial.depth_m
    body[names.index("u")] = mission.initial.speed_ms
    if "psi" in names:
        body[names.index("psi")] = math.radians(mission.initial.heading_deg)
    x = model.initial_state(body)
    dt = mission.sample_s
    legs = [_LEGS.get(type(lp.leg), _Drift)(lp, model, mission) for lp in plan.legs]
    samples = _Samples()
    t, outcome = 0.0, None
    for k, leg in enumerate(legs):
        leg.start(t, x)
        if backend == "compiled" and leg.compiled():
            t, x, outcome = leg.fly(t, x, dt, mission.max_duration_s, stepper, samples, k + 1)
        else:
            t, x, outcome = _fly_in_python(leg, t, x, dt, mission.max_duration_s, stepper,
                                           samples, k + 1)
        leg.t_end = t
        if outcome is not None:
            outcome = (dataclasses.replace(outcome, detail=(
                f"stopped at max_duration_s = {mission.max_duration_s:g} s in "
                f"{plan.legs[k].label}")) if outcome.reason is StopReason.TIME_LIMIT else
                dataclasses.replace(outcome, where=plan.legs[k].label))
            break
    outcome = outcome or Outcome.completed(t)
    if not outcome.diverged:  # the final state, under the last commands
        samples.add(t, x, samples.us[-1] if samples.us else np.zeros(model.n_inputs),
                    samples.leg[-1] if samples.leg else 1,
                    samples.phase[-1] if samples.phase else 0)
    ts, xs, us = samples.ts, samples.xs, samples.us
    leg_arr, phase_arr = np.array(samples.leg, dtype=int), np.array(samples.phase, dtype=int)
    result = SimResult(
        t=np.array(ts), states=np.array(xs).reshape(len(ts), model.n_states),
        inputs=np.array(us).reshape(len(ts), model.n_inputs), model=model,
        outcome=outcome, t_final=float(t), x_final=np.array(x), scenario=mission,
        place=mission.place,
        solver=dict(method="RK45", backend=backend, rtol=rtol, atol=atol,
                    sample_s=dt, controller="mission legs, zero-order hold"),
        extra_variables={
            "leg": (leg_arr.astype(np.int32), {"long_name": "mission leg (1-based)",
                                               "hugsim_kind": "mission", "units": "1",
                                               "coverage_content_type":
                                                   "auxiliaryInformation"}),
            "phase": (phase_arr.astype(np.int8), {
                "long_name": "mission phase", "hugsim_kind": "mission",
                "coverage_content_type": "thematicClassification",
                "flag_values": np.arange(len(PHASES), dtype=np.int8),
                "flag_meanings": " ".join(PHASES)}),
        })
    return MissionResult(plan, result, leg_arr, phase_arr,
                         _leg_reports(legs, plan, result, leg_arr))


class _Samples:
    """The mission's samples as they are flown: time, state, commands, leg, phase."""

    def __init__(self):
        self.ts, self.xs, self.us, self.leg, self.phase = [], [], [], [], []

    def add(self, t, x, u, leg, phase):
        self.ts.append(t)
        self.xs.append(x)
        self.us.append(u)
        self.leg.append(leg)
        self.phase.append(phase)

    def extend(self, ts, xs, us, leg, phases):
        """Rows of buffers that will be written again: copied."""
        self.ts.extend(ts.tolist())
        self.xs.extend(xs.copy())
        self.us.extend(us.copy())
        self.leg.extend([leg] * len(ts))
        self.phase.extend(phases.astype(int).tolist())


def _fly_compiled(call, t, x, dt, t_max, stepper, samples, number):
    """Fly a leg by a compiled loop of samples and holds (``call``: a leg's ``fly_*``
    kernel on (x, t) and the buffers), its samples into ``samples`` as leg ``number``, in
    calls of up to FLY_ROWS samples. Returns (t, x, None) at the leg's end, else the time
    limit's or the divergence's Outcome in place of None."""
    n = stepper.model.n_states
    hold, scratch = stepper.kernel_hold()
    x = np.array(x, dtype=float)  # advanced in place
    size = min(FLY_ROWS, max(1, math.ceil((t_max - t) / dt) + 1))
    buffers = H.Samples(np.empty(size), np.empty((size, n)), np.empty((size, N_INPUTS)),
                        np.empty(size))
    while True:
        rows, how, t = call(x, t, hold, scratch, buffers)
        samples.extend(buffers.t[:rows], buffers.x[:rows], buffers.u[:rows], number,
                       buffers.phase[:rows])
        if how == H.FLY_FULL:
            continue
        if how == H.FLY_DONE:
            return t, x, None
        if how == H.FLY_TIME_LIMIT:
            return t, x, Outcome(StopReason.TIME_LIMIT, t, t)
        return t, x, stepper.failure(K.outcome_from_fields(scratch), t)


def _fly_in_python(leg, t, x, dt, t_max, stepper, samples, number):
    """Fly ``leg`` from (t, x), its logic in Python each sample and each hold one compiled
    call; returns as :meth:`_Glide.fly`."""
    while True:
        commands, phase, done = leg.step(t, x, dt)
        if done:
            return t, x, None
        if t >= t_max:
            return t, x, Outcome(StopReason.TIME_LIMIT, t, t)
        u = stepper.command_vector(commands)
        samples.add(t, x, u, number, PHASES.index(phase))
        x_new, failure = stepper.advance(t, x, u, dt)
        if failure is not None:
            return t, x, failure
        x, t = x_new, t + dt


def _leg_reports(legs, plan, result, leg_arr) -> list[dict]:
    """Each leg's times, energy per consumer, horizontal track and cost of transport, and
    its own checks."""
    budget = energy_budget(result) if result.t.size > 1 else None
    track = result.outputs()["horizontal_distance"]
    out = []
    for k, (leg, lp) in enumerate(zip(legs, plan.legs, strict=True)):
        if leg.t_end is None:  # the run stopped before this leg
            break
        rows = np.flatnonzero(leg_arr == k + 1)
        entry = {"leg": k + 1, "label": lp.label, "mode": lp.leg.mode,
                 "start_s": leg.t0, "end_s": leg.t_end}
        if budget is not None and rows.size:
            a, b = rows[0], min(rows[-1] + 1, result.t.size - 1)
            entry["energy_J"] = {c: float(budget.cumulative[c][b] - budget.cumulative[c][a])
                                 for c in CONSUMERS}
            entry["total_energy_J"] = float(sum(entry["energy_J"].values()))
            entry["track_m"] = float(track[b] - track[a])
            entry["cost_of_transport_J_per_m"] = (entry["total_energy_J"] / entry["track_m"]
                                                  if entry["track_m"] > 0 else math.inf)
        entry.update(leg.report())
        out.append(entry)
    return out
