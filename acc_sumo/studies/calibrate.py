"""``acc-sumo calibrate``: the relaxation coefficients of Eq. (22), calibrated once.

The paper leaves the relaxation coefficients ``r`` of its soft constraints open (Eq. 22) and
prints the slack weight ``gamma = 20``. A bound relaxed by ``|r| eps`` costs
``gamma / (2 r^2)`` per squared unit of violation (the ``1/2 gamma eps^2`` of Eq. 24,
:mod:`acc_sumo.controller.mpc`), so ``r`` sets how soft the limits are. This study runs the
paper's MPC cases over a grid of one global ``r`` (``(r_min, r_max) = (-r, +r)`` for every
family, or for the input families only with ``--output-r``) and scores each value against every
MPC number the paper prints (:mod:`acc_sumo.studies.paper.score`). Fig. 7 and 8 run with ideal
sensing (the paper's Simulink study), Table 3 with the fused sensors at seeds ``1..N``; seed 1
is scored, and each grid point counts the seeds whose Table 3 run keeps the paper's max-jerk
ordering (dynamic MPC lowest), and the same for the mean jerk.

The chosen value is the lowest score among the grid points that keep the paper's claims
(:func:`keeps_claims`), else the lowest score overall (the command then says so): claims first,
then magnitudes (see docs/decisions.md, "Calibrating r: the claims first, then the score"). It
is printed, not written into the code: its one home is
``acc_sumo.controller.presets.CALIBRATED_RELAXATION``.

Outputs under ``out``: ``calibration.csv``, ``calibration.parquet`` and ``calibration.md`` (one
row per ``r``), ``chosen.json``, ``score_vs_r.png``, ``metrics_vs_r.png`` and every run's row
(``batch/results.parquet``, remade by every call). The runs go through the batch process pool
(:mod:`acc_sumo.studies.batch`).
"""

from __future__ import annotations

import dataclasses
import datetime as _dt
import hashlib
import json
import math
import shutil
from collections.abc import Mapping, Sequence
from pathlib import Path

import pandas as pd

from acc_sumo.controller.presets import (
    CALIBRATED_RELAXATION,
    FIT_INPUT_RELAXATION,
    paper_mpc,
)
from acc_sumo.controller.soft_constraints import (
    SOFT_CONSTRAINTS,
    family_names,
    input_family_names,
    output_family_names,
)
from acc_sumo.scenario.load import parse_scenario, read_toml
from acc_sumo.studies.batch import BatchError, run_batch
from acc_sumo.studies.paper.claims import CLAIMS, in_words, judge
from acc_sumo.studies.paper.reference import (
    COMPARISONS,
    CONTROLLERS,
    FIG7,
    FIG8,
    MPC_CONTROLLERS,
    TABLE3,
    ComparisonCase,
    scenario_dir,
)
from acc_sumo.studies.paper.score import MEASURED_JERK, TERMS, Term, metric_value, score, term_value
from acc_sumo.studies.progress import Progress
from acc_sumo.studies.sweep import RunSpec

DEFAULT_GRID: tuple[float, ...] = (
    1.0,
    0.7,
    0.5,
    0.4,
    0.35,
    0.3,
    0.27,
    0.25,
    0.22,
    0.2,
    0.18,
    0.16,
    0.14,
    0.12,
    0.1,
    0.07,
)
"""Values of ``r`` tried by default (the literal 1 down to where the limits become stiff)."""
TABLE3_JERK_SHARE = 0.7
"""Share of the Table 3 seeds that must keep the max-jerk claim, 7 of 10 (see
docs/decisions.md, "Calibrating r: the claims first, then the score")."""
CHOICE_RULE = (
    "lowest score keeping every Fig. 7/8 claim and the Table 3 max-jerk claim in "
    f">= {100 * TABLE3_JERK_SHARE:g} % of the seeds"
)
"""The selection rule in words (:func:`choose`)."""
FAMILY_COUNT = in_words(len(SOFT_CONSTRAINTS))
"""``five``: how many soft-constraint families one ``r`` relaxes, in words."""
INPUTS, OUTPUTS = ", ".join(input_family_names()), ", ".join(output_family_names())
"""The input families (``du, u``) and the output families (``dd, dv, v``), as listed."""
DEFAULT_SEEDS = 10
"""Seeds of the Table 3 runs (fused sensors: the noise differs per seed); seed 1 is scored."""
SCORED_SEED = 1
"""The Table 3 seed whose numbers enter the score (the scenario file's own seed)."""


def check_grid(grid: Sequence[float], seeds: int, output_r: float | None = None) -> None:
    """Raise :class:`ValueError` for an unusable grid, seed count or output ``r`` (the CLI:
    exit 2)."""
    if output_r is not None and not (math.isfinite(output_r) and output_r > 0):
        raise ValueError(f"--output-r must be positive and finite, got {output_r}")
    if not grid:
        raise ValueError("--grid needs at least one value of r")
    bad = [r for r in grid if not (math.isfinite(r) and r > 0)]
    if bad:
        raise ValueError(f"--grid values of r must be positive and finite, got {bad}")
    if len(set(grid)) != len(grid):
        raise ValueError(f"--grid has repeated values: {list(grid)}")
    if seeds < 1:
        raise ValueError(f"--seeds must be at least 1, got {seeds}")


# --------------------------------------------------------------------------------------------
# The runs.


def _spec(
    case: ComparisonCase,
    data: dict,
    path: Path,
    controller: str,
    r,
    seed: int,
    output_r: float | None = None,
) -> RunSpec:
    """One run: ``case``'s scenario at ``seed``, with relaxation ``-/+r`` (``None``: LQR) for
    every family, or for the input families only with the outputs at ``output_r``."""
    data = {**data, "seed": seed}
    mpc = None if r is None else paper_mpc(r, output_r)
    ident = [data, controller, case.sensors, None, None if mpc is None else dataclasses.asdict(mpc)]
    text = json.dumps(ident, sort_keys=True, separators=(",", ":"), default=str)
    return RunSpec(
        key=hashlib.sha256(text.encode("utf-8")).hexdigest()[:16],
        scenario_data=data,
        scenario_path=str(path),
        controller=controller,
        sensors=case.sensors,
        timeout_s=None,
        params={"case": case.key, "r": r, "seed": seed},
        mpc=mpc,
    )


def plan(
    grid: Sequence[float],
    seeds: int,
    scenarios: Path | None = None,
    output_r: float | None = None,
) -> list[RunSpec]:
    """Every run of the study: per case the LQR once (it has no soft limits) and both MPCs at
    each ``r`` (of all families, or of the input families with the outputs at ``output_r``);
    Fig. 7/8 at their file's seed, Table 3 at seeds ``1..seeds``."""
    folder = scenario_dir(scenarios)
    specs: list[RunSpec] = []
    for case in COMPARISONS:
        path = folder / case.scenario
        data = read_toml(path, "scenario")
        parse_scenario(data, path)  # a bad file is reported before any run
        case_seeds = range(1, seeds + 1) if case is TABLE3 else [int(data.get("seed", 1))]
        for seed in case_seeds:
            specs.append(_spec(case, data, path, "lqr", None, seed))
            for r in grid:
                specs += [_spec(case, data, path, c, r, seed, output_r) for c in MPC_CONTROLLERS]
    return specs


def _numbers(rows: pd.DataFrame, case: str, r: float, seed: int | None) -> dict[str, dict]:
    """``controller -> metrics`` of ``case`` at ``r`` (the LQR's whatever ``r``) and ``seed``
    (``None``: the case's only seed)."""
    mine = rows[rows["param.case"] == case]
    if seed is not None:
        mine = mine[mine["param.seed"] == seed]
    found: dict[str, dict] = {}
    for row in mine.to_dict("records"):
        if row["controller"] == "lqr" or math.isclose(row["param.r"], r):
            found[row["controller"]] = row
    return found


def _holds(case: str, numbers: Mapping[str, Mapping]) -> dict[str, bool]:
    """Each claim of :data:`CLAIMS` on ``case``, judged on ``numbers``: text -> holds."""
    return {
        claim.text: judge(claim, {case: numbers}).holds for claim in CLAIMS if claim.runs == case
    }


def _jerk_order(numbers: Mapping[str, Mapping], metric: str) -> bool:
    """Whether the dynamic MPC has the lowest Table 3 ``metric`` (measured jerk if reported)."""
    values = {c: metric_value(numbers.get(c, {}), "table3", metric)[1] for c in CONTROLLERS}
    if any(v is None for v in values.values()):
        return False
    return all(values["dynamic"] < values[c] for c in CONTROLLERS if c != "dynamic")


def grid_row(rows: pd.DataFrame, r: float, seeds: int, output_r: float | None = None) -> dict:
    """One row of the calibration table: ``r``, the score, each term's value and the claims
    (``output_r``: the output families' fixed ``r``, ``None`` when ``r`` serves all)."""
    numbers = {
        case.key: _numbers(rows, case.key, r, SCORED_SEED if case is TABLE3 else None)
        for case in COMPARISONS
    }
    row: dict = {
        "r": r,
        "r_output": r if output_r is None else output_r,
        "families": "all" if output_r is None else "inputs",
        "slack_cost_per_unit2": paper_mpc(r).slack_weight / (2 * r * r),
    }
    jerk_source = "-"
    for term in TERMS:
        used, value = term_value(term, numbers)
        row[term.column] = value
        if term.metric in MEASURED_JERK:
            jerk_source = used
    row["score"] = score(row)
    row["table3_jerk_metric"] = jerk_source
    for case in (FIG7, FIG8):
        held = _holds(case.key, numbers[case.key])
        row[f"{case.key}_claims_held"] = sum(held.values())
        row[f"{case.key}_claims"] = len(held)
    row["fig7_fig8_hold"] = all(
        row[f"{c.key}_claims_held"] == row[f"{c.key}_claims"] for c in (FIG7, FIG8)
    )
    for metric, label in (("max_abs_jerk_mps3", "max"), ("average_abs_jerk_mps3", "mean")):
        row[f"table3_{label}_jerk_seeds_held"] = sum(
            _jerk_order(_numbers(rows, "table3", r, seed), metric) for seed in range(1, seeds + 1)
        )
    row["table3_seeds"] = seeds
    return row


def calibration_table(
    results: pd.DataFrame, grid: Sequence[float], seeds: int, output_r: float | None = None
) -> pd.DataFrame:
    """One :func:`grid_row` per ``r`` of ``grid`` (largest first) from the batch's rows."""
    ok = results[results["status"] == "ok"]
    failed = results[results["status"] != "ok"]
    if len(failed):
        first = failed.iloc[0]
        raise BatchError(
            f"{len(failed)} calibration runs failed, e.g. {first['key']}: {first['error']}"
        )
    rows = [grid_row(ok, r, seeds, output_r) for r in sorted(grid, reverse=True)]
    return pd.DataFrame(rows)


def keeps_claims(table: pd.DataFrame) -> pd.Series:
    """Per row: every Fig. 7 and Fig. 8 claim holds, and the Table 3 max-jerk claim in at
    least :data:`TABLE3_JERK_SHARE` of the seeds (Table 3's mean jerk and min gap are not
    required: see docs/decisions.md, "Calibrating r: the claims first, then the score")."""
    share = table["table3_max_jerk_seeds_held"] / table["table3_seeds"]
    return table["fig7_fig8_hold"] & (share >= TABLE3_JERK_SHARE - 1e-9)


def choose(table: pd.DataFrame) -> tuple[pd.Series, bool]:
    """The row of lowest score among those that keep the claims (:func:`keeps_claims`,
    ``True``), else the row of lowest score (``False``)."""
    holding = table[keeps_claims(table)]
    if len(holding):
        return holding.loc[holding["score"].idxmin()], True
    return table.loc[table["score"].idxmin()], False


# --------------------------------------------------------------------------------------------
# Outputs.


def _cell(value) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    return f"{value:.3g}" if isinstance(value, float) else str(value)


def _pairs() -> list[tuple[str, Term, Term]]:
    """``(label, constant term, dynamic term)`` per printed metric, in the order of
    :data:`~acc_sumo.studies.paper.score.TERMS`."""
    by_column = {t.column: t for t in TERMS}
    out = []
    for t in TERMS[::2]:
        label = f"{t.case.replace('fig', 'Fig. ').replace('table3', 'T3')} {t.metric}"
        dynamic = by_column[f"{t.case}.{t.metric}.dynamic"]
        out.append((label, t, dynamic))
    return out


def grouped(table: pd.DataFrame) -> bool:
    """Whether the table's ``r`` is the input families' with the outputs held fixed."""
    return bool((table["families"] == "inputs").all())


def families_text(table: pd.DataFrame) -> str:
    """Which families the table's ``r`` relaxes, in words."""
    if not grouped(table):
        return f"One r for all {FAMILY_COUNT} families ({', '.join(family_names())})."
    output_r = float(table["r_output"].iloc[0])
    return (
        f"r of the input families {INPUTS}; the output families {OUTPUTS} at r = {output_r:g} "
        "(`--output-r`, the grouping of `acc_sumo.controller.mpc`)."
    )


def preset_text(table: pd.DataFrame) -> str:
    """Where the chosen value lives in the code."""
    if grouped(table):
        return (
            "the `*-fit` presets' value is `FIT_INPUT_RELAXATION` in "
            f"`acc_sumo/controller/presets.py` (now {FIT_INPUT_RELAXATION:g})."
        )
    return (
        "the paper presets' value is `CALIBRATED_RELAXATION` in "
        f"`acc_sumo/controller/presets.py` (now {CALIBRATED_RELAXATION:g})."
    )


def markdown(table: pd.DataFrame, chosen: pd.Series, constrained: bool) -> str:
    """``calibration.md``: the paper's row, one row per ``r``, and the choice."""
    pairs = _pairs()
    seeds = int(table["table3_seeds"].iloc[0])
    head = ["r", "gamma/(2r^2)", "score", "Fig. 7/8 claims"]
    head += [label for label, _, _ in pairs] + [f"T3 jerk order (of {seeds} seeds) max / mean"]
    paper = (
        ["paper", "", "", ""]
        + [" / ".join("/".join(f"{p:g}" for p in t.paper) for t in (c, d)) for _, c, d in pairs]
        + [""]
    )
    lines = [
        "| " + " | ".join(head) + " |",
        "|---" * len(head) + "|",
        "| " + " | ".join(paper) + " |",
    ]
    for row in table.to_dict("records"):
        claims = (
            f"{row['fig7_claims_held']}/{row['fig7_claims']}, "
            f"{row['fig8_claims_held']}/{row['fig8_claims']}"
        )
        cells = [f"{row['r']:g}", f"{row['slack_cost_per_unit2']:.4g}", _cell(row["score"]), claims]
        cells += [f"{_cell(row[c.column])} / {_cell(row[d.column])}" for _, c, d in pairs]
        cells.append(f"{row['table3_max_jerk_seeds_held']} / {row['table3_mean_jerk_seeds_held']}")
        lines.append("| " + " | ".join(cells) + " |")
    rule = CHOICE_RULE if constrained else f"lowest score (no grid point: {CHOICE_RULE})"
    return "\n".join(
        [
            "# Calibration of the relaxation coefficients r (Eq. 22)",
            "",
            f"Generated by `acc-sumo calibrate` on {_dt.date.today().isoformat()}. "
            f"{families_text(table)} Score = mean "
            f"|ln(ours/paper)| over the {len(TERMS)} constant/dynamic MPC numbers the paper prints "
            "(`acc_sumo.studies.paper.score.TERMS`); cells are constant / dynamic. Fig. 7/8 with "
            f"ideal sensing, Table 3 with the fused sensors, seed {SCORED_SEED}; Table 3 jerk "
            f"metric: `{table['table3_jerk_metric'].iloc[0]}`. Slack cost per squared unit of "
            "violation: gamma/(2 r^2) (Eq. 24, H_eps = gamma).",
            "",
            *lines,
            "",
            f"Chosen ({rule}): **r = {chosen['r']:g}**, score {chosen['score']:.3f}; "
            f"{preset_text(table)}",
            "",
        ]
    )


def write_outputs(out: Path, table: pd.DataFrame) -> tuple[pd.Series, bool]:
    """The table (CSV, Parquet, Markdown), ``chosen.json`` and the figures under ``out``."""
    from acc_sumo.figures.calibration import plot_metrics_vs_r, plot_score_vs_r

    chosen, constrained = choose(table)
    table.to_csv(out / "calibration.csv", index=False)
    table.to_parquet(out / "calibration.parquet", index=False)
    (out / "calibration.md").write_text(markdown(table, chosen, constrained))
    summary = {
        "r": float(chosen["r"]),
        "r_output": float(chosen["r_output"]),
        "families": f"inputs {INPUTS}" if grouped(table) else "all",
        "score": float(chosen["score"]),
        "rule": CHOICE_RULE if constrained else "lowest score",
        "fig7_fig8_claims_hold": bool(chosen["fig7_fig8_hold"]),
        "table3_max_jerk_seeds_held": int(chosen["table3_max_jerk_seeds_held"]),
        "table3_seeds": int(chosen["table3_seeds"]),
        "grid": [float(r) for r in table["r"]],
        "date": _dt.date.today().isoformat(),
    }
    (out / "chosen.json").write_text(json.dumps(summary, indent=2) + "\n")
    panels = [(label, [c.column, d.column], [c.paper, d.paper]) for label, c, d in _pairs()]
    r_label = (
        f"r of the input families {INPUTS} (outputs at {float(table['r_output'].iloc[0]):g})"
        if grouped(table)
        else f"relaxation coefficient r (Eq. 22), all {FAMILY_COUNT} families"
    )
    plot_score_vs_r(
        table["r"],
        table["score"],
        float(chosen["r"]),
        out / "score_vs_r.png",
        keeps_claims(table),
        r_label,
    )
    plot_metrics_vs_r(table, panels, float(chosen["r"]), out / "metrics_vs_r.png", r_label)
    return chosen, constrained


def run_calibration(
    out: Path,
    grid: Sequence[float] = DEFAULT_GRID,
    seeds: int = DEFAULT_SEEDS,
    workers: int | None = None,
    progress: Progress | None = None,
    scenarios: Path | None = None,
    output_r: float | None = None,
) -> tuple[pd.DataFrame, pd.Series, bool]:
    """Run the study into ``out`` (its ``batch/`` rows are remade); ``output_r``: the grid is the
    input families' ``r``, the output families held at ``output_r`` (``None``: one ``r`` for
    all). Returns the table, the chosen row and whether it keeps every Fig. 7/8 claim. Raises
    :class:`ValueError` for a bad grid, ``FileNotFoundError`` without the scenario files,
    :class:`BatchError` when runs fail."""
    check_grid(grid, seeds, output_r)
    specs = plan(grid, seeds, scenarios, output_r)
    batch = out / "batch"
    if batch.exists():
        shutil.rmtree(batch)
    report = run_batch(specs, batch, workers=workers, progress=progress)
    results = pd.read_parquet(batch / "results.parquet")
    if report.counts["ok"] != len(specs):
        calibration_table(results, grid, seeds, output_r)  # raises with the first failure
    table = calibration_table(results, grid, seeds, output_r)
    shutil.rmtree(batch / "runs")  # one file per run; results.parquet holds them all
    chosen, constrained = write_outputs(out, table)
    return table, chosen, constrained
