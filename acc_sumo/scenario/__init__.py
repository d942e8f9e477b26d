"""Scenario files: TOML in, typed and validated :class:`Scenario` objects out."""

from acc_sumo.scenario.spec import (
    PRESETS,
    EgoSpec,
    LaneChange,
    PedestrianSpec,
    RoadSpec,
    Scenario,
    ScenarioError,
    VehicleSpec,
    load_scenario,
    parse_scenario,
)

__all__ = [
    "PRESETS",
    "EgoSpec",
    "LaneChange",
    "PedestrianSpec",
    "RoadSpec",
    "Scenario",
    "ScenarioError",
    "VehicleSpec",
    "load_scenario",
    "parse_scenario",
]
