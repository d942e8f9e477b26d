"""The choices ``--help`` shows are written out in ``acc_sumo.cli.choices``; they must stay equal
to the ones the blocks define, and the module must stay free of imports."""

from __future__ import annotations

import ast
from pathlib import Path

from acc_sumo.cli import choices


def test_the_written_out_choices_equal_the_blocks_own():
    from acc_sumo.controller import CONTROLLERS, FOLLOW_LAWS, SOLVERS, SUMO_PEERS
    from acc_sumo.safety import AUTHORITY_PROFILES
    from acc_sumo.simulation import PROFILES, SENSORS
    from acc_sumo.traffic.options import SUMO_OUTPUTS

    assert tuple(CONTROLLERS) == choices.CONTROLLERS
    assert tuple(FOLLOW_LAWS) == choices.FOLLOW_LAWS
    assert tuple(SUMO_PEERS) == choices.SUMO_PEERS
    assert tuple(SOLVERS) == choices.SOLVERS
    assert tuple(SENSORS) == choices.SENSORS
    assert tuple(SUMO_OUTPUTS) == choices.SUMO_OUTPUTS
    assert tuple(AUTHORITY_PROFILES) == choices.AUTHORITY_PROFILES
    assert tuple(PROFILES) == choices.PROFILES


def test_the_choices_module_imports_nothing():
    tree = ast.parse(Path(choices.__file__).read_text())
    imported = [
        node
        for node in ast.walk(tree)
        if isinstance(node, ast.Import | ast.ImportFrom) and node.module != "__future__"
    ]
    assert not imported
