"""The package layout follows Fig. 1: imports run along the signal flow, only ``traffic/`` talks
to SUMO, and no function grows past about 60 lines (issue 9).

Units are the top-level modules and packages of ``acc_sumo``. The leaves (``signals``,
``checks``, ``kinematics``) import nothing of ours; the blocks (``sensors``, ``controller``,
``vehicle``, ``safety``) import only the leaves and themselves; ``scenario`` is the
configuration of the blocks (it may import their parameter types); ``traffic`` reads the
scenario; ``metrics`` and ``figures`` read the blocks' parameter types; ``faults`` wraps a
perception (so it may import ``sensors``); ``simulation`` assembles the loop; ``studies`` are
its clients; ``cli`` may import anything. Every import counts, also those inside functions.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "acc_sumo"
LEAVES = {"signals", "checks", "kinematics"}
BLOCKS = {"sensors", "controller", "vehicle", "safety"}
LOOP = LEAVES | BLOCKS | {"faults", "scenario", "traffic", "metrics"}
"""What the loop assembles."""
ALLOWED: dict[str, set[str]] = {
    **{leaf: set() for leaf in LEAVES},
    **{block: LEAVES for block in BLOCKS},
    "faults": LEAVES | {"sensors"},
    "scenario": LEAVES | BLOCKS | {"faults"},
    "traffic": LEAVES | {"scenario"},
    "metrics": LEAVES | BLOCKS,
    "figures": LEAVES | BLOCKS | {"metrics"},
    "simulation": LOOP,
    "studies": LOOP | {"simulation", "figures"},
    "cli": LOOP | {"simulation", "figures", "studies"},
    "__main__": {"cli"},
}
SUMO_MODULES = {"libsumo", "traci", "sumolib"}
MAX_FUNCTION_LINES = 60


def _modules() -> list[Path]:
    return sorted(PACKAGE.rglob("*.py"))


def _unit(path: Path) -> str:
    relative = path.relative_to(PACKAGE)
    return relative.parts[0].removesuffix(".py")


def _imports(path: Path) -> set[str]:
    """Fully qualified names of every module ``path`` imports (relative imports resolved)."""
    tree = ast.parse(path.read_text())
    package = ".".join(("acc_sumo", *path.relative_to(PACKAGE).parent.parts))
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.rsplit(".", node.level - 1)[0] if node.level > 1 else package
                module = f"{base}.{node.module}" if node.module else base
            else:
                module = node.module or ""
            names.add(module)
            names.update(f"{module}.{alias.name}" for alias in node.names)
    return names


def _edges() -> dict[str, set[str]]:
    """Unit -> units it imports (other than itself)."""
    edges: dict[str, set[str]] = {}
    for path in _modules():
        unit = _unit(path)
        targets = {name.split(".")[1] for name in _imports(path) if name.startswith("acc_sumo.")}
        known = {t for t in targets if (PACKAGE / t).is_dir() or (PACKAGE / f"{t}.py").exists()}
        edges.setdefault(unit, set()).update(known - {unit})
    return edges


def test_every_unit_has_a_rule():
    assert set(_edges()) - {"__init__"} <= set(ALLOWED), "add the new unit to ALLOWED"


@pytest.mark.parametrize("unit", sorted(ALLOWED))
def test_imports_run_along_the_signal_flow(unit):
    forbidden = _edges().get(unit, set()) - ALLOWED[unit]
    assert not forbidden, f"acc_sumo.{unit} must not import {sorted(forbidden)}"


def test_no_import_cycle_between_units():
    edges = _edges()
    visiting, done = set(), set()

    def visit(unit: str, path: list[str]) -> None:
        assert unit not in visiting, f"import cycle: {' -> '.join([*path, unit])}"
        if unit in done:
            return
        visiting.add(unit)
        for target in edges.get(unit, ()):
            visit(target, [*path, unit])
        visiting.discard(unit)
        done.add(unit)

    for unit in edges:
        visit(unit, [])


def test_only_traffic_imports_sumo():
    offenders = [
        str(path.relative_to(PACKAGE))
        for path in _modules()
        if _unit(path) != "traffic"
        and {name.split(".")[0] for name in _imports(path)} & SUMO_MODULES
    ]
    assert not offenders


def test_the_rule_catches_a_forbidden_edge(tmp_path):
    """The walker sees imports inside functions too (a check that cannot fail is no check)."""
    probe = PACKAGE / "sensors" / "_probe_forbidden.py"
    probe.write_text("def f():\n    from acc_sumo.traffic import sumo\n    return sumo\n")
    try:
        assert "traffic" in _edges()["sensors"]
    finally:
        probe.unlink()


def _long_functions() -> list[str]:
    found = []
    for path in _modules():
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                length = node.end_lineno - node.lineno + 1
                if length > MAX_FUNCTION_LINES:
                    where = path.relative_to(PACKAGE)
                    found.append(f"{where}:{node.lineno} {node.name} ({length} lines)")
    return found


def test_no_function_is_longer_than_about_sixty_lines():
    assert not _long_functions(), "\n".join(_long_functions())
