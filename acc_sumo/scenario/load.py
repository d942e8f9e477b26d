"""TOML in, validated models out; every problem as one :class:`ScenarioError` line.

The models of :mod:`acc_sumo.scenario.spec` (and the sweep file's,
:mod:`acc_sumo.scenario.sweep_file`) validate; this module reads the file and words pydantic's
findings for a person: the file, the dotted key (``vehicles[1].speed_profile[2]``) and what is
wrong, with the allowed range and its unit, the type in words, and a close match for a mistyped
key. Of several problems, the one that comes first in the file is reported.
"""

from __future__ import annotations

import dataclasses
import difflib
import functools
import os
import tomllib
import types
import typing
from collections.abc import Callable
from datetime import date, datetime, time
from pathlib import Path
from typing import Any, TypeVar

from pydantic import BaseModel, TypeAdapter, ValidationError
from pydantic.fields import FieldInfo
from pydantic.json_schema import SkipJsonSchema

from acc_sumo.scenario.settings_models import FromModel
from acc_sumo.scenario.spec import Scenario
from acc_sumo.scenario.vocabulary import Loc, Problem, Say, ScenarioError

__all__ = ["load_scenario", "parse_scenario", "read_toml", "validate"]

T = TypeVar("T")


def load_scenario(path: str | os.PathLike[str]) -> Scenario:
    """Read and validate a scenario TOML file; raise :class:`ScenarioError` on any problem."""
    p = Path(path)
    return parse_scenario(read_toml(p, "scenario"), p)


def parse_scenario(data: dict[str, Any], path: Path | None = None) -> Scenario:
    """Validate already-parsed TOML data; raise :class:`ScenarioError` on the first problem."""
    if not isinstance(data, dict):
        raise ScenarioError(path, "", f"expected a table of settings, got {describe(data)}")
    if "source" in data:  # a field of Scenario, but not a key of the file
        raise ScenarioError(path, "source", "unknown key 'source'")
    return validate(Scenario, {**data, "source": path}, path)


def read_toml(path: Path, kind: str) -> dict[str, Any]:
    """The parsed TOML of a ``kind`` ("scenario", "sweep") file; a leading byte-order mark is
    allowed. Raises :class:`ScenarioError` (key "") if it cannot be read or parsed."""
    if not path.exists():
        raise ScenarioError(path, "", f"{kind} file not found")
    try:
        raw = path.read_bytes()
    except OSError as e:
        raise ScenarioError(path, "", f"cannot read {kind} file: {e.strerror or e}") from e
    try:
        text = raw.decode("utf-8-sig")  # tomllib refuses the BOM some editors write
    except UnicodeDecodeError as e:
        raise ScenarioError(path, "", f"not valid TOML: the file is not UTF-8 text ({e})") from e
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ScenarioError(path, "", f"not valid TOML: {e}") from e


@functools.cache
def _adapter(model: Any) -> TypeAdapter[Any]:
    return TypeAdapter(model)


def validate(model: type[T], data: Any, path: Path | None) -> T:
    """``data`` validated as ``model``; the first problem in file order as a ScenarioError."""
    try:
        return _adapter(model).validate_python(data)
    except ValidationError as error:
        raise _first_problem(error, model, data, path) from None


# --------------------------------------------------------------------------------------------
# Which problem


@dataclasses.dataclass(frozen=True)
class _Issue:
    """One problem pydantic found: where, of which kind, on which input."""

    loc: Loc
    kind: str
    input: Any
    ctx: dict[str, Any]
    message: str = ""
    """The validator's own words (kinds "problem" and "value_error")."""


def _issues(error: ValidationError) -> list[_Issue]:
    """pydantic's errors, a :class:`Problem` split into its items."""
    out: list[_Issue] = []
    for e in error.errors(include_url=False):
        loc, ctx = tuple(e["loc"]), e.get("ctx") or {}
        cause = ctx.get("error")
        if isinstance(cause, Problem):
            out += [_Issue(loc + sub, "problem", None, {}, text) for sub, text in cause.items]
        elif e["type"] in ("value_error", "assertion_error"):
            out.append(_Issue(loc, "value_error", e.get("input"), {}, str(cause or e["msg"])))
        elif e["type"] == "missing" and loc and isinstance(loc[-1], int):
            out.append(_Issue(loc[:-1], "too_short", e.get("input"), ctx, e["msg"]))  # [x, ?]
        elif e["type"] != "default_factory_not_called":  # follows from another problem
            out.append(_Issue(loc, e["type"], e.get("input"), ctx, e["msg"]))
    return out


def _position(data: Any, loc: Loc) -> tuple[int, ...]:
    """Where ``loc`` is written in ``data``: key and item indices; a missing key comes after
    the keys its table has."""
    position: list[int] = []
    node = data
    for part in loc:
        if part == "[key]":
            continue
        if isinstance(node, dict):
            keys = list(node)
            if part not in node:
                position.append(len(keys))
                break
            position.append(keys.index(part))
            node = node[part]
        elif isinstance(node, list) and isinstance(part, int) and part < len(node):
            position.append(part)
            node = node[part]
        else:
            break
    return tuple(position)


def _inside(loc: Loc, outer: Loc) -> bool:
    """``loc`` lies strictly below ``outer``."""
    return len(loc) > len(outer) and loc[: len(outer)] == outer


def _first_problem(error: ValidationError, model: Any, data: Any, path: Path | None) -> Exception:
    issues = _issues(error)
    # A container's error that only follows from its items' ("too short after validation").
    specific = [i for i in issues if not any(_inside(o.loc, i.loc) for o in issues)]
    first = min(specific or issues, key=lambda i: _position(data, i.loc))
    key, message = _wording(first, model)
    return ScenarioError(path, key, message)


# --------------------------------------------------------------------------------------------
# The types at a key


def _strip(annotation: Any, metadata: list[Any]) -> tuple[Any, list[Any]]:
    """Unwrap ``Annotated`` (collecting its metadata), ``X | None`` and :class:`FromModel`."""
    while True:
        origin = typing.get_origin(annotation)
        if origin is typing.Annotated:
            annotation, *extra = typing.get_args(annotation)
            for item in extra:
                metadata += item.metadata if isinstance(item, FieldInfo) else [item]
        elif origin in (typing.Union, types.UnionType):
            args = [a for a in typing.get_args(annotation) if _strip(a, [])[0] is not type(None)]
            if not args:
                return annotation, metadata
            annotation = args[0]  # X | None: the keys that may be left out
        else:
            break
    models = [m for m in metadata if isinstance(m, FromModel)]
    return (models[-1].model if models else annotation), metadata


def _fields(annotation: Any) -> dict[str, FieldInfo]:
    """The fields of a file model (pydantic dataclass or model), {} for anything else."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return dict(annotation.model_fields)
    return dict(getattr(annotation, "__pydantic_fields__", {}))


def _child(annotation: Any, part: str | int) -> tuple[Any, list[Any]]:
    fields = _fields(annotation)
    if fields:
        info = fields.get(str(part))
        return (info.annotation, list(info.metadata)) if info else (None, [])
    origin, args = typing.get_origin(annotation), typing.get_args(annotation)
    if origin is tuple and args:
        if len(args) == 2 and args[1] is Ellipsis:
            return args[0], []
        return (args[part], []) if isinstance(part, int) and part < len(args) else (None, [])
    if origin is dict and args:
        return (args[0] if part == "[key]" else args[1]), []
    return None, []


def _node(model: Any, loc: Loc) -> tuple[Any, list[Any]]:
    """The type at ``loc`` below ``model`` and its metadata (:class:`Say` among it); a loc
    ending in ``"[key]"`` names the key of the table before it."""
    if loc[-1:] == ("[key]",):
        return _strip(*_child(_node(model, loc[:-2])[0], "[key]"))
    annotation, metadata = _strip(model, [])
    for part in loc:
        annotation, metadata = _strip(*_child(annotation, part))
    return annotation, metadata


def _say(metadata: list[Any]) -> Say:
    says = [m for m in metadata if isinstance(m, Say)]
    return says[-1] if says else Say()


def _is_table(annotation: Any) -> bool:
    return bool(_fields(annotation)) or typing.get_origin(annotation) is dict


# --------------------------------------------------------------------------------------------
# Words


def describe(value: Any) -> str:
    """A TOML value as it would be named in an error message."""
    if isinstance(value, bool):
        return f"boolean {'true' if value else 'false'}"
    if isinstance(value, int):
        return f"integer {value}"
    if isinstance(value, float):
        return f"number {value!r}"
    if isinstance(value, str):
        text = value if len(value) <= 40 else value[:37] + "..."
        return f"string {text!r}"
    if isinstance(value, dict):
        return "a table"
    if isinstance(value, list | tuple):
        if value and all(isinstance(item, dict) for item in value):
            return "an array of tables"
        return f"an array of {len(value)} item{'' if len(value) == 1 else 's'}"
    if isinstance(value, datetime | date | time):
        return f"date/time {value.isoformat()}"
    return type(value).__name__


def _dotted(loc: Loc) -> str:
    text = ""
    for part in loc:
        if part == "[key]":
            continue
        if isinstance(part, int):
            text += f"[{part}]"
        else:
            text += f".{part}" if text else str(part)
    return text


_UNITS = (("_mps2", "m/s^2"), ("_mps", "m/s"), ("_deg", "deg"), ("_m", "m"), ("_s", "s"))


def _unit(loc: Loc) -> str:
    names = [part for part in loc if isinstance(part, str) and part != "[key]"]
    name = names[-1] if names else ""
    return next((unit for suffix, unit in _UNITS if name.endswith(suffix)), "")


def _amount(x: Any, unit: str) -> str:
    """``3 m/s``; a bare number if there is no unit, and 0 needs none."""
    if isinstance(x, bool) or not isinstance(x, int | float):
        return str(x)
    return f"{x:g} {unit}" if unit and x != 0 else f"{x:g}"


@dataclasses.dataclass(frozen=True)
class _Context:
    """What the wording of one issue needs."""

    issue: _Issue
    loc: Loc
    """Key to report: an item of a [time, speed] pair is reported as the pair."""
    subject: str
    """"time" for an item of a [time, speed] pair, else ""."""
    unit: str
    say: Say
    annotation: Any
    model: Any

    @property
    def got(self) -> str:
        return describe(self.issue.input)

    def must(self, rule: str) -> str:
        return f"{self.subject} must {rule}" if self.subject else f"must {rule}"


def _wording(issue: _Issue, model: Any) -> tuple[str, str]:
    """Dotted key and message of ``issue``."""
    loc = issue.loc
    parent_say = _say(_node(model, loc[:-1])[1]) if loc else Say()
    subject, unit, key_loc = "", _unit(loc), loc
    if loc and isinstance(loc[-1], int) and parent_say.parts and loc[-1] < len(parent_say.parts):
        subject, unit = parent_say.parts[loc[-1]]
        key_loc = loc[:-1]
    annotation, metadata = _node(model, loc)
    say = _say(metadata)
    c = _Context(issue, key_loc, subject, unit, say, annotation, model)
    if issue.kind in ("problem", "value_error"):
        return _dotted(key_loc), issue.message
    if issue.kind in ("extra_forbidden", "unexpected_keyword_argument") and parent_say.noun:
        key_loc = loc[:-1]  # an unknown choice written as a key: { unifrom = [1, 2] }
    if isinstance(issue.input, str) and not issue.input.strip() and "string" in issue.kind:
        return _dotted(key_loc), "must not be empty"
    if issue.kind in say.texts:
        value = issue.input
        shown = repr(value)[1:-1] if isinstance(value, str) else _amount(value, "")
        return _dotted(key_loc), say.texts[issue.kind].format(got=c.got, input=shown)
    words = _WORDS.get(issue.kind)
    return _dotted(key_loc), words(c) if words else issue.message


def _unknown_key(c: _Context) -> str:
    name = str(c.issue.loc[-1])
    parent, parent_metadata = _node(c.model, c.issue.loc[:-1])
    noun = _say(parent_metadata).noun
    known = [n for n, info in _fields(parent).items() if not _hidden(info)]
    message = f"unknown {noun or 'key'} '{name}'"
    top = [n for n, info in _fields(_strip(c.model, [])[0]).items() if not _hidden(info)]
    if len(c.issue.loc) > 1 and name in top and not noun:
        # A top-level key written below a [table] header lands inside that table.
        return f"{message}; '{name}' belongs at the top of the file, above the first [table] header"
    close = difflib.get_close_matches(name, known, n=1)
    if close:
        message += f"; did you mean '{close[0]}'?"
    return message + (f" (choose one of: {', '.join(known)})" if noun else "")


def _hidden(info: FieldInfo) -> bool:
    return any(isinstance(m, SkipJsonSchema) for m in info.metadata)


def _missing(c: _Context) -> str:
    name = str(c.issue.loc[-1])
    if _is_table(c.annotation):
        return f"missing required table [{name}]"
    return f"missing required key '{name}'"


def _unknown_choice(c: _Context) -> str:
    value = c.issue.input
    if not isinstance(value, str):
        return f"expected a string, got {c.got}"
    choices = [str(a) for a in typing.get_args(c.annotation)]
    noun = c.say.noun or (str(c.loc[-1]) if c.loc and isinstance(c.loc[-1], str) else "value")
    close = difflib.get_close_matches(value, choices, n=1)
    hint = f"; did you mean '{close[0]}'?" if close else ""
    return f"unknown {noun} '{value}'{hint} (choose one of: {', '.join(choices)})"


def _pattern(c: _Context) -> str:
    return c.must(f"match the pattern {c.issue.ctx.get('pattern')}") + f", got {c.got}"


def _not_a_table(c: _Context) -> str:
    hint = ""
    if isinstance(c.issue.input, list) and c.loc and isinstance(c.loc[-1], str):
        hint = f" (write [{_dotted(c.loc)}], not [[{_dotted(c.loc)}]])"
    return f"expected a table, got {c.got}{hint}"


def _not_an_array(c: _Context) -> str:
    hint = ""
    if isinstance(c.issue.input, dict):
        hint = c.say.hint or " (put it in square brackets, [ ... ], even for a single entry)"
    return f"expected an array, got {c.got}{hint}"


def _length(c: _Context) -> str:
    args = typing.get_args(c.annotation)
    if typing.get_origin(c.annotation) is tuple and args and Ellipsis not in args:
        return f"expected an array of {len(args)} items, got {c.got}"
    if c.issue.kind == "too_short":
        least = c.issue.ctx.get("min_length", 1)
        return f"needs at least {least} item{'' if least == 1 else 's'}"
    return f"has too many items, at most {c.issue.ctx.get('max_length')}"


def _bound(c: _Context, name: str, rule: str) -> str:
    bound, got = c.issue.ctx.get(name), _amount(c.issue.input, c.unit)
    why = f" ({c.say.why})" if c.say.why and name in ("le", "lt") else ""
    return c.must(f"{rule} {_amount(bound, c.unit)}{why}") + f", got {got}"


def _at_least(c: _Context) -> str:
    if c.issue.ctx.get("ge") == 0:
        return c.must("not be negative") + f", got {_amount(c.issue.input, c.unit)}"
    return _bound(c, "ge", "be at least")


def _number(c: _Context) -> str:
    return c.must(f"be a number, got {c.got}") if c.subject else f"expected a number, got {c.got}"


def _finite(c: _Context) -> str:
    got = repr(c.issue.input)
    if c.subject:
        return c.must(f"be a finite number, got {got}")
    return f"expected a finite number, got {got}"


_WORDS: dict[str, Callable[[_Context], str]] = {
    "missing": _missing,
    "missing_argument": _missing,
    "extra_forbidden": _unknown_key,
    "unexpected_keyword_argument": _unknown_key,
    "float_type": _number,
    "float_parsing": _number,
    "finite_number": _finite,
    "int_type": lambda c: f"expected a whole number (integer), got {c.got}",
    "int_from_float": lambda c: f"expected a whole number (integer), got {c.got}",
    "int_parsing": lambda c: f"expected a whole number (integer), got {c.got}",
    "bool_type": lambda c: f"expected true or false, got {c.got}",
    "string_type": lambda c: f"expected a string, got {c.got}",
    "string_too_short": lambda c: "must not be empty",
    "string_pattern_mismatch": _pattern,
    "literal_error": _unknown_choice,
    "dataclass_type": _not_a_table,
    "dataclass_exact_type": _not_a_table,
    "model_type": _not_a_table,
    "dict_type": _not_a_table,
    "tuple_type": _not_an_array,
    "list_type": _not_an_array,
    "too_short": _length,
    "too_long": _length,
    "greater_than": lambda c: _bound(c, "gt", "be greater than"),
    "greater_than_equal": _at_least,
    "less_than": lambda c: _bound(c, "lt", "be below"),
    "less_than_equal": lambda c: _bound(c, "le", "be at most"),
}
"""How each kind of pydantic error is worded (anything else keeps pydantic's message)."""
