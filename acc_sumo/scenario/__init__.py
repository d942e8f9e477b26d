"""Scenario files: TOML in, typed and validated :class:`Scenario` objects out.

``spec`` holds the models (the file format), ``load`` reads and words problems, ``schema``
writes the JSON Schema of the scenario and sweep files.
"""

from acc_sumo.scenario.load import load_scenario, parse_scenario
from acc_sumo.scenario.spec import (
    PRESETS,
    EgoSpec,
    LaneChange,
    PedestrianSpec,
    RoadSpec,
    Scenario,
    ScenarioError,
    VehicleSpec,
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
