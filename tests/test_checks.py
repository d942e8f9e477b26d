"""The one parameter check (``acc_sumo.checks``): one error type, one wording, used everywhere.

Every frozen dataclass of the package with a ``__post_init__`` validates through the helpers,
so a bad value reads ``ClassName.field must be <rule>, got <value>`` and the scenario loader
can report it under its key; the walk below keeps that claim of ``checks.py`` true.
"""

from __future__ import annotations

import ast
import math
import pickle
from dataclasses import dataclass
from pathlib import Path

import pytest

from acc_sumo import checks
from acc_sumo.checks import (
    ParameterError,
    check_finite,
    require,
    require_non_negative,
    require_one_of,
    require_pair,
    require_positive,
    require_probability,
)

PACKAGE = Path(checks.__file__).resolve().parent


def _is_frozen_dataclass(node: ast.ClassDef) -> bool:
    for decorator in node.decorator_list:
        if not isinstance(decorator, ast.Call):
            continue
        name = ast.unparse(decorator.func)
        frozen = any(
            k.arg == "frozen" and isinstance(k.value, ast.Constant) and k.value.value is True
            for k in decorator.keywords
        )
        if name.split(".")[-1] == "dataclass" and frozen:
            return True
    return False


def _check_names(tree: ast.Module) -> set[str]:
    """Names a module binds to ``acc_sumo.checks`` or to one of its helpers."""
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module == "acc_sumo.checks":
            names.update(alias.asname or alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module == "acc_sumo":
            names.update(a.asname or a.name for a in node.names if a.name == "checks")
        elif isinstance(node, ast.Import):
            names.update(a.asname for a in node.names if a.name == "acc_sumo.checks" and a.asname)
    return names


def _calls(post_init: ast.FunctionDef, names: set[str]) -> list[str]:
    """The calls of ``post_init`` to those names: ``require(...)`` or ``checks.require(...)``."""
    called = []
    for node in ast.walk(post_init):
        if isinstance(node, ast.Call):
            func = node.func.value if isinstance(node.func, ast.Attribute) else node.func
            if isinstance(func, ast.Name) and func.id in names:
                called.append(ast.unparse(node.func))
    return called


def _post_inits() -> list[tuple[str, ast.FunctionDef, set[str]]]:
    """``(module:Class, __post_init__, check helper names)`` of every frozen dataclass."""
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        helpers = _check_names(tree)
        for node in ast.walk(tree):
            if isinstance(node, ast.ClassDef) and _is_frozen_dataclass(node):
                for item in node.body:
                    if isinstance(item, ast.FunctionDef) and item.name == "__post_init__":
                        where = f"{path.relative_to(PACKAGE.parent)}:{node.name}"
                        found.append((where, item, helpers))
    return found


POST_INITS = _post_inits()


def test_the_walk_finds_the_parameter_dataclasses():
    names = {where.rsplit(":", 1)[1] for where, _, _ in POST_INITS}
    assert {"VehicleParams", "RadarSettings", "MpcParams", "Timing", "SpacingParams"} <= names
    assert len(POST_INITS) >= 20


@pytest.mark.parametrize(
    ("post_init", "helpers"),
    [(item, helpers) for _, item, helpers in POST_INITS],
    ids=[where for where, _, _ in POST_INITS],
)
def test_every_post_init_validates_through_checks(post_init, helpers):
    raises = [ast.unparse(n) for n in ast.walk(post_init) if isinstance(n, ast.Raise)]
    assert _calls(post_init, helpers), "validate with acc_sumo.checks (require, ...)"
    assert not raises, f"raise through acc_sumo.checks, not directly: {raises}"


def test_the_walk_catches_a_hand_written_check():
    tree = ast.parse(
        "from dataclasses import dataclass\n"
        "from acc_sumo.checks import require\n"
        "@dataclass(frozen=True)\n"
        "class P:\n"
        "    x: float = 1.0\n"
        "    def __post_init__(self):\n"
        "        if self.x < 0:\n"
        "            raise ValueError('x must be >= 0')\n"
    )
    (cls,) = [n for n in ast.walk(tree) if isinstance(n, ast.ClassDef)]
    assert _is_frozen_dataclass(cls)
    post_init = cls.body[1]
    assert not _calls(post_init, _check_names(tree))
    assert any(isinstance(n, ast.Raise) for n in ast.walk(post_init))


# --------------------------------------------------------------------------------------------
# The helpers


@dataclass(frozen=True)
class Example:
    speed_mps: float = 1.0
    gap_m: float = 0.0
    band: tuple[float, float] = (0.0, 1.0)
    mode: str = "a"
    on: bool = True


def test_the_error_names_owner_field_rule_and_value():
    with pytest.raises(ParameterError) as caught:
        require(False, Example(speed_mps=-2.0), "speed_mps", "> 0")
    error = caught.value
    assert isinstance(error, ValueError)
    assert str(error) == "Example.speed_mps must be > 0, got -2.0"
    assert (error.owner, error.field, error.rule, error.value) == (
        "Example",
        "speed_mps",
        "> 0",
        -2.0,
    )
    assert error.reason == "must be > 0, got -2.0"


def test_the_error_survives_pickling():
    error = ParameterError("Example", "mode", "one of ('a', 'b')", "c")
    copy = pickle.loads(pickle.dumps(error))
    assert (copy.owner, copy.field, copy.rule, copy.value, str(copy)) == (
        "Example",
        "mode",
        "one of ('a', 'b')",
        "c",
        str(error),
    )


@pytest.mark.parametrize(
    ("check", "obj", "field", "message"),
    [
        (check_finite, Example(gap_m=math.inf), "gap_m", "Example.gap_m must be finite, got inf"),
        (
            check_finite,
            Example(band=(0.0, math.nan)),
            "band",
            "Example.band must be finite, got (0.0, nan)",
        ),
        (
            lambda o: require_positive(o, "speed_mps", "gap_m"),
            Example(),
            "gap_m",
            "Example.gap_m must be > 0, got 0.0",
        ),
        (
            lambda o: require_non_negative(o, "gap_m"),
            Example(gap_m=-1.0),
            "gap_m",
            "Example.gap_m must be >= 0, got -1.0",
        ),
        (
            lambda o: require_probability(o, "speed_mps"),
            Example(speed_mps=1.5),
            "speed_mps",
            "Example.speed_mps must be a probability in [0, 1], got 1.5",
        ),
        (
            lambda o: require_one_of(o, "mode", ("a", "b")),
            Example(mode="c"),
            "mode",
            "Example.mode must be one of ('a', 'b'), got 'c'",
        ),
        (
            lambda o: require_pair(o, "band"),
            Example(band=(1.0, 1.0)),
            "band",
            "Example.band must be a (low, high) pair with low < high, got (1.0, 1.0)",
        ),
        (
            lambda o: require_pair(o, "band", strict=False),
            Example(band=(2.0, 1.0)),
            "band",
            "Example.band must be a (low, high) pair with low <= high, got (2.0, 1.0)",
        ),
    ],
    ids=[
        "inf",
        "nan-in-tuple",
        "positive",
        "non-negative",
        "probability",
        "one-of",
        "pair",
        "pair-loose",
    ],
)
def test_each_helper_words_its_rule(check, obj, field, message):
    with pytest.raises(ParameterError) as caught:
        check(obj)
    assert (caught.value.field, str(caught.value)) == (field, message)


def test_valid_values_pass():
    example = Example()
    check_finite(example)  # a bool and a string are not numbers
    require_non_negative(example, "gap_m")
    require_probability(example, "speed_mps")
    require_one_of(example, "mode", ("a",))
    require_pair(example, "band")
    require_pair(Example(band=(1.0, 1.0)), "band", strict=False)


def test_a_real_block_reports_the_field():
    from acc_sumo.controller.spacing import SpacingParams

    with pytest.raises(ParameterError) as caught:
        SpacingParams(min_spacing_m=0.0)
    assert (caught.value.owner, caught.value.field) == ("SpacingParams", "min_spacing_m")
    assert str(caught.value) == "SpacingParams.min_spacing_m must be > 0, got 0.0"
