"""The paper's qualitative claims (its Sec. 5 and 6) as records, and the one function that judges
them on our numbers (:func:`judge`)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Literal

from acc_sumo.metrics import METRIC_INFO
from acc_sumo.studies.paper.reference import (
    CONTROLLERS,
    FIG12_WEIGHTS,
    PAPER_FIG7,
    PAPER_FIG8,
    PAPER_TABLE3,
    weights_label,
)

Direction = Literal["lowest", "highest"]


@dataclass(frozen=True)
class Check:
    """Of the runs (or sensor sources) ``among``, ``expected`` has the ``direction`` value."""

    label: str
    """The number in words, as the report's evidence names it (``min gap``)."""
    metric: str
    """Metric key; with ``{}`` standing for each of ``among`` when they are the sources of one
    run (``{}_lat_rmse_m``)."""
    direction: Direction
    expected: str = "dynamic"
    among: tuple[str, ...] = CONTROLLERS
    paper: Mapping[str, float | str] = field(default_factory=dict)
    """The paper's printed values by name (empty: it prints none)."""


@dataclass(frozen=True)
class Claim:
    """One of the paper's qualitative claims (its Sec. 5 and 6): all its checks must hold."""

    case: str
    """The paper's figure or table, with its subject."""
    text: str
    """The claim, in words."""
    runs: str
    """Whose numbers: a :class:`~acc_sumo.studies.paper.reference.ComparisonCase` key,
    ``fig12`` or ``fusion``."""
    checks: tuple[Check, ...]


@dataclass(frozen=True)
class Verdict:
    """A claim judged on our numbers."""

    case: str
    text: str
    holds: bool
    evidence: str
    """Our numbers behind the verdict."""
    paper: str
    """The paper's printed numbers for the same checks (``-`` when it prints none)."""


FIG12_LOW, FIG12_HIGH = (weights_label(w) for w in FIG12_WEIGHTS)
TABLE3_MIN_GAP = Claim(
    "Table 3",
    "dynamic MPC keeps the largest minimum distance",
    "table3",
    (Check("min gap", "min_gap_m", "highest", paper=PAPER_TABLE3["min_gap_m"]),),
)
CLAIMS: tuple[Claim, ...] = (
    Claim(
        "Fig. 7 cut-in",
        "dynamic MPC keeps the largest minimum gap",
        "fig7",
        (Check("min gap", "min_gap_m", "highest", paper=PAPER_FIG7["min_gap_m"]),),
    ),
    Claim(
        "Fig. 7 cut-in",
        "dynamic MPC brakes hardest",
        "fig7",
        (
            Check(
                "max deceleration", "max_decel_mps2", "lowest", paper=PAPER_FIG7["max_decel_mps2"]
            ),
        ),
    ),
    Claim(
        "Fig. 8 approach",
        "dynamic MPC has the smallest peak acceleration",
        "fig8",
        (
            Check(
                "max acceleration", "max_accel_mps2", "lowest", paper=PAPER_FIG8["max_accel_mps2"]
            ),
        ),
    ),
    Claim(
        "Fig. 8 approach",
        "dynamic MPC overshoots the lead's speed least",
        "fig8",
        (Check("max speed", "max_speed_mps", "lowest", paper=PAPER_FIG8["max_speed_mps"]),),
    ),
    Claim(
        "Table 3",
        "dynamic MPC has the lowest maximum jerk",
        "table3",
        (
            Check(
                "max abs jerk",
                "max_abs_jerk_mps3",
                "lowest",
                paper=PAPER_TABLE3["max_abs_jerk_mps3"],
            ),
        ),
    ),
    Claim(
        "Table 3",
        "dynamic MPC has the lowest average jerk",
        "table3",
        (
            Check(
                "mean abs jerk",
                "average_abs_jerk_mps3",
                "lowest",
                paper=PAPER_TABLE3["average_abs_jerk_mps3"],
            ),
        ),
    ),
    TABLE3_MIN_GAP,
    Claim(
        "Table 3",
        "dynamic MPC has the smallest distance error while too close",
        "table3",
        (
            Check(
                "most negative dd",
                "max_distance_error_m",
                "highest",
                paper=PAPER_TABLE3["max_distance_error_m"],
            ),
        ),
    ),
    Claim(
        "Fig. 12",
        "a larger Q_a lowers the acceleration",
        "fig12",
        (
            Check(
                "max acceleration", "max_accel_mps2", "lowest", FIG12_HIGH, (FIG12_LOW, FIG12_HIGH)
            ),
        ),
    ),
    Claim(
        "Fig. 10-11 fusion",
        "the fused target is better laterally than the radar, longitudinally than the camera, "
        "and loses fewer frames than either",
        "fusion",
        (
            Check("lateral RMSE", "{}_lat_rmse_m", "lowest", "fused", ("fused", "radar")),
            Check("longitudinal RMSE", "{}_long_rmse_m", "lowest", "fused", ("fused", "camera")),
            Check(
                "lost fraction",
                "{}_lost_fraction",
                "lowest",
                "fused",
                ("fused", "radar_raw", "camera_raw"),
            ),
        ),
    ),
)
"""The paper's qualitative claims, in the report's order."""


def shown(value) -> str:
    """A number as the report shows it: 3 significant digits (1 decimal from 100), ``-`` for
    none, text as it is."""
    if value is None:
        return "-"
    if isinstance(value, float):
        return f"{value:.3g}" if abs(value) < 100 else f"{value:.1f}"
    return str(value)


NUMBER_WORDS = ("zero", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine")
"""Small counts as the report's prose writes them."""


def in_words(count: int) -> str:
    """``five``: a count below ten in words, larger ones in digits."""
    return NUMBER_WORDS[count] if 0 <= count < len(NUMBER_WORDS) else str(count)


def _check_values(check: Check, numbers: Mapping) -> dict[str, float]:
    """The values of ``check.metric`` that ``numbers`` holds, by name, in ``among`` order."""
    if "{}" in check.metric:
        found = {name: numbers.get(check.metric.format(name)) for name in check.among}
    else:
        found = {name: numbers.get(name, {}).get(check.metric) for name in check.among}
    return {name: value for name, value in found.items() if value is not None}


def _unit(check: Check) -> str:
    """`` m/s^2``: the unit of the check's metric with a leading space (empty without one)."""
    info = METRIC_INFO.get(check.metric.format(check.expected))
    return f" {info.unit}" if info is not None and info.unit else ""


def _listing(check: Check, values: Mapping[str, object]) -> str:
    """``min gap: lqr 8.06, constant 10.8, dynamic 11.4 m``."""
    unit = _unit(check)
    listed = ", ".join(f"{name} {shown(value)}" for name, value in values.items())
    return f"{check.label}: {listed or 'no values'}{unit}"


def _holds(check: Check, values: Mapping[str, float]) -> bool:
    """Whether ``check.expected`` has a value strictly better than every other one."""
    if check.expected not in values:
        return False
    mine = values[check.expected]
    others = [value for name, value in values.items() if name != check.expected]
    if check.direction == "lowest":
        return all(mine < other for other in others)
    return all(mine > other for other in others)


def check_margin(check: Check, values: Mapping[str, float]) -> float | None:
    """By how much ``check.expected`` beats the best of the others, in the metric's unit:
    positive when the check holds, negative by how much it misses (``None``: no values)."""
    if check.expected not in values or len(values) < 2:
        return None
    mine = values[check.expected]
    others = [value for name, value in values.items() if name != check.expected]
    return min(others) - mine if check.direction == "lowest" else mine - max(others)


def margins(claim: Claim, numbers: Mapping[str, Mapping]) -> str:
    """Each check's margin with its unit and relative to the best other value:
    ``+1.2 m (+11 %)``; ``-`` without values."""
    mine = numbers.get(claim.runs) or {}
    texts = []
    for check in claim.checks:
        values = _check_values(check, mine)
        margin = check_margin(check, values)
        if margin is None:
            texts.append("-")
            continue
        unit = _unit(check)
        others = [v for k, v in values.items() if k != check.expected]
        best = min(others) if check.direction == "lowest" else max(others)
        share = f" ({100 * margin / abs(best):+.0f} %)" if best != 0 else ""
        texts.append(f"{margin:+.3g}{unit}{share}")
    return "; ".join(texts)


def judge(claim: Claim, numbers: Mapping[str, Mapping]) -> Verdict:
    """``claim`` judged on ``numbers`` (by :attr:`Claim.runs`: run name -> metrics, or one
    run's metrics for checks over its sources)."""
    mine = numbers.get(claim.runs) or {}
    values = [_check_values(check, mine) for check in claim.checks]
    paper = [_listing(check, check.paper) for check in claim.checks if check.paper]
    return Verdict(
        case=claim.case,
        text=claim.text,
        holds=all(_holds(c, v) for c, v in zip(claim.checks, values, strict=True)),
        evidence="; ".join(_listing(c, v) for c, v in zip(claim.checks, values, strict=True)),
        paper="; ".join(paper) or "-",
    )
