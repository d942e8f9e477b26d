"""``acc-sumo schema``: JSON Schema files of the scenario and sweep TOML files."""

from __future__ import annotations

import argparse
from pathlib import Path

from acc_sumo.cli.options import add_force, add_out, prepare_out_dir


def add_parser(commands: argparse._SubParsersAction) -> None:
    schema = commands.add_parser(
        "schema",
        help="write JSON Schema files for scenario and sweep files (editor validation)",
        description="Write scenario.schema.json and sweep.schema.json: the JSON Schema of the "
        "scenario and sweep TOML files, for editors that validate TOML as it is typed "
        "(e.g. Even Better TOML / taplo, see the README).",
    )
    add_out(schema, "schemas")
    add_force(schema)
    schema.set_defaults(handler=schema_command)


def schema_command(args: argparse.Namespace) -> int:
    from acc_sumo.scenario.schema import write_schemas

    out = prepare_out_dir(Path(args.out), "schema", args.force)
    for path in write_schemas(out):
        print(f"wrote {path}")
    return 0
