"""The one parameter-check helper of the frozen parameter dataclasses (STYLE point 4).

Every block's ``__post_init__`` uses these, so a bad value is reported the same way everywhere:
``ClassName.field must be <rule>, got <value>``. A leaf module: any package may import it.
"""

from __future__ import annotations

import math
from dataclasses import fields


def check_finite(obj: object) -> None:
    """Raise ValueError if any number field (also inside a tuple) is NaN or infinite."""
    for f in fields(obj):  # type: ignore[arg-type]
        value = getattr(obj, f.name)
        for item in value if isinstance(value, tuple) else (value,):
            is_number = isinstance(item, float | int) and not isinstance(item, bool)
            if is_number and not math.isfinite(item):
                raise ValueError(f"{type(obj).__name__}.{f.name} must be finite, got {value!r}")


def require(condition: bool, obj: object, name: str, rule: str) -> None:
    """Raise ValueError naming the field and the rule it breaks."""
    if not condition:
        value = getattr(obj, name)
        raise ValueError(f"{type(obj).__name__}.{name} must be {rule}, got {value!r}")


def require_probability(obj: object, name: str) -> None:
    """The field is a probability in [0, 1]."""
    value = getattr(obj, name)
    require(0.0 <= value <= 1.0, obj, name, "a probability in [0, 1]")
