"""JSON Schemas of the scenario file and the sweep file, for editors (taplo / Even Better TOML).

Both schemas are generated from the models that validate the files (``spec.Scenario``,
``sweep_file.SweepFile``), so their keys, types, defaults, ranges and descriptions cannot drift
from what ``acc-sumo`` accepts. The
schema cannot express the checks that involve several keys (lanes against ``[road]``, start
positions, ...); those are made at load.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from pydantic import TypeAdapter

from acc_sumo.scenario.spec import Scenario
from acc_sumo.scenario.sweep_file import SweepFile

__all__ = ["SCHEMA_DIALECT", "scenario_schema", "sweep_schema", "write_schemas"]

SCHEMA_DIALECT = "https://json-schema.org/draft/2020-12/schema"
"""The JSON Schema version pydantic writes."""


def _schema(model: Any, title: str, description: str) -> dict[str, Any]:
    schema = TypeAdapter(model).json_schema(mode="validation")
    return {"$schema": SCHEMA_DIALECT, **schema, "title": title, "description": description}


def scenario_schema() -> dict[str, Any]:
    """JSON Schema of a scenario TOML file (``scenarios/*/*.toml``)."""
    return _schema(
        Scenario,
        "acc-sumo scenario",
        "One ACC test scenario: road, ego vehicle, scripted traffic and sensors, or the user's "
        "own SUMO set-up ([sumo]) with the ego on a route. Lengths in m, speeds in m/s, times "
        "in s.",
    )


def sweep_schema() -> dict[str, Any]:
    """JSON Schema of a sweep TOML file (``scenarios/sweeps/*.toml``)."""
    return _schema(
        SweepFile,
        "acc-sumo sweep",
        "A sweep: one base scenario, the keys to vary ([grid], [random]) and the controllers.",
    )


def write_schemas(out_dir: Path) -> list[Path]:
    """Write ``scenario.schema.json`` and ``sweep.schema.json`` into ``out_dir`` (created if
    needed); return their paths."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, schema in (("scenario", scenario_schema()), ("sweep", sweep_schema())):
        path = out_dir / f"{name}.schema.json"
        path.write_text(json.dumps(schema, indent=2) + "\n", encoding="utf-8")
        paths.append(path)
    return paths
