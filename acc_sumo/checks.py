"""The parameter checks of the frozen dataclasses of ``acc_sumo``.

Every frozen dataclass with a ``__post_init__`` validates through these helpers
(``tests/test_checks.py`` walks the package to keep it so), so a bad value is reported the same
way everywhere: ``ClassName.field must be <rule>, got <value>``, raised as a
:class:`ParameterError` whose attributes name the field, so the scenario loader reports the
value under its key without reading the text. A leaf module: any package may import it.
"""

from __future__ import annotations

import math
from collections.abc import Collection
from dataclasses import fields
from typing import Any


class ParameterError(ValueError):
    """A parameter that breaks its rule: ``<owner>.<field> must be <rule>, got <value>``."""

    def __init__(self, owner: str, field: str, rule: str, value: Any) -> None:
        super().__init__(f"{owner}.{field} must be {rule}, got {value!r}")
        self.owner = owner
        """Name of the dataclass, e.g. ``RadarSettings``."""
        self.field = field
        """Name of the offending field, e.g. ``fov_deg``."""
        self.rule = rule
        """What the field must be, e.g. ``in (0, 360)``."""
        self.value = value
        """The offending value (for :func:`check_finite`, the whole field, tuple or not)."""

    @property
    def reason(self) -> str:
        """The message without its ``owner.field`` subject: ``must be <rule>, got <value>``."""
        return f"must be {self.rule}, got {self.value!r}"

    def __reduce__(self) -> tuple[Any, ...]:
        # Rebuilt from the four attributes, so it survives pickling (a batch worker's error).
        return type(self), (self.owner, self.field, self.rule, self.value)


def require(condition: bool, obj: object, name: str, rule: str) -> None:
    """Raise :class:`ParameterError` for field ``name`` of ``obj`` unless ``condition`` holds."""
    if not condition:
        raise ParameterError(type(obj).__name__, name, rule, getattr(obj, name))


def check_finite(obj: object) -> None:
    """Every number field (also inside a tuple) is finite: neither NaN nor infinite."""
    for f in fields(obj):  # type: ignore[arg-type]
        value = getattr(obj, f.name)
        for item in value if isinstance(value, tuple) else (value,):
            is_number = isinstance(item, float | int) and not isinstance(item, bool)
            require(not is_number or math.isfinite(item), obj, f.name, "finite")


def require_positive(obj: object, *names: str) -> None:
    """Each named field is ``> 0``."""
    for name in names:
        require(getattr(obj, name) > 0, obj, name, "> 0")


def require_non_negative(obj: object, *names: str) -> None:
    """Each named field is ``>= 0``."""
    for name in names:
        require(getattr(obj, name) >= 0, obj, name, ">= 0")


def require_probability(obj: object, name: str) -> None:
    """The field is a probability in [0, 1]."""
    value = getattr(obj, name)
    require(0.0 <= value <= 1.0, obj, name, "a probability in [0, 1]")


def require_one_of(obj: object, name: str, choices: Collection[Any]) -> None:
    """The field is one of ``choices`` (shown as given, e.g. a tuple of names)."""
    require(getattr(obj, name) in choices, obj, name, f"one of {choices}")


def require_pair(obj: object, name: str, *, strict: bool = True) -> None:
    """The field is a ``(low, high)`` pair with ``low < high`` (``low <= high`` if not
    ``strict``)."""
    pair = getattr(obj, name)
    ordered = len(pair) == 2 and (pair[0] < pair[1] if strict else pair[0] <= pair[1])
    sign = "<" if strict else "<="
    require(ordered, obj, name, f"a (low, high) pair with low {sign} high")
