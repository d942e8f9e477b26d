"""Words and units for the columns of a batch's results table (one row per run).

Shared by the batch figures and the batch summary tables; free of matplotlib, so the worker
processes that import the batch package do not load it. A column's unit comes from
:data:`acc_sumo.metrics.METRIC_INFO` for a metric, else from its name's unit suffix
(``gap_m``, ``speed_mps``, ...), the project's naming scheme.
"""

from __future__ import annotations

import re

import pandas as pd

from acc_sumo.metrics import METRIC_INFO

PARAM_PREFIX = "param."
"""Prefix of the results table's parameter columns (``param.vehicles[0].gap_m``), as the batch
storage writes them."""
INDEX_PARAMS: tuple[str, ...] = ("param.sample", "param.grid_index", "param.seed")
"""Parameter columns that number the runs or their noise realisation rather than describe
them (never plotted against, never a grid value)."""
GRID_INDEX = "param.grid_index"
"""Column numbering a run's grid point (cartesian product of the sweep's ``[grid]``)."""
UNIT_SUFFIXES: tuple[tuple[str, str], ...] = (
    ("_mps3", "m/s^3"),
    ("_mps2", "m/s^2"),
    ("_mps", "m/s"),
    ("_wh", "Wh"),
    ("_us", "us"),
    ("_kg", "kg"),
    ("_deg", "deg"),
    ("_m", "m"),
    ("_s", "s"),
)
"""Name suffix -> unit, longest first (a name without one is dimensionless)."""
SHORT_VALUE = 12
"""Longest grid value text shown as it is; a longer one (a speed profile) is numbered."""

_SEGMENT = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)((?:\[\d+\])*)")


def unit_of(name: str) -> str:
    """The unit of a metric or parameter name (``""``: dimensionless or unknown)."""
    info = METRIC_INFO.get(name)
    if info is not None:
        return info.unit
    for suffix, unit in UNIT_SUFFIXES:
        if name.endswith(suffix):
            return unit
    return ""


def _words(name: str) -> str:
    """``lane_changes`` -> ``lane changes``; unit suffix removed (``gap_m`` -> ``gap``)."""
    for suffix, _unit in UNIT_SUFFIXES:
        if name.endswith(suffix) and len(name) > len(suffix):
            name = name[: -len(suffix)]
            break
    return name.replace("_", " ")


def parameter_label(column: str) -> str:
    """A parameter column in words with its unit: ``param.vehicles[0].lane_changes[0]
    .duration_s`` -> ``vehicle 0, lane change 0: duration [s]``; ``[-]`` when dimensionless."""
    path = column.removeprefix(PARAM_PREFIX)
    parts = []
    for segment in path.split("."):
        match = _SEGMENT.fullmatch(segment)
        if match is None:
            return path
        name, indices = match.groups()
        if indices:
            single = name[:-1] if name.endswith("s") else name
            numbers = " ".join(re.findall(r"\d+", indices))
            parts.append(f"{single} {numbers}")
        else:
            parts.append(name)
    *context, last = parts
    quantity = f"{_words(last)} [{unit_of(last) or '-'}]"
    context = [_words(part) for part in context]
    return f"{', '.join(context)}: {quantity}" if context else quantity


def grid_parameters(results: pd.DataFrame) -> list[str]:
    """The parameter columns set by the sweep's ``[grid]``: they take more than one value and
    one value per grid point (:data:`GRID_INDEX`); random draws vary within a grid point."""
    if GRID_INDEX not in results.columns or results.empty:
        return []
    columns = []
    for column in results.columns:
        if not column.startswith(PARAM_PREFIX) or column in INDEX_PARAMS:
            continue
        text = results[column].astype(str)
        if text.nunique() > 1 and (text.groupby(results[GRID_INDEX]).nunique() == 1).all():
            columns.append(column)
    return sorted(columns)


def grid_point_labels(results: pd.DataFrame, columns: list[str]) -> dict[int, str]:
    """Grid index -> its values of ``columns``, comma-separated; a value longer than
    :data:`SHORT_VALUE` characters is shown as ``#<grid index>``."""
    labels: dict[int, str] = {}
    if not columns:
        return labels
    for index, group in results.groupby(GRID_INDEX, sort=True):
        first = group.iloc[0]
        texts = [_value_text(first[column]) for column in columns]
        long = any(len(text) > SHORT_VALUE for text in texts)
        labels[int(index)] = f"#{int(index)}" if long else ", ".join(texts)
    return labels


def _value_text(value: object) -> str:
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)


def collided(results: pd.DataFrame) -> pd.Series:
    """Whether each row is a finished run that collided (``False`` without the column)."""
    if "collision" not in results.columns:
        return pd.Series(False, index=results.index)
    return results["collision"].eq(True)
