"""Actuator commands over time: :class:`Schedule` per input and :class:`Inputs` for all.

Inside hugsim inputs are in SI units and radians (``GliderModel.input_names``):
``buoyancy_change`` [N], ``mass_shift`` [m], ``elevator`` [rad], ``rudder`` [rad],
``thrust`` [fraction 0..1], ``stern_thrust`` [N], ``bow_thrust`` [N]. Scenario files use
the unit-suffixed names of :data:`FILE_INPUTS` (degrees for fins, litres for the bladder).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from .checks import finite_float, shown
from .core.records import Schedule as CoreSchedule
from .core.schedule import MODE_LINEAR, MODE_PREVIOUS
from .errors import UserError
from .model import INPUT_NAMES, INPUT_UNITS, LATERAL_INPUTS, GliderModel
from .params.vehicle import INPUT_LIMIT_FIELDS

INTERPOLATIONS = {"previous": MODE_PREVIOUS, "linear": MODE_LINEAR}

# the file spelling of each SI unit of core.layout.INPUTS: (key suffix, factor to SI)
_FILE_UNITS = {"N": ("_N", 1.0), "m": ("_m", 1.0), "rad": ("_deg", np.pi / 180),
               "1": ("", 1.0)}
# scenario-file key -> (model input, factor to SI, or None for the buoyancy-engine map)
FILE_INPUTS = {f"{name}{_FILE_UNITS[unit][0]}": (name, _FILE_UNITS[unit][1])
               for name, unit in zip(INPUT_NAMES, INPUT_UNITS, strict=True)}
FILE_INPUTS["bladder_volume_L"] = ("buoyancy_change", None)  # the engine's volume


class InputLimitError(UserError):
    """A command outside the vehicle's actuator limits."""


def _numbers(name: str, seq) -> tuple[float, ...]:
    """A schedule's knots: a number or a flat list of finite numbers, as floats."""
    if isinstance(seq, np.ndarray):
        seq = seq.tolist()
    items = seq if isinstance(seq, (list, tuple)) else [seq]
    out = []
    for k, item in enumerate(items):
        value = finite_float(item)
        if value is None:
            raise UserError(f"{name}[{k}] = {shown(item)} must be a finite number (a "
                            f"schedule's {name} is a flat list of numbers)")
        out.append(value)
    return tuple(out)


@dataclass(frozen=True)
class Schedule:
    """One input's command: knots ``times_s`` with ``values`` and an interpolation.

    ``"previous"`` (piecewise constant): the value of the last knot at or before t.
    ``"linear"``: linear between knots. Before the first and after the last knot the end
    value holds.
    """

    times_s: tuple[float, ...]
    values: tuple[float, ...]
    interpolation: str = "previous"

    def __post_init__(self):
        times = _numbers("times_s", self.times_s)
        values = _numbers("values", self.values)
        object.__setattr__(self, "times_s", times)
        object.__setattr__(self, "values", values)
        if not isinstance(self.interpolation, str) or self.interpolation not in INTERPOLATIONS:
            raise UserError(f"interpolation = {self.interpolation!r} is not one of "
                             f"{', '.join(INTERPOLATIONS)}")
        if len(times) == 0 or len(times) != len(values):
            raise UserError(f"times_s ({len(times)}) and values ({len(values)}) must be "
                             "non-empty and of equal length")
        for name, seq in (("times_s", times), ("values", values)):
            if not np.all(np.isfinite(seq)):
                raise UserError(f"{name} = {list(seq)} must be finite")
        if np.any(np.diff(times) <= 0):
            raise UserError(f"times_s = {list(times)} must be strictly increasing")

    @classmethod
    def constant(cls, value: float) -> Schedule:
        return cls((0.0,), (value,))

    @classmethod
    def piecewise_constant(cls, times_s, values) -> Schedule:
        return cls(tuple(times_s), tuple(values), "previous")

    @classmethod
    def piecewise_linear(cls, times_s, values) -> Schedule:
        return cls(tuple(times_s), tuple(values), "linear")

    def __call__(self, t):
        """The command at time(s) t."""
        t = np.asarray(t, dtype=float)
        times, values = np.asarray(self.times_s), np.asarray(self.values)
        if self.interpolation == "linear":
            return np.interp(t, times, values)
        k = np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 1)
        return values[k]

    def map(self, fn: Callable[[float], float]) -> Schedule:
        """The same schedule with every knot value transformed (a unit conversion)."""
        return Schedule(self.times_s, tuple(fn(v) for v in self.values), self.interpolation)

    @property
    def extremes(self) -> tuple[float, float]:
        """(min, max) of the command: at knots for both interpolations."""
        return min(self.values), max(self.values)


_ZERO = Schedule.constant(0.0)  # an input nobody commands (built once: validation costs)


class Inputs:
    """Schedules for the model inputs by name; inputs not given are zero.

    Examples
    --------
    >>> Inputs(thrust=1.0, elevator=Schedule.piecewise_linear([0, 10], [0, 0.2]))
    """

    def __init__(self, schedules: Mapping[str, Schedule | float] | None = None, **kwargs):
        merged = dict(schedules or {}, **kwargs)
        self.schedules: dict[str, Schedule] = {}
        for name, sched in merged.items():
            if name not in INPUT_NAMES:
                raise UserError(f"unknown input {name!r} (inputs: {', '.join(INPUT_NAMES)})")
            if not isinstance(sched, Schedule):
                sched = Schedule.constant(float(sched))
            self.schedules[name] = sched

    def __repr__(self) -> str:
        return f"Inputs({self.schedules!r})"

    def breakpoints(self) -> np.ndarray:
        """Times at which some command is not smooth (knots), sorted and unique."""
        knots = [t for s in self.schedules.values() if len(s.times_s) > 1 for t in s.times_s]
        return np.unique(np.asarray(knots, dtype=float))

    def evaluate(self, t) -> np.ndarray:
        """Commands at times t, shape (len(t), n_inputs), right-continuous at knots."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        out = np.zeros((t.size, len(INPUT_NAMES)))
        for name, sched in self.schedules.items():
            out[:, INPUT_NAMES.index(name)] = sched(t)
        return out

    def pack(self) -> CoreSchedule:
        """The schedules as the compiled evaluator's record
        (:class:`hugsim.core.records.Schedule`: flat times, values, offsets, modes)."""
        times, values, offsets, modes = [], [], [0], []
        for name in INPUT_NAMES:
            sched = self.schedules.get(name, _ZERO)
            times += sched.times_s
            values += sched.values
            offsets.append(len(times))
            modes.append(INTERPOLATIONS[sched.interpolation])
        return CoreSchedule(np.array(times, dtype=float), np.array(values, dtype=float),
                            np.array(offsets, dtype=np.int64), np.array(modes, dtype=np.int64))

    def check_limits(self, model: GliderModel) -> None:
        """Raise :class:`InputLimitError` if any command leaves the vehicle's limits
        (a model with actuator dynamics takes any command: its actuators saturate)."""
        if model.actuators:
            return
        limits = model.input_limits()
        for name, sched in self.schedules.items():
            lo, hi = limits[name]
            for t, value in zip(sched.times_s, sched.values, strict=True):
                if not lo - 1e-12 <= value <= hi + 1e-12:
                    raise InputLimitError(_limit_message(model, name, value, t, lo, hi))


def _limit_message(model, name, value, t, lo, hi) -> str:
    unit = dict(zip(model.input_names, model.input_units, strict=True))[name]
    if unit == "rad":
        value, lo, hi, unit = np.degrees(value), np.degrees(lo), np.degrees(hi), "deg"
    if model.kind == "longitudinal" and lo == hi == 0.0 and name in LATERAL_INPUTS:
        rule = "the longitudinal model has no lateral inputs; use model = '6dof'"
    else:
        rule = f"allowed [{lo:.6g}, {hi:.6g}] {unit} ({INPUT_LIMIT_FIELDS[name]})"
    return (f"input {name} = {value:.6g} {unit} at t = {t:g} s is outside the actuator "
            f"limits of vehicle {model.vehicle.name!r}: {rule}")


def inputs_from_table(table: Mapping, vehicle, where: str = "inputs") -> Inputs:
    """Inputs from a scenario file's [inputs] table (unit-suffixed keys, FILE_INPUTS)."""
    schedules: dict[str, Schedule] = {}
    for key, spec in table.items():
        if key not in FILE_INPUTS:
            raise UserError(f"{where}: unknown input {key!r} (allowed: "
                             f"{', '.join(FILE_INPUTS)})")
        name, factor = FILE_INPUTS[key]
        if name in schedules:
            raise UserError(f"{where}: {key} sets {name} a second time (give either "
                             "buoyancy_change_N or bladder_volume_L)")
        try:
            sched = schedule_from_spec(spec)
        except ValueError as exc:
            raise UserError(f"{where}.{key}: {exc}") from None
        if factor is None:
            sched = sched.map(vehicle.buoyancy_change_N)
        elif factor != 1.0:
            sched = sched.map(lambda v, f=factor: v * f)
        schedules[name] = sched
    return Inputs(schedules)


def schedule_from_spec(spec) -> Schedule:
    """A :class:`Schedule` from a file value: a number, or {times_s, values, interpolation}."""
    if isinstance(spec, bool):
        raise UserError(f"{spec!r} is not a number or a schedule table")
    if isinstance(spec, (int, float)):
        value = finite_float(spec)
        if value is None:
            raise UserError(f"{shown(spec)} is not a finite number")
        return Schedule.constant(value)
    if not isinstance(spec, Mapping):
        raise UserError(f"{spec!r} is not a number or a schedule table")
    unknown = set(spec) - {"times_s", "values", "interpolation"}
    if unknown:
        raise UserError(f"unknown schedule keys {sorted(unknown)} (allowed: times_s, values, "
                         "interpolation)")
    if "times_s" not in spec or "values" not in spec:
        raise UserError("a schedule table needs times_s and values")
    for key in ("times_s", "values"):
        if not isinstance(spec[key], list):
            raise UserError(f"{key} = {shown(spec[key])} must be a list of numbers")
    return Schedule(spec["times_s"], spec["values"], spec.get("interpolation", "previous"))
