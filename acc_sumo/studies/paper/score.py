"""How far our MPC numbers are from the paper's printed ones: one score, used by
``acc-sumo calibrate`` to choose the relaxation coefficients of Eq. (22) and by the report.

    score = mean over the terms of |ln(ours / paper)|

over the 16 constant- and dynamic-MPC numbers of :data:`TERMS`: Fig. 7 max deceleration and
min gap, Fig. 8 max speed (the text prints 35.1 and 38.0 m/s for "the other two" without saying
which is the constant MPC's: the one that fits better is taken), max acceleration and max
deceleration, Table 3 max jerk, mean jerk and min gap. A term whose ratio is not positive and
finite (opposite sign, zero) is infinite. The Table 3 jerk terms read the jerk of the measured
acceleration (the paper's own measure, :data:`MEASURED_JERK`) when the runs report it. (See
docs/decisions.md, "The score: mean |ln(ours / paper)| over the printed MPC numbers", "Fig. 8's
max speeds: the printed value that fits better" and "Table 3 jerk from the measured
acceleration".)
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from acc_sumo.studies.paper.reference import (
    FIG8_MAX_SPEEDS_MPS,
    MPC_CONTROLLERS,
    PAPER_FIG7,
    PAPER_FIG8,
    PAPER_TABLE3,
)

MEASURED_JERK = {
    "max_abs_jerk_mps3": "max_abs_jerk_meas_mps3",
    "average_abs_jerk_mps3": "average_abs_jerk_meas_mps3",
}
"""Table 3's jerk as the paper measured it (from the vehicle's measured acceleration), used
instead of the plant's jerk when the runs report it."""


@dataclass(frozen=True)
class Term:
    """One printed number of the score: case, metric, controller and the paper's value(s)."""

    case: str
    """:class:`~acc_sumo.studies.paper.reference.ComparisonCase` key (``fig7``, ``fig8``,
    ``table3``)."""
    metric: str
    """Metric key of the runs."""
    controller: str
    """``constant`` or ``dynamic``."""
    paper: tuple[float, ...]
    """The printed value, or the printed alternatives (the one that fits better counts)."""
    where: str
    """Where the paper prints it."""

    @property
    def column(self) -> str:
        """Column of the calibration table: ``fig7.min_gap_m.dynamic``."""
        return f"{self.case}.{self.metric}.{self.controller}"


def _terms() -> tuple[Term, ...]:
    """The 16 terms, each value taken from the paper's printed numbers (one source)."""
    rows = [
        ("fig7", PAPER_FIG7, "max_decel_mps2", "Sec. 5.1 text on Fig. 7(b)"),
        ("fig7", PAPER_FIG7, "min_gap_m", "Sec. 5.1 text on Fig. 7(c)"),
        ("fig8", PAPER_FIG8, "max_speed_mps", "Sec. 5.2 text on Fig. 8(a)"),
        ("fig8", PAPER_FIG8, "max_accel_mps2", "Sec. 5.2 text on Fig. 8(b)"),
        ("fig8", PAPER_FIG8, "max_decel_mps2", "Sec. 5.2 text on Fig. 8(b)"),
        ("table3", PAPER_TABLE3, "max_abs_jerk_mps3", "Table 3"),
        ("table3", PAPER_TABLE3, "average_abs_jerk_mps3", "Table 3"),
        ("table3", PAPER_TABLE3, "min_gap_m", "Table 3"),
    ]
    terms = []
    for case, table, metric, where in rows:
        for controller in MPC_CONTROLLERS:
            value = table[metric][controller]
            printed = FIG8_MAX_SPEEDS_MPS if isinstance(value, str) else (float(value),)
            terms.append(Term(case, metric, controller, tuple(printed), where))
    return tuple(terms)


TERMS: tuple[Term, ...] = _terms()
"""The score's terms, in the paper's order (Fig. 7, Fig. 8, Table 3), constant MPC first."""


def term_error(ours: float | None, paper: Sequence[float]) -> float:
    """``min over the printed alternatives of |ln(ours / paper)|``; infinite when no ratio is
    positive and finite (no value, a zero, the opposite sign)."""
    if ours is None or not math.isfinite(ours):
        return math.inf
    errors = [abs(math.log(ours / p)) for p in paper if p != 0 and ours / p > 0]
    return min(errors, default=math.inf)


def score(values: Mapping[str, float | None], terms: Sequence[Term] = TERMS) -> float:
    """Mean :func:`term_error` over ``terms``, ``values`` keyed by :attr:`Term.column`."""
    if not terms:
        raise ValueError("the score needs at least one term")
    return sum(term_error(values.get(t.column), t.paper) for t in terms) / len(terms)


def metric_value(metrics: Mapping, case: str, metric: str) -> tuple[str, float | None]:
    """The metric a term reads from a run's metrics: Table 3 jerk as measured when reported."""
    if case == "table3" and metric in MEASURED_JERK:
        measured = MEASURED_JERK[metric]
        if metrics.get(measured) is not None:
            return measured, float(metrics[measured])
    value = metrics.get(metric)
    return metric, None if value is None else float(value)


def term_value(term: Term, numbers: Mapping[str, Mapping]) -> tuple[str, float | None]:
    """``(metric read, value)`` of ``term`` in ``numbers`` (case -> controller -> metrics)."""
    return metric_value(numbers.get(term.case, {}).get(term.controller, {}), term.case, term.metric)


def score_of(numbers: Mapping[str, Mapping]) -> float | None:
    """The score of a set of runs (case -> controller -> metrics); ``None`` when a term has no
    value (a case not run)."""
    values = {t.column: term_value(t, numbers)[1] for t in TERMS}
    if any(v is None for v in values.values()):
        return None
    return score(values)
