"""Missions: a TOML list of legs (glide yo-yos, propelled transects, surfacing, drifting),
trimmed set points for each, and the sampled mission logic that flies them.

    from hugsim.mission import run_mission
    flown = run_mission("hug-survey")
    flown.legs            # per-leg times, energy per consumer and checks
    flown.result          # a SimResult with per-sample leg and phase
"""

from .plan import LegPlan, MissionPlan, plan_mission
from .run import PHASES, MissionResult, run_mission
from .spec import (
    LEG_MODES,
    DriftLeg,
    GlideLeg,
    InitialConditions,
    Leg,
    Mission,
    MissionFileError,
    PropelledLeg,
    SurfaceLeg,
    check_mission,
    load_mission,
    mission_from_dict,
    mission_names,
)

__all__ = [
    "LEG_MODES", "PHASES", "DriftLeg", "GlideLeg", "InitialConditions", "Leg", "LegPlan",
    "Mission", "MissionFileError", "MissionPlan", "MissionResult", "PropelledLeg",
    "SurfaceLeg", "check_mission", "load_mission", "mission_from_dict", "mission_names",
    "plan_mission", "run_mission",
]
