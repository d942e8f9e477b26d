"""The sensor settings of a scenario file: the frozen dataclasses of ``acc_sumo.sensors``,
read from ``[sensors]`` through pydantic models made from them.

The dataclasses stay the one home of each setting's default, docstring and check
(``__post_init__``, :mod:`acc_sumo.checks`); :func:`settings_model` reflects their fields into a
pydantic model, so the file takes file types, refuses unknown keys and gets a JSON Schema, and
:data:`SETTINGS_FIELDS` adds where the file is stricter than the dataclass.
"""

from __future__ import annotations

import ast
import dataclasses
import inspect
import itertools
import textwrap
import typing
from typing import Annotated, Any, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    PlainValidator,
    Strict,
    TypeAdapter,
    create_model,
)

from acc_sumo.checks import ParameterError
from acc_sumo.scenario.limits import MAX_RADAR_SLOTS, MAX_SENSOR_LATENCY_S
from acc_sumo.scenario.vocabulary import LowHigh, Number, Problem, Say, Text, Whole
from acc_sumo.sensors.settings import (
    WEATHER_FACTORS,
    CameraSettings,
    RadarSettings,
    SensorSettings,
)

__all__ = ["SETTINGS_FIELDS", "FromModel", "Sensors", "from_model", "settings_model"]


class FromModel:
    """Metadata of :func:`from_model`: the frozen dataclass ``target`` read through the
    pydantic ``model`` (the loader follows it to word errors inside the table)."""

    def __init__(self, target: type, model: type[BaseModel]) -> None:
        self.target = target
        self.model = model
        self.adapter: TypeAdapter[BaseModel] = TypeAdapter(model)

    def build(self, value: Any) -> Any:
        """``value`` (a table) read with the model, then built into the dataclass; an instance
        of the dataclass is taken as it is."""
        if isinstance(value, self.target):
            return value
        fields = dict(self.adapter.validate_python(value))
        try:
            return self.target(**fields)
        except ValueError as error:
            raise self.problem(error) from None

    def problem(self, error: ValueError) -> Problem:
        """The dataclass's complaint under the field it names (a
        :class:`~acc_sumo.checks.ParameterError` of ``target``), else under the whole table."""
        names = {f.name for f in dataclasses.fields(self.target)}
        if (
            isinstance(error, ParameterError)
            and error.owner == self.target.__name__
            and error.field in names
        ):
            return Problem(((error.field,), error.reason))
        return Problem(((), str(error)))


def from_model(target: type, model: type[BaseModel]) -> Any:
    """``Annotated`` type of a frozen settings dataclass read from a table through ``model``;
    the dataclass's ``__post_init__`` makes the final checks, and its
    :class:`~acc_sumo.checks.ParameterError` is reported under the field it names. The JSON
    Schema is the model's."""
    marker = FromModel(target, model)
    return Annotated[target, marker, PlainValidator(marker.build, json_schema_input_type=model)]


_LATENCY = Annotated[
    float, Strict(), Field(le=MAX_SENSOR_LATENCY_S), Say(why="frames wait in memory this long")
]
SETTINGS_FIELDS: dict[tuple[type, str], Any] = {
    (RadarSettings, "slots"): Annotated[
        int, Strict(), Field(le=MAX_RADAR_SLOTS), Say(why="one record per slot and cycle")
    ],
    (RadarSettings, "latency_s"): _LATENCY,
    (CameraSettings, "latency_s"): _LATENCY,
    (SensorSettings, "weather"): Annotated[Literal[tuple(WEATHER_FACTORS)], Say(noun="weather")],
}
"""Where the file is stricter than the dataclass: the limits above, and the weather names."""


def _attribute_docs(cls: type) -> dict[str, str]:
    """The docstring written under each field of ``cls`` (empty if the source is missing)."""
    try:
        tree = ast.parse(textwrap.dedent(inspect.getsource(cls)))
    except (OSError, TypeError):
        return {}
    body = tree.body[0].body if tree.body and isinstance(tree.body[0], ast.ClassDef) else []
    docs = {}
    for node, after in itertools.pairwise(body):
        if (
            isinstance(node, ast.AnnAssign)
            and isinstance(node.target, ast.Name)
            and isinstance(after, ast.Expr)
            and isinstance(after.value, ast.Constant)
            and isinstance(after.value.value, str)
        ):
            docs[node.target.id] = inspect.cleandoc(after.value.value)
    return docs


def _toml_type(hint: Any) -> Any:
    """The file-model type of a settings field typed ``hint``."""
    if dataclasses.is_dataclass(hint):
        return from_model(hint, settings_model(hint))
    simple = {float: Number, int: Whole, str: Text, bool: Annotated[bool, Strict()]}
    if hint in simple:
        return simple[hint]
    if hint == tuple[float, float]:
        return LowHigh
    raise TypeError(f"no scenario-file type for settings fields of type {hint!r}")


def settings_model(cls: type) -> type[BaseModel]:
    """The pydantic model of the frozen settings dataclass ``cls``: the same fields, defaults
    and docstrings (the dataclass stays their one home), file types, and the file's limits."""
    hints = typing.get_type_hints(cls)
    docs = _attribute_docs(cls)
    fields: dict[str, Any] = {}
    for f in dataclasses.fields(cls):
        annotation = SETTINGS_FIELDS.get((cls, f.name)) or _toml_type(hints[f.name])
        if f.default is not dataclasses.MISSING:
            default = Field(default=f.default, description=docs.get(f.name))
        else:
            default = Field(default_factory=f.default_factory, description=docs.get(f.name))
        fields[f.name] = (annotation, default)
    config = ConfigDict(extra="forbid", allow_inf_nan=False, frozen=True)
    return create_model(
        cls.__name__, __config__=config, __doc__=inspect.getdoc(cls), __module__=__name__, **fields
    )


Sensors = from_model(SensorSettings, settings_model(SensorSettings))
