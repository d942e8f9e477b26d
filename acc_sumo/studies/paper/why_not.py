"""The report's *Why not* bullets: each explanation states its numbers from the runs, and is
left out when the numbers no longer show what it explains."""

from __future__ import annotations

from collections.abc import Callable

from acc_sumo.controller import PRESETS
from acc_sumo.controller.soft_constraints import soft_constraint
from acc_sumo.sensors.preprocess import PreprocessParams
from acc_sumo.studies.paper.claims import TABLE3_MIN_GAP, judge, shown
from acc_sumo.studies.paper.reference import (
    COMPARISONS,
    CONTROLLERS,
    FIG8,
    MPC_CONTROLLERS,
    NAMES,
    PAPER_TABLE3,
    TABLE3,
    ComparisonCase,
)
from acc_sumo.studies.paper.run import PaperRuns


def _ours_and_paper(runs: PaperRuns, case: ComparisonCase, metric: str) -> dict[str, tuple]:
    """``controller -> (ours, paper)`` where both are numbers."""
    ours = runs.numbers.get(case.key, {})
    pairs = {}
    for c in CONTROLLERS:
        mine, printed = ours.get(c, {}).get(metric), case.paper.get(metric, {}).get(c)
        if isinstance(mine, int | float) and isinstance(printed, int | float):
            pairs[c] = (mine, printed)
    return pairs


def _beyond(runs: PaperRuns, case: ComparisonCase, metric: str, sign: float) -> str | None:
    """``constant 5.87 against 4.46, dynamic ...`` when both MPCs go beyond the paper's value
    (further up for ``sign = +1``, further down for ``-1``), else ``None``."""
    pairs = _ours_and_paper(runs, case, metric)
    if not all(c in pairs and sign * (pairs[c][0] - pairs[c][1]) > 0 for c in MPC_CONTROLLERS):
        return None
    return ", ".join(
        f"{c} {shown(pairs[c][0])} against {shown(pairs[c][1])}" for c in MPC_CONTROLLERS
    )


def _mpc_values(runs: PaperRuns, metric: str) -> list[float]:
    """``metric`` of every MPC run of the comparison cases that reports it."""
    values = (
        runs.numbers.get(case.key, {}).get(c, {}).get(metric)
        for case in COMPARISONS
        for c in MPC_CONTROLLERS
    )
    return [value for value in values if value is not None]


def _why_mpc_magnitudes(runs: PaperRuns) -> str | None:
    harder = [
        (verb, text)
        for verb, metric, sign in (
            ("accelerate", "max_accel_mps2", 1),
            ("brake", "max_decel_mps2", -1),
        )
        if (text := _beyond(runs, FIG8, metric, sign)) is not None
    ]
    move, limit = soft_constraint("du"), soft_constraint("u")
    du_active = _mpc_values(runs, f"soft_{move.name}_active_fraction")
    u_active = _mpc_values(runs, f"soft_{limit.name}_active_fraction")
    if not harder or not du_active or not u_active:
        return None
    mpc = PRESETS["experiment"].mpc
    (r_min, r_max), du, u = mpc.relaxation_of(move.name), move.bounds(mpc)[1], limit.bounds(mpc)[1]
    peaks = "; ".join(
        f"max {'acceleration' if verb == 'accelerate' else 'deceleration'} {text} m/s^2"
        for verb, text in harder
    )
    return (
        "- **Magnitudes of the MPC runs.** The paper's soft constraints (gamma = "
        f"{mpc.slack_weight:g}, relaxation coefficients r = {r_min:g}/{r_max:+g}, which the "
        f"paper leaves open) are cheap: in the optimal plans the {du:g} {move.unit} move limit "
        f"is relaxed in {_span([100 * x for x in du_active])} % of the MPC steps and the "
        f"+-{u:g} {limit.unit} acceleration limit in up to {shown(100 * max(u_active))} % "
        "(each comparison table's `soft_*` rows). So the constant and dynamic MPCs "
        f"{' and '.join(verb for verb, _ in harder)} harder than the paper prints "
        f"({FIG8.figure}, ours against the paper's: {peaks}). An independent "
        "re-implementation of the paper's equations, made before this one and not part of "
        "this repository, reached the paper's magnitudes only with much costlier soft limits; "
        "we keep the paper's printed weights and report the difference."
    )


def _span(values: list[float]) -> str:
    """``9.7-14.1``: the range of ``values``, each shown as in the tables."""
    low, high = shown(float(min(values))), shown(float(max(values)))
    return low if low == high else f"{low}-{high}"


def _why_plant(runs: PaperRuns) -> str | None:
    ours, paper = [], []
    for case in COMPARISONS:
        for c, (mine, printed) in _ours_and_paper(runs, case, "max_decel_mps2").items():
            ours.append((mine, case.figure, c))
            paper.append((printed, case.figure, c))
    if not ours or min(ours)[0] >= min(paper)[0]:
        return None
    model = PRESETS["experiment"].model
    (mine, mine_case, mine_c), (printed, printed_case, printed_c) = min(ours), min(paper)
    return (
        "- **Plant and lower level.** Our EV plant with a PID in actuator units follows a_des "
        f"like K_L/(T_L s + 1) (the MPC's model: K_L = {model.lower_gain:g}, T_L = "
        f"{model.lower_time_constant_s:g} s, `lower_step_response.png`), and its brake "
        "allows more than the paper's CarSim model needed, so peak decelerations can exceed "
        f"the paper's: our hardest braking is {shown(mine)} m/s^2 ({mine_case}, {NAMES[mine_c]}) "
        f"against the paper's hardest, {shown(printed)} m/s^2 ({printed_case}, "
        f"{NAMES[printed_c]})."
    )


def _why_table3_jerk(runs: PaperRuns) -> str | None:
    table3 = runs.numbers.get("table3", {})
    jerks = {
        key: {c: table3.get(c, {}).get(key) for c in CONTROLLERS}
        for key in ("max_abs_jerk_mps3", "average_abs_jerk_mps3")
    }
    if any(v is None for values in jerks.values() for v in values.values()):
        return None
    peak, mean = jerks["max_abs_jerk_mps3"], jerks["average_abs_jerk_mps3"]
    paper_lqr = PAPER_TABLE3["max_abs_jerk_mps3"]["lqr"]
    lqr_smoothest = all(
        values["lqr"] < min(values["constant"], values["dynamic"]) for values in jerks.values()
    )
    dynamic_smoother = all(values["dynamic"] < values["constant"] for values in jerks.values())
    if not (lqr_smoothest and dynamic_smoother and peak["lqr"] < paper_lqr):
        return None
    return (
        "- **Table 3 jerk.** The dynamic MPC is smoother than the constant-weight MPC (max "
        f"jerk {shown(peak['dynamic'])} against {shown(peak['constant'])}, mean "
        f"{shown(mean['dynamic'])} against {shown(mean['constant'])} m/s^3), but our LQR, "
        "through the same lower level, is the smoothest of the three (max "
        f"{shown(peak['lqr'])}, mean {shown(mean['lqr'])} m/s^3): the paper's LQR jerk peak of "
        f"{shown(paper_lqr)} m/s^3 points at a harsher lower level or sensor path on its "
        "vehicle than ours."
    )


def _why_table3_distance(runs: PaperRuns) -> str | None:
    table3 = runs.numbers.get("table3", {})
    gaps = {c: table3.get(c, {}).get("min_gap_m") for c in CONTROLLERS}
    if None in gaps.values() or judge(TABLE3_MIN_GAP, runs.numbers).holds:
        return None
    standstill_m = PRESETS["experiment"].model.spacing.min_spacing_m
    paper = PAPER_TABLE3["min_gap_m"]
    others = " and ".join(shown(paper[c]) for c in CONTROLLERS if c != "dynamic")
    return (
        "- **Table 3 distance.** All three stop within "
        f"{shown(max(abs(gap - standstill_m) for gap in gaps.values()))} m of the standstill "
        f"distance l = {standstill_m:g} m (min gap {_span(list(gaps.values()))} m), so the "
        f"paper's larger dynamic-MPC margin ({shown(paper['dynamic'])} m against {others} m) "
        "does not appear (an independent re-implementation of the paper's equations, on an "
        "ideal plant, found the same)."
    )


def _why_driving_time(runs: PaperRuns) -> str | None:
    pairs = _ours_and_paper(runs, TABLE3, "driving_time_s")
    if len(pairs) < len(CONTROLLERS) or not all(mine > printed for mine, printed in pairs.values()):
        return None
    slowest = max(pairs, key=lambda c: pairs[c][0])
    paper_slowest = max(pairs, key=lambda c: pairs[c][1])
    ranking = (
        f"the ranking ({NAMES[slowest]} slowest) is the paper's"
        if slowest == paper_slowest
        else f"the paper's slowest is the {NAMES[paper_slowest]}, ours the {NAMES[slowest]}"
    )
    return (
        "- **Driving time.** Ours is longer than the paper's "
        f"({_span([m for m, _ in pairs.values()])} s against "
        f"{_span([p for _, p in pairs.values()])} s): the target becomes valid only after the "
        f"radar's {PreprocessParams.valid_cycles}-cycle check and the {NAMES[slowest]}'s final "
        f"approach is a slow creep; "
        f"{ranking}."
    )


WHY_NOT: tuple[Callable[[PaperRuns], str | None], ...] = (
    _why_mpc_magnitudes,
    _why_plant,
    _why_table3_jerk,
    _why_table3_distance,
    _why_driving_time,
)
"""The report's explanations, in order; each returns its bullet, or ``None`` when the numbers
do not show what it explains."""


def why_not(runs: PaperRuns) -> list[str]:
    """The bullets of :data:`WHY_NOT` that apply to ``runs``."""
    return [text for explain in WHY_NOT if (text := explain(runs)) is not None]
