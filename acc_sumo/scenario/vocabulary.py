"""The vocabulary of the file models: the error they raise and the types of their keys.

A scenario problem is one :class:`ScenarioError` line; a validator raises :class:`Problem`
items, which the loader (:mod:`acc_sumo.scenario.load`) turns into that line, worded as
:class:`Say` metadata asks. The annotated types below (``Speed``, ``Lane``, ``SumoId``, ...)
are the keys' types of the scenario file and of the sweep file
(:mod:`acc_sumo.scenario.sweep_file`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import pydantic.dataclasses
from pydantic import ConfigDict, Field, Strict

from acc_sumo.scenario.limits import MAX_SPEED_MPS, SEED_MAX, SUMO_ID_PATTERN


class ScenarioError(Exception):
    """A scenario file that cannot be used, with the file, the dotted key and the reason.

    ``str(error)`` reads ``"<path>: <key>: <message>"``; the key part is left out for
    problems with the whole file, the path part when no file is involved.
    """

    def __init__(self, path: Path | None, key: str, message: str) -> None:
        super().__init__(path, key, message)
        self.path: Path | None = path
        """The scenario file, or None for data that did not come from a file."""
        self.key: str = key
        """Dotted key of the offending value, e.g. ``vehicles[1].lane``; "" for the whole file."""
        self.message: str = message
        """What is wrong, in plain words."""

    def __str__(self) -> str:
        parts = [str(self.path)] if self.path is not None else []
        if self.key:
            parts.append(self.key)
        parts.append(self.message)
        return ": ".join(parts)


Loc = tuple[str | int, ...]
"""Where a value sits below the value being validated: keys and list indices."""


class Problem(ValueError):
    """Raised by a validator: one or more ``(loc, message)`` pairs, ``loc`` relative to the
    value the validator checks. The loader turns the first one in file order into the error."""

    def __init__(self, *items: tuple[Loc, str]) -> None:
        super().__init__("; ".join(message for _, message in items))
        self.items: tuple[tuple[Loc, str], ...] = items


class Say:
    """``Annotated[..., Say(...)]``: how the loader words an error of this value.

    ``noun`` names a key or a choice ("preset", "distribution"); ``why`` gives the reason of an
    upper bound; ``hint`` is added when a table was written where an array belongs; ``parts``
    gives ``(name, unit)`` of each item of a fixed-size array; keyword ``texts`` replace the
    message of one pydantic error type (``too_short=...``), with ``{got}`` the value in words
    and ``{input}`` the value itself.
    """

    def __init__(
        self,
        *,
        noun: str = "",
        why: str = "",
        hint: str = "",
        parts: tuple[tuple[str, str], ...] = (),
        **texts: str,
    ) -> None:
        self.noun, self.why, self.hint, self.parts, self.texts = noun, why, hint, parts, texts


MODEL_CONFIG = ConfigDict(extra="forbid", allow_inf_nan=False, use_attribute_docstrings=True)
"""Every file model: unknown keys refused, numbers finite, attribute docstrings as descriptions."""


def file_model(cls: type) -> Any:
    """Decorator: ``cls`` as a frozen pydantic dataclass with :data:`MODEL_CONFIG`."""
    return pydantic.dataclasses.dataclass(frozen=True, config=MODEL_CONFIG)(cls)


def _drop_default(schema: dict[str, Any]) -> None:
    schema.pop("default", None)


def absent() -> Any:
    """Default of a key that may be left out and is then None (no ``null`` in the schema)."""
    return Field(default=None, json_schema_extra=_drop_default)


Number = Annotated[float, Strict()]
"""A finite number; an integer is read as a float, a string or boolean is refused."""
Positive = Annotated[float, Strict(), Field(gt=0)]
NonNegative = Annotated[float, Strict(), Field(ge=0)]
Whole = Annotated[int, Strict()]
"""An integer; ``2.0`` is refused."""
Text = Annotated[str, Strict(), Field(pattern=r"\S")]
"""A string with at least one visible character."""
Seed = Annotated[
    int,
    Strict(),
    Field(ge=0, le=SEED_MAX),
    Say(
        greater_than_equal=f"must be between 0 and {SEED_MAX}, got {{input}}",
        less_than_equal=f"must be between 0 and {SEED_MAX}, got {{input}}",
    ),
]
"""A random seed SUMO accepts."""
SumoId = Annotated[
    str,
    Strict(),
    Field(pattern=SUMO_ID_PATTERN),
    Say(
        string_pattern_mismatch="'{input}' is not an id SUMO accepts: no spaces and none of "
        "| \\ ' \" ; , < > &"
    ),
]
Lane = Annotated[
    int,
    Strict(),
    Field(ge=0),
    Say(greater_than_equal="lane {input} does not exist: lanes are numbered from 0, the rightmost"),
]
"""A lane index, 0 = rightmost; checked against ``road.lanes`` once the road is known."""
SPEED_WHY = "the top speed of SUMO's vehicle types"
"""Why a speed stops at ``MAX_SPEED_MPS`` (the reason the loader gives with the bound)."""
Speed = Annotated[float, Strict(), Field(ge=0, le=MAX_SPEED_MPS), Say(why=SPEED_WHY)]
"""A speed SUMO can drive (m/s)."""
Length = Annotated[float, Strict(), Field(gt=0)]
_PAIR = "expected a [time_s, speed_mps] pair, got {got}"
ProfilePoint = Annotated[
    tuple[NonNegative, Speed],
    Say(parts=(("time", "s"), ("speed", "m/s")), tuple_type=_PAIR, too_short=_PAIR, too_long=_PAIR),
]
_LOW_HIGH = "expected a [low, high] pair of numbers, got {got}"
LowHigh = Annotated[
    tuple[Number, Number], Say(tuple_type=_LOW_HIGH, too_short=_LOW_HIGH, too_long=_LOW_HIGH)
]


def fmt(x: float) -> str:
    """A number as a person would write it: 7.5, 3000, 0.05."""
    return f"{x:g}"
