"""Operating points: steady flight found by solving f(x, u) = 0 for chosen unknowns.

In the spirit of python-control's ``find_operating_point``: some states and inputs are
free, the others fixed, and the equations are the derivatives that must vanish (by default
the body velocities and the roll and pitch rates: positions and heading may change at
steady flight) plus named output constraints (speed, flight-path angle, angle of attack,
turn rate). Solved by Levenberg-Marquardt (``scipy.optimize.least_squares``); a solution
whose residual is not zero, or whose inputs leave the vehicle's limits, raises
:class:`TrimError` saying which limit and by how much.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares, minimize_scalar

from ..core.rhs import hydrodynamic_forces
from ..errors import UserError
from ..inputs import Inputs
from ..model import GliderModel
from ..outputs import write_file
from ..params.vehicle import INPUT_LIMIT_FIELDS

STEADY_STATES = ("u", "v", "w", "p", "q", "r", "phi", "theta")
OUTPUT_NAMES = ("speed", "angle_of_attack", "flight_path_angle", "turn_rate")
#: The kind of file :meth:`OperatingPoint.save` writes (:func:`hugsim.outputs.result_file`).
TRIM_POINT_FILE = "trim point (JSON)"
_UNITS = {"speed": "m/s", "angle_of_attack": "rad", "flight_path_angle": "rad",
          "turn_rate": "rad/s"}


class TrimError(UserError):
    """No operating point: infeasible request or no convergence. The message says why."""


def _outputs(model: GliderModel, x: np.ndarray, dx: np.ndarray) -> dict[str, float]:
    """Speed, angles and turn rate through the water (a current only carries the
    vehicle along: the position rates less the current)."""
    s = dict(zip(model.state_names, x, strict=True))
    d = dict(zip(model.state_names, dx, strict=True))
    u, v, w = s["u"], s.get("v", 0.0), s["w"]
    c_n, c_e, c_d = model.current_at(0.0, s["z"])
    speed = math.sqrt(u * u + v * v + w * w)
    return {
        "speed": speed,
        "angle_of_attack": math.atan2(w, u),
        "sideslip": math.asin(v / speed) if speed > 0 else 0.0,  # as core.lift_drag
        "flight_path_angle": math.atan2(-(d["z"] - c_d),
                                        math.hypot(d["x"] - c_n, d.get("y", 0.0) - c_e)),
        "turn_rate": d.get("psi", 0.0),
    }


@dataclass(frozen=True)
class OperatingPoint:
    """A steady flight condition (x, u) of a model, with the residual of its equations."""

    model: GliderModel
    x: np.ndarray
    u: np.ndarray
    residual: np.ndarray
    kind: str = "custom"
    description: str = ""
    unknowns: tuple[str, ...] = field(default_factory=tuple)

    @property
    def residual_norm(self) -> float:
        """Largest absolute residual of the trim equations (SI units)."""
        return float(np.max(np.abs(self.residual))) if self.residual.size else 0.0

    def state(self, name: str) -> float:
        return float(self.x[self.model.state_names.index(name)])

    def input(self, name: str) -> float:
        return float(self.u[self.model.input_names.index(name)])

    def derivative(self) -> np.ndarray:
        return self.model.dynamics(0.0, self.x, self.u)

    def outputs(self) -> dict[str, float]:
        """Speed [m/s], angle of attack, flight-path angle [rad], turn rate [rad/s], all
        through the water."""
        return _outputs(self.model, self.x, self.derivative())

    def inputs(self) -> Inputs:
        """The operating point's inputs as constant schedules (for ``simulate``)."""
        return Inputs({n: float(v) for n, v in zip(self.model.input_names, self.u,
                                                    strict=True)})

    def summary(self) -> dict:
        """JSON-ready description with angles in degrees (named so)."""
        out = self.outputs()
        states = {}
        for name, unit, value in zip(self.model.state_names, self.model.state_units, self.x,
                                     strict=True):
            if unit in ("rad", "rad/s"):
                states[f"{name}_{'deg' if unit == 'rad' else 'degs'}"] = math.degrees(value)
            elif unit == "1":
                states[name] = float(value)
            else:
                states[f"{name}_{unit.replace('/', '')}"] = float(value)
        inputs = {}
        for name, unit, value in zip(self.model.input_names, self.model.input_units, self.u,
                                     strict=True):
            key = f"{name}_deg" if unit == "rad" else f"{name}_{unit}" if unit != "1" else name
            inputs[key] = math.degrees(value) if unit == "rad" else float(value)
        return {
            "kind": self.kind, "description": self.description,
            "vehicle": self.model.vehicle.name, "model": self.model.kind,
            "speed_ms": out["speed"],
            "angle_of_attack_deg": math.degrees(out["angle_of_attack"]),
            "sideslip_deg": math.degrees(out["sideslip"]),
            "flight_path_angle_deg": math.degrees(out["flight_path_angle"]),
            "turn_rate_degs": math.degrees(out["turn_rate"]),
            "net_ballast_kg": -self.input("buoyancy_change") / self.model.vehicle.environment
            .gravity_ms2,
            "states": states, "inputs": inputs, "residual_norm": self.residual_norm,
        }

    def save(self, path: str | Path, *, force: bool = False) -> Path:
        """Write :meth:`summary` as JSON. An existing file is replaced only if hugsim
        wrote it as a trim point and nobody changed it since, or with ``force``; the file
        appears whole or not at all (:func:`hugsim.outputs.result_file`)."""
        return write_file(path, json.dumps(self.summary(), indent=2) + "\n",
                          kind=TRIM_POINT_FILE, force=force)

    def report(self) -> str:
        """The point in a few lines (what ``hugsim trim`` prints); solver zeros
        (|v| < 1e-12) and -0 print as 0."""
        def clean(value):
            return 0.0 if abs(value) < 1e-12 else value

        s = {k: clean(v) if isinstance(v, float) and k != "residual_norm" else v
             for k, v in self.summary().items()}
        for key in ("states", "inputs"):
            s[key] = {k: clean(v) for k, v in s[key].items()}
        return "\n".join([
            f"operating point: {s['description']} ({s['vehicle']}, {s['model']} model)",
            f"  speed {s['speed_ms']:.6g} m/s, angle of attack {s['angle_of_attack_deg']:.6g} "
            + (f"deg, sideslip {s['sideslip_deg']:.6g} " if self.model.kind == "6dof" else "")
            + f"deg, flight-path angle {s['flight_path_angle_deg']:.6g} deg, turn rate "
            f"{s['turn_rate_degs']:.6g} deg/s",
            "  states: " + ", ".join(f"{k} = {v:.6g}" for k, v in s["states"].items()),
            "  inputs: " + ", ".join(f"{k} = {v:.6g}" for k, v in s["inputs"].items()),
            f"  net ballast {1000 * s['net_ballast_kg']:.6g} g; residual "
            f"{s['residual_norm']:.3g}"])

    def linearize(self, **kwargs):
        """The linear model about this point (see :func:`hugsim.analysis.linearize`)."""
        from .linearize import linearize
        return linearize(self, **kwargs)


def find_operating_point(
    model: GliderModel,
    x0: Sequence[float] | None = None,
    u0: Sequence[float] | None = None,
    *,
    free_states: Sequence[str] = (),
    free_inputs: Sequence[str] = (),
    steady: Sequence[str] | None = None,
    constraints: Mapping[str, float] | None = None,
    tol: float = 1e-9,
    check_limits: bool = True,
    kind: str = "custom",
    description: str = "",
) -> OperatingPoint:
    """Solve for the free states and inputs so that the model is in steady flight.

    Parameters
    ----------
    model
        The model (6-DOF or longitudinal; with actuator dynamics, each actuator state is
        set to its command, clipped to the travel: where it rests in steady flight).
    x0, u0
        Initial guess and values of the fixed states and inputs (SI, radians); zeros
        by default.
    free_states, free_inputs
        Names of the unknowns.
    steady
        States whose derivative must vanish; default the body velocities and roll and
        pitch (:data:`STEADY_STATES`) that the model has.
    constraints
        Output targets: ``speed`` [m/s], ``angle_of_attack``, ``flight_path_angle``
        [rad], ``turn_rate`` [rad/s] (6-DOF).
    tol
        Largest admissible residual of the equations.
    check_limits
        Raise :class:`TrimError` if a free input leaves the vehicle's limits.
    """
    n_x, n_u = model.n_states, model.n_inputs
    x0 = np.zeros(n_x) if x0 is None else np.array(x0, dtype=float)
    u0 = np.zeros(n_u) if u0 is None else np.array(u0, dtype=float)
    if x0.shape != (n_x,) or u0.shape != (n_u,):
        raise UserError(f"x0 needs {n_x} and u0 {n_u} values, got {x0.shape}, {u0.shape}")
    constraints = dict(constraints or {})
    if steady is None:
        steady = tuple(s for s in STEADY_STATES if s in model.state_names)
    for names, known, what in ((free_states, model.state_names, "state"),
                               (free_inputs, model.input_names, "input"),
                               (steady, model.state_names, "steady state"),
                               (constraints, OUTPUT_NAMES, "constraint")):
        for name in names:
            if name not in known:
                raise UserError(f"unknown {what} {name!r} (allowed: {', '.join(known)})")
    actuator_states = model.state_names[model.n_body_states:]
    for name in free_states:
        if name in actuator_states:
            raise UserError(f"free state {name!r}: at a steady state an actuator rests at "
                             f"its command; free the input {name.removesuffix('_actual')!r}")
    ix = [model.state_names.index(s) for s in free_states]
    iu = [model.input_names.index(s) for s in free_inputs]
    idx = [model.state_names.index(s) for s in steady]
    n_unknown, n_eq = len(ix) + len(iu), len(idx) + len(constraints)
    if n_unknown == 0:
        raise UserError("no free states or inputs to solve for")
    if n_eq < n_unknown:
        raise TrimError(f"{n_unknown} unknowns but only {n_eq} equations: fix more states "
                        "or inputs, or add constraints")

    def unpack(z):
        x, u = x0.copy(), u0.copy()
        x[ix], u[iu] = z[:len(ix)], z[len(ix):]
        if model.actuators:  # each actuator rests at its command, so its rate is zero
            x = model.initial_state(x[:model.n_body_states],
                                    dict(zip(model.input_names, u, strict=True)))
        return x, u

    def residual(z):
        x, u = unpack(z)
        try:
            dx = model.dynamics(0.0, x, u)
        except FloatingPointError:
            return np.full(n_eq, 1e6)
        out = _outputs(model, x, dx)
        r = [dx[k] for k in idx] + [out[c] - target for c, target in constraints.items()]
        return np.asarray(r)

    z0 = np.concatenate([x0[ix], u0[iu]])
    sol = least_squares(residual, z0, method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15,
                        max_nfev=200 * (n_unknown + 1))
    x, u = unpack(sol.x)
    res = residual(sol.x)
    norm = float(np.max(np.abs(res)))
    label = description or kind
    if not np.all(np.isfinite(sol.x)) or not norm <= tol:
        raise TrimError(f"no operating point found for {label}: the equations' residual is "
                        f"{norm:.3g} (tolerance {tol:g}) after {sol.nfev} evaluations")
    if check_limits:
        _check_input_limits(model, u, model.input_names, label, free=free_inputs)
    if "theta" in free_states and abs(math.cos(x[model.state_names.index("theta")])) < 1e-6:
        raise TrimError(f"{label}: the solution has pitch at +-90 deg")
    return OperatingPoint(model, x, u, res, kind, label, tuple(free_states) + tuple(free_inputs))


def _check_input_limits(model, u, names, label, free=()):
    limits = model.input_limits()
    for name in names:
        value = u[model.input_names.index(name)]
        lo, hi = limits[name]
        if lo - 1e-12 <= value <= hi + 1e-12:
            continue
        bound = hi if value > hi else lo
        unit = dict(zip(model.input_names, model.input_units, strict=True))[name]
        shown, b, excess = value, bound, abs(value - bound)
        if unit == "rad":
            shown, b, excess, unit = (math.degrees(shown), math.degrees(b),
                                      math.degrees(excess), "deg")
        extra = ""
        if name == "thrust":
            extra = (f" ({value * model.vehicle.thruster.max_thrust_N:.4g} N of "
                     f"thruster.max_thrust_N = {model.vehicle.thruster.max_thrust_N:g} N)")
        unit = "" if unit == "1" else f" {unit}"
        needs = "it needs" if name in free else "the fixed input"
        raise TrimError(f"{label} is infeasible: {needs} {name} = {shown:.6g}{unit}{extra}, "
                        f"beyond the limit {b:.6g}{unit} ({INPUT_LIMIT_FIELDS[name]}) by "
                        f"{excess:.4g}{unit}")


def shallowest_glide(model: GliderModel, speed_ms: float, *, climbing: bool = False):
    """The shallowest steady unpowered glide at a speed: (flight-path angle [rad], angle of
    attack [rad], lift-to-drag ratio). A steady glide balances weight against the
    hydrodynamic force, so tan |gamma| = D / L; the shallowest is at maximum L / D."""
    prm = model.params
    sign = -1.0 if climbing else 1.0  # a climb needs the lift pointing down the glide path

    def drag_over_lift(alpha):
        u, w = speed_ms * math.cos(alpha), speed_ms * math.sin(alpha)
        fx, _, fz, _, _, _ = hydrodynamic_forces(u, 0.0, w, 0.0, 0.0, 0.0, prm)
        drag = -(fx * math.cos(alpha) + fz * math.sin(alpha))
        lift = sign * (fx * math.sin(alpha) - fz * math.cos(alpha))
        return drag / lift if lift > 0 else math.inf

    # scan first (D/L is infinite where the lift has the wrong sign), then refine
    grid = sign * np.radians(np.linspace(0.05, 60.0, 241))
    ratios = np.array([drag_over_lift(a) for a in grid])
    k = int(np.argmin(ratios))
    if not math.isfinite(ratios[k]):
        raise TrimError(f"vehicle {model.vehicle.name!r} makes no lift: it cannot glide")
    lo, hi = sorted((grid[max(k - 1, 0)], grid[min(k + 1, grid.size - 1)]))
    best = minimize_scalar(drag_over_lift, bounds=(lo, hi), method="bounded",
                           options={"xatol": 1e-12})
    ratio = min(best.fun, ratios[k])
    alpha = best.x if best.fun <= ratios[k] else grid[k]
    return sign * -math.atan(ratio), alpha, 1 / ratio


def trim_glide(model: GliderModel, glide_angle_deg: float, speed_ms: float, *,
               thrust: float = 0.0, elevator_deg: float = 0.0, depth_m: float = 0.0,
               tol: float = 1e-9):
    """Steady wings-level glide at a flight-path angle and speed.

    Solves pitch, surge and heave velocity (so the angle of attack), buoyancy change and
    moving-mass shift. ``thrust`` > 0 gives a thrust-assisted glide. Negative angles dive.
    ``depth_m`` is where the glide is trimmed: in a water column the buoyancy (so the
    buoyancy change) depends on the density there.
    """
    gamma = math.radians(glide_angle_deg)
    if not 0 < abs(glide_angle_deg) < 90 or not speed_ms > 0:
        raise TrimError(f"glide angle {glide_angle_deg} deg must be in (-90, 0) or (0, 90) and "
                        f"speed {speed_ms} m/s > 0")
    label = (f"{'thrust-assisted ' if thrust else ''}glide at {glide_angle_deg:g} deg, "
             f"{speed_ms:g} m/s")
    if thrust == 0.0:
        g_min, a_min, ld = shallowest_glide(model, speed_ms, climbing=gamma > 0)
        if abs(gamma) < abs(g_min):
            raise TrimError(
                f"{label} is infeasible: the shallowest steady glide of "
                f"{model.vehicle.name!r} at {speed_ms:g} m/s is {math.degrees(g_min):.3f} deg "
                f"(maximum lift-to-drag ratio {ld:.3f} at angle of attack "
                f"{math.degrees(a_min):.2f} deg); the request is "
                f"{math.degrees(abs(g_min) - abs(gamma)):.3f} deg too shallow")
    alpha0 = -math.copysign(math.radians(2.0), gamma)
    x0 = np.zeros(model.n_states)
    names = model.state_names
    x0[names.index("z")] = depth_m
    x0[names.index("theta")] = gamma + alpha0
    x0[names.index("u")] = speed_ms * math.cos(alpha0)
    x0[names.index("w")] = speed_ms * math.sin(alpha0)
    u0 = np.zeros(model.n_inputs)
    u0[model.input_names.index("thrust")] = thrust
    u0[model.input_names.index("elevator")] = math.radians(elevator_deg)
    u0[model.input_names.index("buoyancy_change")] = math.copysign(0.1, gamma)
    return find_operating_point(
        model, x0, u0, free_states=("theta", "u", "w"),
        free_inputs=("buoyancy_change", "mass_shift"),
        constraints={"speed": speed_ms, "flight_path_angle": gamma}, tol=tol,
        kind="glide", description=label)


def trim_level_flight(model: GliderModel, speed_ms: float, *, pitch_control: str = "elevator",
                      buoyancy_change: float = 0.0, mass_shift: float = 0.0,
                      elevator_deg: float = 0.0, depth_m: float = 0.0, tol: float = 1e-9):
    """Steady powered level flight at a speed (at ``depth_m``, whose density sets the
    buoyancy in a water column): solves pitch, surge and heave velocity, thrust fraction
    and the pitch control (``"elevator"`` or ``"mass_shift"``)."""
    if pitch_control not in ("elevator", "mass_shift"):
        raise UserError(f"pitch_control = {pitch_control!r} must be 'elevator' or 'mass_shift'")
    label = f"level flight at {speed_ms:g} m/s"
    if not model.vehicle.thruster.max_thrust_N > 0:
        raise TrimError(f"{label} is infeasible: vehicle {model.vehicle.name!r} has no "
                        "thruster (thruster.max_thrust_N = 0)")
    if not speed_ms > 0:
        raise TrimError(f"{label}: the speed must be > 0")
    x0 = np.zeros(model.n_states)
    x0[model.state_names.index("u")] = speed_ms
    x0[model.state_names.index("z")] = depth_m
    u0 = np.zeros(model.n_inputs)
    u0[model.input_names.index("thrust")] = 0.5
    u0[model.input_names.index("buoyancy_change")] = buoyancy_change
    u0[model.input_names.index("mass_shift")] = mass_shift
    u0[model.input_names.index("elevator")] = math.radians(elevator_deg)
    return find_operating_point(
        model, x0, u0, free_states=("theta", "u", "w"), free_inputs=("thrust", pitch_control),
        constraints={"speed": speed_ms, "flight_path_angle": 0.0}, tol=tol, kind="level",
        description=label)


def trim_straight(model: GliderModel, inputs: Mapping[str, float], *, guess=None,
                  tol: float = 1e-9) -> OperatingPoint:
    """The steady flight that fixed inputs lead to: solves the body velocities and the roll
    and pitch angles (straight unless the inputs turn it). The initial guess is the end of a
    600 s simulation unless given."""
    u0 = _input_vector(model, inputs)
    x0 = _settled_state(model, u0, 600.0) if guess is None else np.array(guess, dtype=float)
    free = tuple(s for s in STEADY_STATES if s in model.state_names)
    return find_operating_point(model, x0, u0, free_states=free, tol=tol,
                                kind="straight", description="steady straight flight")


STEERING_INPUTS = ("rudder", "mass_roll")
# what a spiral trim solves for besides the steering input of a turn rate
SPIRAL_STATES = ("phi", "theta", "u", "v", "w", "p", "q", "r")


def trim_spiral(model: GliderModel, *, rudder_deg: float | None = None,
                mass_roll_deg: float | None = None, turn_rate_degs: float | None = None,
                steer_with: str = "rudder", buoyancy_change: float = 0.0,
                mass_shift: float = 0.0, thrust: float = 0.0, elevator_deg: float = 0.0,
                tol: float = 1e-9) -> OperatingPoint:
    """Steady spiral (6-DOF) for a rudder angle and/or a roll angle gamma of the moving
    mass, or the steering input (``steer_with``: ``"rudder"`` or ``"mass_roll"``) for a
    turn rate.

    Solves roll and pitch, all six body velocities (and the steering input when
    ``turn_rate_degs`` is given), with the other inputs fixed. The initial guess is the end
    of a 1500 s simulation. A steering angle beyond the actuator's travel is a
    :class:`TrimError` naming the limit.
    """
    if model.kind != "6dof":
        raise TrimError("a spiral needs the 6-DOF model (model = '6dof')")
    if steer_with not in STEERING_INPUTS:
        raise UserError(f"steer_with = {steer_with!r} must be one of "
                        f"{', '.join(STEERING_INPUTS)}")
    fixed = {"rudder": rudder_deg, "mass_roll": mass_roll_deg}
    if turn_rate_degs is None and rudder_deg is None and mass_roll_deg is None:
        raise UserError("give rudder_deg and/or mass_roll_deg, or turn_rate_degs")
    if turn_rate_degs is not None and fixed[steer_with] is not None:
        raise UserError(f"give either {steer_with}_deg or turn_rate_degs: with a turn rate "
                        f"the {steer_with} is what the trim solves for")
    angles = {name: math.radians(value or 0.0) for name, value in fixed.items()}
    if turn_rate_degs is not None:  # start the steering input turning at all
        angles[steer_with] = math.radians(math.copysign(5.0, turn_rate_degs))
    inputs = dict(buoyancy_change=buoyancy_change, mass_shift=mass_shift, thrust=thrust,
                  elevator=math.radians(elevator_deg), **angles)
    u0 = _input_vector(model, inputs)
    x0 = _settled_state(model, u0, 1500.0)
    free_inputs, constraints = (), {}
    if turn_rate_degs is not None:
        label = f"spiral at turn rate {turn_rate_degs:g} deg/s"
        free_inputs, constraints = (steer_with,), {"turn_rate": math.radians(turn_rate_degs)}
    else:
        label = "spiral with " + " and ".join(
            f"{'rudder' if name == 'rudder' else 'mass roll'} {value:g} deg"
            for name, value in fixed.items() if value is not None)
    try:
        return find_operating_point(
            model, x0, u0, free_states=SPIRAL_STATES, free_inputs=free_inputs,
            constraints=constraints, tol=tol, kind="spiral", description=label)
    except TrimError as error:
        if turn_rate_degs is None:
            raise
        raise TrimError(f"{error}; {_steering_reach(model, steer_with, u0)}") from None


def _steering_reach(model, steer_with, u0) -> str:
    """The turn rates of the spirals at the steering input's two limits: what the travel
    allows, for the message of a turn rate that cannot be trimmed."""
    reach = []
    k = model.input_names.index(steer_with)
    for bound in model.input_limits()[steer_with]:
        u = u0.copy()
        u[k] = bound
        try:
            op = find_operating_point(model, _settled_state(model, u, 1500.0), u,
                                      free_states=SPIRAL_STATES, kind="spiral")
            rate = f"{math.degrees(op.outputs()['turn_rate']):.4g} deg/s"
        except TrimError:
            rate = "no steady spiral"
        reach.append(f"{math.degrees(bound):g} deg: {rate}")
    return (f"the {steer_with} travel ({INPUT_LIMIT_FIELDS[steer_with]}) reaches at its "
            f"limits {'; '.join(reach)}")


def _input_vector(model, inputs: Mapping[str, float]) -> np.ndarray:
    u = np.zeros(model.n_inputs)
    for name, value in inputs.items():
        if name not in model.input_names:
            raise UserError(f"unknown input {name!r} (inputs: {', '.join(model.input_names)})")
        u[model.input_names.index(name)] = value
    Inputs(inputs).check_limits(model)
    return u


def _settled_state(model, u0, duration):
    """The state after a simulation from rest under constant inputs (positions zeroed)."""
    from ..simulate import simulate
    r = simulate(model, Inputs(dict(zip(model.input_names, u0, strict=True))), duration,
                 dt_s=duration / 10, rtol=1e-8, atol=1e-10)
    if not r.ok:
        raise TrimError(f"no steady flight to start from: a simulation with these inputs "
                        f"{r.message}")
    x = r.x_final.copy()
    for name in ("x", "y", "z", "psi"):
        if name in model.state_names:
            x[model.state_names.index(name)] = 0.0
    return x
