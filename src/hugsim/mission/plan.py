"""Set points of a mission's legs, by trim.

A glide leg gets a steady dive (at ``-glide_angle_deg``) and a steady climb (at
``+glide_angle_deg``), both at ``speed_ms``; a propelled leg a steady level flight at
``speed_ms`` with the elevator trimming pitch; a surface leg the commands for rising
(largest buoyancy, moving mass fully aft, thruster off); a drift leg thruster and fins
off (the run holds the bladder and the moving mass where the previous leg left them).
A target the vehicle cannot trim to raises :class:`MissionFileError` naming
the leg and the fields, with the trim's own explanation.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..analysis.trim import OperatingPoint, TrimError, trim_glide, trim_level_flight
from ..model import GliderModel, ballasted
from ..params import Vehicle, load_vehicle
from .spec import (
    GlideLeg,
    Leg,
    Mission,
    MissionFileError,
    PropelledLeg,
    SurfaceLeg,
    check_mission,
    file_label,
    leg_label,
    load_mission,
)


@dataclass(frozen=True)
class LegPlan:
    """The set points of one leg.

    ``dive`` and ``climb`` (glide legs) and ``level`` (propelled legs) are trimmed
    operating points; ``commands`` (surface and drift legs) are constant inputs by the
    model's input names, in SI units and radians.
    """

    index: int
    leg: Leg
    dive: OperatingPoint | None = None
    climb: OperatingPoint | None = None
    level: OperatingPoint | None = None
    commands: dict[str, float] | None = None

    @property
    def label(self) -> str:
        return leg_label(self.leg, self.index)


@dataclass(frozen=True)
class MissionPlan:
    """A mission, the model it is flown on and the set points of each leg, in order."""

    mission: Mission
    model: GliderModel
    legs: tuple[LegPlan, ...]


def plan_mission(mission: Mission | str | Path, model: GliderModel | None = None, *,
                 allow_unphysical: bool = False) -> MissionPlan:
    """Trim the set points of every leg of a mission.

    Parameters
    ----------
    mission
        A :class:`Mission`, a built-in mission name or a mission TOML path.
    model
        The model to trim on; by default the mission's vehicle
        (:func:`hugsim.params.load_vehicle`) as the mission's model kind.
    allow_unphysical
        Accept a physically inconsistent vehicle (with a warning) when loading it.
    """
    if not isinstance(mission, Mission):
        mission = load_mission(mission)
    check_mission(mission)
    where = file_label(mission.source)
    if model is None:
        vehicle = load_vehicle(mission.vehicle, allow_unphysical=allow_unphysical)
        try:
            model = mission_model(mission, vehicle)
        except ValueError as exc:
            raise MissionFileError(f"{where}: model = {mission.kind!r}: {exc}") from None
    return MissionPlan(mission, model, tuple(
        _plan_leg(model, leg, index, where) for index, leg in enumerate(mission.legs, 1)))


def mission_model(mission: Mission, vehicle: Vehicle) -> GliderModel:
    """The mission's vehicle as its model kind in its environment, with gsw's gravity at
    the start position; with ``ballast_depth_m``, ballasted neutral at that depth in the
    environment's water (:func:`hugsim.model.ballasted`)."""
    sea, place = mission.sea(), mission.place
    gravity = place.gravity_ms2() if place.located else None
    if mission.ballast_depth_m is not None:
        vehicle = ballasted(vehicle, sea, mission.ballast_depth_m, gravity_ms2=gravity)
    return GliderModel(vehicle, mission.kind, environment=sea, gravity_ms2=gravity)


def _plan_leg(model: GliderModel, leg: Leg, index: int, where: str) -> LegPlan:
    at = f"{where}: {leg_label(leg, index)}"
    if isinstance(leg, GlideLeg):
        fields = (f"glide_angle_deg = {leg.glide_angle_deg!r}, "
                  f"speed_ms = {leg.speed_ms!r}")
        # each half trimmed where the water works against it most: the dive at the bottom
        # turn (the densest water it meets), the climb at the top turn (the lightest)
        dive = _trim(at, f"{fields}: the dive", trim_glide, model, -leg.glide_angle_deg,
                     leg.speed_ms, depth_m=leg.bottom_depth_m)
        climb = _trim(at, f"{fields}: the climb", trim_glide, model, leg.glide_angle_deg,
                      leg.speed_ms, depth_m=leg.top_depth_m)
        return LegPlan(index, leg, dive=dive, climb=climb)
    if isinstance(leg, PropelledLeg):
        level = _trim(at, f"speed_ms = {leg.speed_ms!r}: the level flight", trim_level_flight,
                      model, leg.speed_ms, pitch_control="elevator", depth_m=leg.depth_m)
        return LegPlan(index, leg, level=level)
    commands = dict.fromkeys(model.input_names, 0.0)
    if isinstance(leg, SurfaceLeg):
        limits = model.input_limits()
        commands["buoyancy_change"] = float(limits["buoyancy_change"][1])
        commands["mass_shift"] = float(limits["mass_shift"][0])  # positive = forward
        return LegPlan(index, leg, commands=commands)
    return LegPlan(index, leg, commands=commands)  # a drift leg: thruster and fins off


def _trim(at: str, what: str, trim, *args, **kwargs) -> OperatingPoint:
    try:
        return trim(*args, **kwargs)
    except TrimError as exc:
        raise MissionFileError(f"{at}: {what} cannot be trimmed: {exc}") from None
