"""Scenarios: a vehicle, a model, a duration, an initial state, input schedules and options.

Scenario files are TOML (built-ins in ``hugsim/data/scenarios``); see docs/scenarios.md
for every key. :func:`run_scenario` turns one into a :class:`~hugsim.results.SimResult`.
"""

from __future__ import annotations

import dataclasses
import math
import re
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .checks import is_finite_number, shown
from .environment import Environment, Place, load_environment
from .errors import UserError
from .events import depth_reached, surfaced
from .files import builtin_names, read_toml, resolve_builtin
from .inputs import FILE_INPUTS, inputs_from_table, schedule_from_spec
from .model import MODEL_KINDS, GliderModel, check_current
from .params import UnphysicalVehicleWarning, load_vehicle, validate_vehicle
from .params.vehicle import CORIOLIS_CHOICES, Equations, Vehicle
from .problem import DivergenceGuard, Problem
from .results import SimResult
from .simulate import METHODS, choose_solver
from .solve import solve

_SCENARIO_DIR = "data/scenarios"

# initial-state key in files -> (state name, factor to SI)
INITIAL_STATE_KEYS = {
    "x_m": ("x", 1.0), "y_m": ("y", 1.0), "z_m": ("z", 1.0),
    "phi_deg": ("phi", math.pi / 180), "theta_deg": ("theta", math.pi / 180),
    "psi_deg": ("psi", math.pi / 180),
    "u_ms": ("u", 1.0), "v_ms": ("v", 1.0), "w_ms": ("w", 1.0),
    "p_degs": ("p", math.pi / 180), "q_degs": ("q", math.pi / 180),
    "r_degs": ("r", math.pi / 180),
}


class ScenarioError(UserError):
    """A scenario file or option that cannot be used; the message names the field."""


@dataclass(frozen=True)
class SolverOptions:
    """Integrator choice, tolerances and divergence bounds."""

    method: str = "RK45"
    rtol: float = 1e-6
    atol: float = 1e-9
    max_step_s: float = math.inf
    max_speed_ms: float = DivergenceGuard.max_speed_ms
    max_rate_rads: float = DivergenceGuard.max_rate_rads


@dataclass(frozen=True)
class OutputOptions:
    """Output grid and files."""

    dt_s: float = 0.1
    figures: bool = True
    netcdf: bool = True
    csv: bool = True


@dataclass(frozen=True)
class StopOptions:
    """Terminal events: a depth reached going down, or surfacing from below."""

    depth_m: float | None = None
    surface: bool = False


@dataclass(frozen=True)
class Scenario:
    """A runnable scenario (see docs/scenarios.md)."""

    name: str
    vehicle: str
    kind: str = "longitudinal"  # the model kind, "6dof" or "longitudinal" (file key: model)
    duration_s: float = 1000.0
    description: str = ""
    actuators: bool = False
    free_surface: bool = False
    current_ms: tuple = (0.0, 0.0, 0.0)
    # the sea (None: the vehicle's uniform water): a built-in name, a file, or a table
    environment: str | dict | None = None
    start_time: str | None = None  # UTC, ISO 8601
    start_latitude_deg: float | None = None
    start_longitude_deg: float | None = None
    initial_state: dict = field(default_factory=dict)
    inputs: dict = field(default_factory=dict)
    solver: SolverOptions = SolverOptions()
    output: OutputOptions = OutputOptions()
    stop: StopOptions = StopOptions()
    source: str = ""

    def to_dict(self) -> dict[str, Any]:
        out = dataclasses.asdict(dataclasses.replace(self, environment=None))
        env = self.environment
        out["environment"] = env.name or env.summary() if isinstance(env, Environment) \
            else env
        return out

    def with_options(self, **changes) -> Scenario:
        """A copy with top-level fields replaced (None values are ignored)."""
        return dataclasses.replace(self, **{k: v for k, v in changes.items() if v is not None})

    @property
    def place(self) -> Place:
        """Where and when the run starts (:class:`~hugsim.environment.Place`)."""
        return scenario_place(self)

    def sea(self) -> Environment | None:
        """The scenario's environment, loaded (None: the vehicle's uniform water)."""
        if self.environment is None:
            return None
        base = Path(self.source).parent if self.source not in ("", "<dict>") else None
        return load_environment(self.environment, f"{self.source or self.name}: environment",
                                base)

    def model(self, vehicle: Vehicle) -> GliderModel:
        """The scenario's model of ``vehicle``: kind, actuators, free surface, current and
        environment, with gsw's gravity at the start latitude when the run is placed."""
        place = self.place
        return GliderModel(vehicle, self.kind, actuators=self.actuators,
                           free_surface=self.free_surface, current_ms=self.current_ms,
                           environment=self.sea(),
                           gravity_ms2=place.gravity_ms2() if place.located else None)

    def problem(self, vehicle: Vehicle) -> Problem:
        """The scenario flown by ``vehicle``: its model, inputs, duration, initial state,
        output grid, stop events and divergence guard."""
        model = self.model(vehicle)
        check_afloat(model, f"{self.source or self.name}")
        events = ([depth_reached(self.stop.depth_m)] if self.stop.depth_m is not None else []) \
            + ([surfaced()] if self.stop.surface else [])
        return Problem(model, inputs_from_table(self.inputs, vehicle,
                                                where=f"{self.source or self.name}: inputs"),
                       self.duration_s, initial_state(self, model), dt_s=self.output.dt_s,
                       events=tuple(events),
                       guard=DivergenceGuard(self.solver.max_speed_ms, self.solver.max_rate_rads))

    def solver_for(self, problem: Problem, backend: str = "auto"):
        """The solver object of the scenario's [solver] table for ``problem`` (see
        :func:`hugsim.simulate.choose_solver`)."""
        opts = self.solver
        return choose_solver(problem, opts.method, opts.rtol, opts.atol, opts.max_step_s,
                             backend)


def scenario_names() -> list[str]:
    """Names of the built-in scenarios."""
    return builtin_names(_SCENARIO_DIR)


def load_scenario(name_or_path: str | Path) -> Scenario:
    """A built-in scenario by name, or a scenario TOML file."""
    path = resolve_builtin(name_or_path, _SCENARIO_DIR, "scenario", ScenarioError)
    return scenario_from_dict(read_toml(path, ScenarioError), source=str(path))


def _table(data: dict, key: str, where: str) -> dict:
    value = data.get(key, {})
    if not isinstance(value, dict):
        raise ScenarioError(f"{where}: [{key}] must be a table")
    return value


def _options(cls, table: dict, section: str, where: str):
    names = {f.name: f for f in dataclasses.fields(cls)}
    for key, value in table.items():
        if key not in names:
            raise ScenarioError(f"{where}: unknown field {section}.{key} (allowed: "
                                f"{', '.join(names)})")
        default = names[key].default
        if isinstance(default, bool) or key == "surface":
            if not isinstance(value, bool):
                raise ScenarioError(f"{where}: {section}.{key} = {value!r} must be true or false")
        elif isinstance(default, str):
            if not isinstance(value, str):
                raise ScenarioError(f"{where}: {section}.{key} = {value!r} must be a string")
        elif not is_finite_number(value) and not (key == "max_step_s" and value == math.inf):
            raise ScenarioError(f"{where}: {section}.{key} = {shown(value)} must be a finite "
                                "number")
    return cls(**table)


def scenario_from_dict(data: dict, *, source: str = "<dict>") -> Scenario:
    """Build and check a :class:`Scenario` from parsed TOML tables."""
    where = source
    allowed = {"scenario", "initial_state", "inputs", "solver", "output", "stop",
               "environment"}
    for key in data:
        if key not in allowed:
            raise ScenarioError(f"{where}: unknown section [{key}] (allowed: "
                                f"{', '.join(sorted(allowed))})")
    head = _table(data, "scenario", where)
    head_keys = {"name", "description", "vehicle", "model", "duration_s", "actuators",
                 "free_surface", "current_ms", "environment", *PLACE_KEYS}
    for key in head:
        if key not in head_keys:
            raise ScenarioError(f"{where}: unknown field scenario.{key} (allowed: "
                                f"{', '.join(sorted(head_keys))})")
    for key in ("name", "vehicle"):
        if not isinstance(head.get(key), str):
            raise ScenarioError(f"{where}: scenario.{key} must be given as a string")
    vehicle = head["vehicle"]
    if vehicle.endswith(".toml") and not Path(vehicle).is_absolute() and source != "<dict>":
        vehicle = str(Path(source).parent / vehicle)
    initial = _table(data, "initial_state", where)
    for key, value in initial.items():
        if key not in INITIAL_STATE_KEYS:
            raise ScenarioError(f"{where}: unknown field initial_state.{key} (allowed: "
                                f"{', '.join(INITIAL_STATE_KEYS)})")
        if not is_finite_number(value):
            raise ScenarioError(f"{where}: initial_state.{key} = {shown(value)} must be a "
                                "finite number")
    inputs = _table(data, "inputs", where)
    for key, spec in inputs.items():
        if key not in FILE_INPUTS:
            raise ScenarioError(f"{where}: unknown input inputs.{key} (allowed: "
                                f"{', '.join(FILE_INPUTS)})")
        try:
            schedule_from_spec(spec)
        except ValueError as exc:
            raise ScenarioError(f"{where}: inputs.{key}: {exc}") from None
    scenario = Scenario(
        name=head["name"], vehicle=vehicle, kind=head.get("model", "longitudinal"),
        duration_s=head.get("duration_s", 1000.0), description=head.get("description", ""),
        actuators=head.get("actuators", False), free_surface=head.get("free_surface", False),
        current_ms=head.get("current_ms", (0.0, 0.0, 0.0)),
        environment=_environment_spec(head, data, source),
        **_place_fields(head, where),
        initial_state=dict(initial), inputs=dict(inputs),
        solver=_options(SolverOptions, _table(data, "solver", where), "solver", where),
        output=_options(OutputOptions, _table(data, "output", where), "output", where),
        stop=_options(StopOptions, _table(data, "stop", where), "stop", where),
        source=source,
    )
    check_scenario(scenario)
    return scenario


_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]*")


def check_scenario(s: Scenario) -> None:
    """Raise :class:`ScenarioError` naming the field for an unusable option."""
    where = s.source or s.name
    if not isinstance(s.name, str) or not _NAME.fullmatch(s.name):
        raise ScenarioError(f"{where}: scenario.name = {s.name!r} must be a non-empty name of "
                            "letters, digits, '.', '_' and '-' (it names the output directory)")
    if s.kind not in MODEL_KINDS:
        raise ScenarioError(f"{where}: scenario.model = {s.kind!r} is not one of "
                            f"{', '.join(MODEL_KINDS)}")
    for key in ("actuators", "free_surface"):
        if not isinstance(getattr(s, key), bool):
            raise ScenarioError(f"{where}: scenario.{key} = {getattr(s, key)!r} must be true "
                                "or false")
    try:
        check_current(s.current_ms, s.kind)
    except ValueError as exc:
        raise ScenarioError(f"{where}: scenario.{exc}") from None
    if isinstance(s.duration_s, bool) or not (isinstance(s.duration_s, (int, float))
                                              and s.duration_s > 0):
        raise ScenarioError(f"{where}: scenario.duration_s = {s.duration_s!r} must be > 0")
    if s.solver.method not in METHODS and s.solver.method != "RK4":
        raise ScenarioError(f"{where}: solver.method = {s.solver.method!r} is not one of "
                            f"{', '.join(METHODS)}, RK4")
    if s.solver.method == "RK4" and not math.isfinite(s.solver.max_step_s):
        raise ScenarioError(f"{where}: solver.method = 'RK4' is fixed-step: set "
                            "solver.max_step_s (the step) [s]")
    for section, opts, names in (("solver", s.solver, ("rtol", "atol", "max_step_s",
                                                        "max_speed_ms", "max_rate_rads")),
                                 ("output", s.output, ("dt_s",))):
        for name in names:
            value = getattr(opts, name)
            if not value > 0:
                raise ScenarioError(f"{where}: {section}.{name} = {value!r} must be > 0")
    if s.output.dt_s > s.duration_s:
        raise ScenarioError(f"{where}: output.dt_s = {s.output.dt_s} is longer than "
                            f"scenario.duration_s = {s.duration_s}")
    if s.stop.depth_m is not None and not s.stop.depth_m > 0:
        raise ScenarioError(f"{where}: stop.depth_m = {s.stop.depth_m!r} must be > 0")
    scenario_place(s)
    s.sea()  # a bad environment is reported when the scenario is read, not when it runs


PLACE_KEYS = ("start_time", "start_latitude_deg", "start_longitude_deg")


def scenario_place(s) -> Place:
    """The :class:`~hugsim.environment.Place` of a scenario's (or mission's) start fields."""
    return Place.from_table({k: getattr(s, k) for k in PLACE_KEYS
                             if getattr(s, k) is not None}, f"{s.source or s.name}: scenario")


def _place_fields(head: dict, where: str) -> dict:
    """The start fields of a head table, checked, the time as an ISO 8601 UTC string."""
    attrs = Place.from_table(head, f"{where}: scenario").to_attrs()
    return {k: attrs.get(k) for k in PLACE_KEYS}


def _environment_spec(head: dict, data: dict, source: str):
    """``scenario.environment`` (a name or a file, relative to the scenario's folder) or
    the ``[environment]`` table; not both."""
    name, table = head.get("environment"), data.get("environment")
    if name is not None and table is not None:
        raise ScenarioError(f"{source}: give scenario.environment or an [environment] "
                            "table, not both")
    if name is not None and not isinstance(name, str):
        raise ScenarioError(f"{source}: scenario.environment = {shown(name)} must be the "
                            "name of a built-in environment or a file")
    if isinstance(name, str) and name.endswith(".toml") and not Path(name).is_absolute() \
            and source != "<dict>":
        name = str(Path(source).parent / name)
    return name if name is not None else table


def check_afloat(model: GliderModel, where: str) -> None:
    """Refuse, before the run, a vehicle that cannot stay afloat in its water: heavier
    than the water it displaces at the surface even with the buoyancy engine at its most
    buoyant. The message gives the margin. (Checked only in a given water column: a
    vehicle in its own water is as its file made it.)"""
    if model.environment.water is None:
        return
    most = model.input_limits()["buoyancy_change"][1]
    margin = model.net_buoyancy_N(0.0, most)
    if margin < 0.0:
        rho = model.density_at(0.0)
        raise ScenarioError(
            f"{where}: vehicle {model.vehicle.name!r} cannot stay afloat in this water: at "
            f"the surface (density {rho:.2f} kg/m^3), with the buoyancy engine at its most "
            f"buoyant (+{most:g} N), it is {-margin:.3g} N heavier than the water it "
            f"displaces (margin {margin:.3g} N); ballast it lighter or use denser water")


def initial_state(scenario: Scenario, model: GliderModel):
    """The scenario's initial state as the model's state vector (SI, radians)."""
    x0 = list(model.initial_state())  # actuators (if modelled) at rest at zero
    for key, value in scenario.initial_state.items():
        name, factor = INITIAL_STATE_KEYS[key]
        if name not in model.state_names:
            if value != 0:
                raise ScenarioError(f"{scenario.source or scenario.name}: initial_state.{key} "
                                    f"= {value} but the {model.kind} model has no state "
                                    f"{name!r}; use model = '6dof'")
            continue
        x0[model.state_names.index(name)] = value * factor
    return x0


def run_scenario(scenario: Scenario | str | Path, *,
                 vehicle: str | Path | Vehicle | None = None,
                 kind: str | None = None, duration_s: float | None = None,
                 allow_unphysical: bool = False, signs: str | None = None,
                 backend: str = "auto", actuators: bool | None = None,
                 free_surface: bool | None = None, current_ms=None,
                 environment=None) -> SimResult:
    """Run a scenario; the keyword options override the scenario's own.

    Parameters
    ----------
    scenario
        A :class:`Scenario`, a built-in name or a TOML path.
    vehicle
        A preset name, a vehicle TOML file or a :class:`~hugsim.params.Vehicle` instead of
        the scenario's vehicle.
    kind
        ``"6dof"`` or ``"longitudinal"`` instead of the scenario's model kind.
    duration_s
        Run length [s] instead of the scenario's.
    allow_unphysical
        Accept a physically inconsistent vehicle (with a warning), e.g.
        ``latifah2023-printed``.
    signs
        ``"fossen"`` or ``"eq13-printed"``: the sign structure of the Coriolis and
        restoring terms, overriding the vehicle file's [equations].
    backend
        ``"auto"`` (compiled where possible), ``"compiled"`` or ``"scipy"``
        (see :func:`hugsim.simulate`).
    actuators, free_surface
        Actuator dynamics and the free surface (:class:`~hugsim.GliderModel`) instead of the
        scenario's ``actuators`` / ``free_surface``; with actuator dynamics the actuators
        start at rest at zero and follow the scenario's commands.
    current_ms
        A constant ocean current (north, east, down) [m/s] instead of the scenario's
        ``current_ms`` (see :class:`~hugsim.GliderModel`).
    environment
        The sea instead of the scenario's: a built-in environment's name, an environment
        file or an :class:`~hugsim.environment.Environment` (docs/environment.md).
    """
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario)
    given = vehicle if isinstance(vehicle, Vehicle) else None
    name = given.name if given is not None else (None if vehicle is None else str(vehicle))
    scenario = scenario.with_options(vehicle=name, kind=kind, duration_s=duration_s,
                                     actuators=actuators, free_surface=free_surface,
                                     current_ms=None if current_ms is None
                                     else tuple(current_ms),
                                     environment=environment_argument(environment))
    check_scenario(scenario)
    veh = given or load_vehicle(scenario.vehicle, allow_unphysical=allow_unphysical)
    if signs is not None:
        if signs not in CORIOLIS_CHOICES:
            raise ScenarioError(f"signs = {signs!r} is not one of {', '.join(CORIOLIS_CHOICES)}")
        if signs != "fossen" and not allow_unphysical:
            raise ScenarioError("signs = 'eq13-printed' breaks Newton's law (paper notes 1, 2); "
                                "pass allow_unphysical=True (--allow-unphysical) to use it")
        veh = dataclasses.replace(veh, equations=Equations(coriolis=signs, restoring=signs))
        findings = [f for f in validate_vehicle(veh) if f.field.startswith("equations.")]
        if findings:
            warnings.warn(f"vehicle {veh.name!r} run with the printed sign structure:\n"
                          + "\n".join(f"  - {f}" for f in findings),
                          UnphysicalVehicleWarning, stacklevel=2)
    problem = scenario.problem(veh)
    result = solve(problem, scenario.solver_for(problem, backend))
    return dataclasses.replace(result, scenario=scenario, place=scenario.place)


def environment_argument(environment):
    """An environment given to a run from outside its file (the Python API, the command
    line): an Environment as it is, a file path made absolute (the file's own folder does
    not apply to it), a built-in name as it is; None stays None."""
    if environment is None or isinstance(environment, Environment):
        return environment
    return str(Path(environment).resolve()) if str(environment).endswith(".toml") \
        else str(environment)
