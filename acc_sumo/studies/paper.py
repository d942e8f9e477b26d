"""``acc-sumo paper``: regenerate every figure and table of the paper's results, and REPORT.md.

The paper's simulation cases (Fig. 7, 8) ran in MATLAB/Simulink with CarSim and no sensor
models, so they run here with ``--sensors ideal``; its vehicle experiments (Fig. 10-13,
Table 3) used the real radar and camera, so they run with the fused sensors. The presets
follow the paper (``simulation`` / ``experiment``); nothing is tuned per case.

The paper's printed numbers are data (:data:`PAPER_FIG7`, ...), its qualitative claims are
records (:data:`CLAIMS`) judged by one function (:func:`judge`), and every sentence of the
report that states a number computes it from the runs (:data:`WHY_NOT`).
"""

from __future__ import annotations

import datetime as _dt
import json
import subprocess
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from functools import partial
from pathlib import Path
from typing import Literal

from acc_sumo.controller import PRESETS
from acc_sumo.controller.presets import (
    CALIBRATED_RELAXATION,
    FIT_INPUT_RELAXATION,
    FIT_OF,
    LITERAL_OF,
    Weights,
)
from acc_sumo.metrics import METRIC_INFO, PAPER_TABLE3_KEYS
from acc_sumo.scenario import load_scenario
from acc_sumo.scenario.load import parse_scenario, read_toml
from acc_sumo.sensors.preprocess import PreprocessParams
from acc_sumo.simulation import SimulationSettings, run_scenario
from acc_sumo.studies.compare import compare, run_title
from acc_sumo.studies.output import portable_path
from acc_sumo.studies.progress import Progress

SOURCE_ROOT = Path(__file__).resolve().parents[2]
"""The checkout this module lives in (an editable install); site-packages otherwise."""


def scenario_dir(explicit: Path | None = None) -> Path:
    """Where the paper's scenario files are: ``explicit``, ``./scenarios`` (the project folder,
    where the README runs the command), or the checkout of an editable install."""
    candidates = (
        [explicit]
        if explicit is not None
        else [Path.cwd() / "scenarios", SOURCE_ROOT / "scenarios"]
    )
    for candidate in candidates:
        if (candidate / "cut_in" / "paper_fig7.toml").exists():
            return candidate
    raise FileNotFoundError(
        "the paper's scenario files were not found in "
        + " or ".join(str(c) for c in candidates)
        + ": run from the project folder or pass --scenarios DIR"
    )


CONTROLLERS = ("lqr", "constant", "dynamic")
"""The paper's three follow laws, in its order."""
MPC_CONTROLLERS = ("constant", "dynamic")
"""The two MPCs (the soft constraints' owners)."""
NAMES = {"lqr": "LQR", "constant": "constant MPC", "dynamic": "dynamic MPC"}
"""Each controller in the report's prose."""

PAPER_FIG7 = {  # the paper's Sec. 5.1 text on Fig. 7, as printed (the Fig. 8 ones: Sec. 5.2)
    "max_decel_mps2": {"lqr": -4.4, "constant": -4.0, "dynamic": -5.5},
    "min_gap_m": {"lqr": 8.2, "constant": 8.4, "dynamic": 10.4},
}
FIG8_MAX_SPEEDS_MPS: tuple[float, float] = (35.1, 38.0)
"""Sec. 5.2 text on Fig. 8: the LQR's and the constant MPC's max speeds, "35.1 m/s and 38.0 m/s,
respectively" after naming "the other two strategies" without their order."""
PAPER_FIG8 = {  # the text does not say which of 35.1 / 38.0 is LQR's: listed as printed
    "max_speed_mps": {
        "lqr": "{:.1f} or {:.1f}".format(*FIG8_MAX_SPEEDS_MPS),
        "constant": "{1:.1f} or {0:.1f}".format(*FIG8_MAX_SPEEDS_MPS),
        "dynamic": 30.9,
    },
    "max_accel_mps2": {"lqr": 4.85, "constant": 4.46, "dynamic": 0.54},
    "max_decel_mps2": {"lqr": -1.39, "constant": -2.56, "dynamic": -0.79},
}
PAPER_TABLE3 = {  # Table 3 of Sec. 6.2, as printed
    "driving_time_s": {"lqr": 9.62, "constant": 7.64, "dynamic": 7.92},
    "average_accel_mps2": {"lqr": 0.591, "constant": 0.793, "dynamic": 0.312},
    "average_decel_mps2": {"lqr": -0.304, "constant": -0.553, "dynamic": -0.334},
    "max_abs_jerk_mps3": {"lqr": 19.74, "constant": 10.12, "dynamic": 6.78},
    "average_abs_jerk_mps3": {"lqr": 0.96, "constant": 1.10, "dynamic": 0.62},
    "average_speed_mps": {"lqr": 0.976, "constant": 1.635, "dynamic": 1.073},
    "min_gap_m": {"lqr": 2.880, "constant": 1.963, "dynamic": 3.229},
    "max_distance_error_m": {"lqr": -1.186, "constant": -2.213, "dynamic": -0.890},
}
FIG12_WEIGHTS: tuple[Weights, ...] = ((10.0, 10.0, 10.0), (10.0, 10.0, 25.0))
"""``(Q_d, Q_v, Q_a)`` of the two constant-MPC runs of Fig. 12."""
FIG12_ROWS = (
    "max_accel_mps2",
    "max_decel_mps2",
    "min_gap_m",
    "max_distance_error_m",
    "rms_accel_mps2",
)
"""Rows of the report's Fig. 12 table."""
FUSION_SOURCES = ("radar_raw", "camera_raw", "radar", "camera", "fused")
"""Rows of the report's Fig. 10-11 table: each estimate of the crossing person."""


def weights_label(weights: Weights) -> str:
    """``[10,10,25]``: the name of a Fig. 12 run."""
    return "[" + ",".join(f"{w:g}" for w in weights) + "]"


@dataclass(frozen=True)
class ComparisonCase:
    """A case that runs the three controllers on one scenario through :func:`compare`."""

    key: str
    """Name of its numbers in :class:`PaperRuns` and in :data:`CLAIMS`."""
    figure: str
    """The paper's figure or table (``Fig. 7``)."""
    subject: str
    """What happens, in two words."""
    scenario: str
    """Scenario file under the scenario folder."""
    sensors: str
    """``ideal`` for the paper's simulations, ``fusion`` for its vehicle experiments."""
    paper: Mapping[str, Mapping[str, float | str]]
    """The paper's printed numbers: metric -> controller -> value."""

    @property
    def stem(self) -> str:
        """Output folder of the comparison (the scenario file's stem)."""
        return Path(self.scenario).stem


FIG7 = ComparisonCase("fig7", "Fig. 7", "cut-in", "cut_in/paper_fig7.toml", "ideal", PAPER_FIG7)
FIG8 = ComparisonCase("fig8", "Fig. 8", "approach", "approach/paper_fig8.toml", "ideal", PAPER_FIG8)
TABLE3 = ComparisonCase(
    "table3",
    "Table 3 and Fig. 13",
    "stopped target",
    "stop_and_go/paper_table3.toml",
    "fusion",
    {
        **{key: PAPER_TABLE3[key] for key in PAPER_TABLE3_KEYS},
        # the paper's jerk is its vehicle's measured one: ours from the IMU, beside the plant's
        "max_abs_jerk_meas_mps3": PAPER_TABLE3["max_abs_jerk_mps3"],
        "average_abs_jerk_meas_mps3": PAPER_TABLE3["average_abs_jerk_mps3"],
    },
)
COMPARISONS: tuple[ComparisonCase, ...] = (FIG7, FIG8, TABLE3)
"""The comparison cases, in the report's order."""
FIG12_SCENARIO = "experiment/paper_fig12.toml"
FUSION_SCENARIO = "fusion/person_crossing.toml"


# --------------------------------------------------------------------------------------------
# The paper's claims, as records.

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
    """Whose numbers: a :class:`ComparisonCase` key, ``fig12`` or ``fusion``."""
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


def _check_values(check: Check, numbers: Mapping) -> dict[str, float]:
    """The values of ``check.metric`` that ``numbers`` holds, by name, in ``among`` order."""
    if "{}" in check.metric:
        found = {name: numbers.get(check.metric.format(name)) for name in check.among}
    else:
        found = {name: numbers.get(name, {}).get(check.metric) for name in check.among}
    return {name: value for name, value in found.items() if value is not None}


def _listing(check: Check, values: Mapping[str, object]) -> str:
    """``min gap: lqr 8.06, constant 10.8, dynamic 11.4 m``."""
    info = METRIC_INFO.get(check.metric.format(check.expected))
    unit = f" {info.unit}" if info is not None and info.unit else ""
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
        info = METRIC_INFO.get(check.metric.format(check.expected))
        unit = f" {info.unit}" if info is not None and info.unit else ""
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


def claims(fig7: dict, fig8: dict, table3: dict, fig12: dict, fusion: dict) -> list[Verdict]:
    """Every claim of :data:`CLAIMS` judged on our numbers (the fusion run's metrics, the
    others per run name)."""
    numbers = {"fig7": fig7, "fig8": fig8, "table3": table3, "fig12": fig12, "fusion": fusion}
    return [judge(claim, numbers) for claim in CLAIMS]


# --------------------------------------------------------------------------------------------
# Running the cases.


@dataclass
class PaperRuns:
    """What the report is written from: every case's numbers and scenario title."""

    numbers: dict[str, dict] = field(default_factory=dict)
    """Per case key (:class:`ComparisonCase` keys, ``fig12``, ``fusion``): run name -> metrics;
    for ``fusion`` the one run's metrics."""
    titles: dict[str, str] = field(default_factory=dict)
    """Per case key, the scenario's title."""
    seeds: dict[str, list[dict]] = field(default_factory=dict)
    """Per noisy-sensing case key (:data:`SEEDED_CASES`), the numbers of seeds
    ``1..``:data:`ROBUSTNESS_SEEDS` (each shaped like :attr:`numbers`' entry)."""
    literal: dict[str, dict] = field(default_factory=dict)
    """Per MPC comparison case key: run name -> metrics with the literal relaxation
    coefficients ``r = -/+1`` (the ``*-literal`` presets); the LQR's as in :attr:`numbers`."""
    fit: dict[str, dict] = field(default_factory=dict)
    """The same with the grouped fit (the ``*-fit`` presets: inputs at
    ``FIT_INPUT_RELAXATION``, outputs at 1)."""


def _run_comparison(case: ComparisonCase, folder: Path, out: Path, runs: PaperRuns) -> None:
    result = compare(
        [folder / case.scenario],
        list(CONTROLLERS),
        out,
        SimulationSettings(sensors=case.sensors),
        project=folder.parent,
        summary=False,
    )
    comparison = result.scenarios[case.stem]
    runs.titles[case.key] = comparison.title
    runs.numbers[case.key] = {c: r.metrics for c, r in comparison.runs.items() if r.ok}


ROBUSTNESS_SEEDS = 10
"""Seeds of the noisy-sensing cases whose claims the report counts (seed 1: the main runs)."""
SEEDED_CASES = ("table3", "fig12", "fusion")
"""The cases with the fused sensors (noise and dropouts differ per seed)."""


def _seeded(folder: Path, scenario: str, seed: int):
    """The scenario file ``scenario`` with its seed set to ``seed``."""
    path = folder / scenario
    return parse_scenario({**read_toml(path, "scenario"), "seed": seed}, path)


def _seed_numbers(folder: Path, key: str, seed: int) -> dict:
    """One seed's numbers of a noisy-sensing case, shaped like :attr:`PaperRuns.numbers`."""
    if key == "fusion":
        crossing = _seeded(folder, FUSION_SCENARIO, seed)
        return run_scenario(crossing, SimulationSettings(controller="dynamic")).metrics
    if key == "fig12":
        scenario = _seeded(folder, FIG12_SCENARIO, seed)
        return {
            weights_label(w): run_scenario(
                scenario, SimulationSettings(controller="constant", constant_weights=w)
            ).metrics
            for w in FIG12_WEIGHTS
        }
    scenario = _seeded(folder, TABLE3.scenario, seed)
    settings = SimulationSettings(sensors=TABLE3.sensors)
    return {c: run_scenario(scenario, replace(settings, controller=c)).metrics for c in CONTROLLERS}


def _run_seeds(folder: Path, out: Path, runs: PaperRuns) -> None:
    """The noisy-sensing cases at seeds ``1..ROBUSTNESS_SEEDS`` (seed 1 is the main run)."""
    for key in SEEDED_CASES:
        runs.seeds[key] = [runs.numbers.get(key, {})] + [
            _seed_numbers(folder, key, seed) for seed in range(2, ROBUSTNESS_SEEDS + 1)
        ]
    (out / "seeds_metrics.json").write_text(json.dumps(runs.seeds, indent=1) + "\n")


RELAXATION_VARIANTS: dict[str, dict[str, str]] = {"literal": LITERAL_OF, "fit": FIT_OF}
"""The report's other readings of Eq. (22): name -> each paper preset's twin preset (the
:class:`PaperRuns` field and ``<name>_metrics.json`` of the same name)."""


def _run_variant(variant: str, folder: Path, out: Path, runs: PaperRuns) -> None:
    """The MPC comparison cases again with the MPC of each preset's ``variant`` twin
    (:data:`RELAXATION_VARIANTS`); the LQR has no soft limits."""
    numbers: dict[str, dict] = getattr(runs, variant)
    for case in COMPARISONS:
        scenario = load_scenario(folder / case.scenario)
        mpc = PRESETS[RELAXATION_VARIANTS[variant][scenario.preset]].mpc
        settings = SimulationSettings(sensors=case.sensors, mpc=mpc)
        case_numbers = {
            c: run_scenario(scenario, replace(settings, controller=c)).metrics
            for c in MPC_CONTROLLERS
        }
        if "lqr" in runs.numbers.get(case.key, {}):
            case_numbers["lqr"] = runs.numbers[case.key]["lqr"]
        numbers[case.key] = case_numbers
    (out / f"{variant}_metrics.json").write_text(json.dumps(numbers, indent=1) + "\n")


def _run_fuzzy(folder: Path, out: Path, runs: PaperRuns) -> None:
    from acc_sumo.figures.fuzzy import plot_membership_functions, plot_output_surfaces
    from acc_sumo.figures.lower_loop import plot_lower_step_response

    plot_membership_functions(out / "fig3_membership.png")
    plot_output_surfaces(out / "fig4_surfaces.png")
    plot_lower_step_response(out / "lower_step_response.png")


def _run_fusion(folder: Path, out: Path, runs: PaperRuns) -> None:
    from acc_sumo.figures.fusion import FusionGates, plot_fusion

    crossing = load_scenario(folder / FUSION_SCENARIO)
    settings = SimulationSettings(controller="dynamic")
    result = run_scenario(crossing, settings)
    source = portable_path(folder / FUSION_SCENARIO, folder.parent, out / "person_crossing")
    result.write(out / "person_crossing", {"scenario_file": source})
    title = run_title(crossing, settings.sensors)
    gates = FusionGates.of(crossing.sensors)
    plot_fusion(result.trace, out / "fig10_11_fusion.png", title, gates)
    runs.titles["fusion"], runs.numbers["fusion"] = crossing.title, result.metrics


def _run_fig12(folder: Path, out: Path, runs: PaperRuns) -> None:
    from acc_sumo.figures.comparison import plot_comparison

    scenario = load_scenario(folder / FIG12_SCENARIO)
    traces, metrics = {}, {}
    for weights in FIG12_WEIGHTS:
        label = weights_label(weights)
        settings = SimulationSettings(controller="constant", constant_weights=weights)
        result = run_scenario(scenario, settings)
        traces[f"constant {label}"], metrics[label] = result.trace, result.metrics
    plot_comparison(traces, out / "fig12_weights.png", run_title(scenario, settings.sensors))
    (out / "fig12_metrics.json").write_text(json.dumps(metrics, indent=2) + "\n")
    runs.titles["fig12"], runs.numbers["fig12"] = scenario.title, metrics


def _steps() -> list[tuple[str, Callable[[Path, Path, PaperRuns], None]]]:
    """``run_paper``'s steps in order: name, and what it does with (folder, out, runs)."""
    return [
        ("fuzzy", _run_fuzzy),
        ("fig7", partial(_run_comparison, FIG7)),
        ("fig8", partial(_run_comparison, FIG8)),
        ("fusion", _run_fusion),
        ("fig12", _run_fig12),
        ("table3", partial(_run_comparison, TABLE3)),
        ("seeds", _run_seeds),
        ("literal", partial(_run_variant, "literal")),
        ("fit", partial(_run_variant, "fit")),
    ]


def run_paper(out: Path, progress: Progress | None = None, scenarios: Path | None = None) -> Path:
    """Run every case, write the figures and tables under ``out`` and ``out/REPORT.md``.

    ``progress`` is told the steps done (a case each, then the report), labelled by name.
    """
    folder = scenario_dir(scenarios)
    out.mkdir(parents=True, exist_ok=True)
    steps = _steps()
    total = len(steps) + 1
    if progress is not None:
        progress(0, total, "")
    runs = PaperRuns()
    for done, (name, step) in enumerate(steps, start=1):
        step(folder, out, runs)
        if progress is not None:
            progress(done, total, name)
    report = write_report(out, runs, folder.parent)
    if progress is not None:
        progress(total, total, "report")
    return report


# --------------------------------------------------------------------------------------------
# The report.


def _git_revision(root: Path) -> str:
    """Short commit id of the project at ``root``, marked when its code or scenarios differ."""
    run = {"cwd": root, "capture_output": True, "text": True, "check": True}
    try:
        revision = subprocess.run(["git", "rev-parse", "--short", "HEAD"], **run).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "acc_sumo", "scenarios"], **run)
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return revision + ("+local changes" if dirty.stdout.strip() else "")


def _table(rows: Mapping[str, Mapping], ours: Mapping[str, Mapping]) -> list[str]:
    """The paper's number beside ours, per metric row and controller."""
    head = "| metric | " + " | ".join(f"paper {c} | ours {c}" for c in CONTROLLERS) + " |"
    lines = [head, "|---" * (1 + 2 * len(CONTROLLERS)) + "|"]
    for key, paper in rows.items():
        cells = []
        for c in CONTROLLERS:
            cells += [shown(paper.get(c)), shown(ours.get(c, {}).get(key))]
        lines.append(f"| `{key}` | " + " | ".join(cells) + " |")
    return lines


def seeds_holding(claim: Claim, runs: PaperRuns) -> str:
    """``7 of 10``: the seeds of a noisy-sensing case whose numbers keep ``claim``; ``-`` for
    the ideal-sensing cases (deterministic)."""
    seeds = runs.seeds.get(claim.runs)
    if not seeds:
        return "-"
    held = sum(judge(claim, {claim.runs: numbers}).holds for numbers in seeds)
    return f"{held} of {len(seeds)}"


def variant_verdict(claim: Claim, numbers: Mapping[str, Mapping]) -> str:
    """The claim judged on a relaxation variant's ``numbers`` (:attr:`PaperRuns.literal`,
    :attr:`PaperRuns.fit`): ``yes (+1.2 m)``; ``-`` for the cases without MPC soft limits in
    play (Fig. 12, fusion) or not run."""
    if claim.runs not in numbers:
        return "-"
    verdict = judge(claim, numbers)
    return f"{'yes' if verdict.holds else '**no**'} ({margins(claim, numbers)})"


def _claims_section(runs: PaperRuns) -> list[str]:
    verdicts = [judge(claim, runs.numbers) for claim in CLAIMS]
    rows = [
        f"| {v.case} | {v.text} | {'yes' if v.holds else '**no**'} | "
        f"{margins(claim, runs.numbers)} | {seeds_holding(claim, runs)} | "
        f"{variant_verdict(claim, runs.literal)} | {variant_verdict(claim, runs.fit)} | "
        f"{v.paper} | {v.evidence} |"
        for claim, v in zip(CLAIMS, verdicts, strict=True)
    ]
    head = (
        "| case | claim | reproduced | margin | seeds holding | with r = -/+1 | with *-fit | "
        "the paper's numbers | our numbers |"
    )
    return [
        "## The paper's claims",
        "",
        f"Margin: by how much the expected run (the dynamic MPC, the larger Q_a, the fused "
        "target) beats the best of the others, in the metric's unit and relative to that "
        "value; negative when it does not. Seeds holding: of the noisy-sensing cases (fused "
        f"sensors), how many of seeds 1-{ROBUSTNESS_SEEDS} keep the claim (the tables below "
        "show seed 1). With r = -/+1: the claim with the literal relaxation coefficients "
        f"instead of the calibrated r = -/+{CALIBRATED_RELAXATION:g}; with *-fit: with the "
        "grouped fit of the `*-fit` presets (see *Calibration*).",
        "",
        head,
        "|---" * 9 + "|",
        *rows,
        "",
        f"{sum(v.holds for v in verdicts)} of {len(verdicts)} claims reproduced. "
        "Where one is not, see *Why not* below.",
    ]


def _calibration_section(runs: PaperRuns) -> list[str]:
    from acc_sumo.studies.calibrate import TERMS, metric_value, score

    def scored(numbers: Mapping[str, Mapping]) -> str:
        values = {
            t.column: metric_value(numbers.get(t.case, {}).get(t.controller, {}), t.case, t.metric)[
                1
            ]
            for t in TERMS
        }
        if any(v is None for v in values.values()):
            return "-"
        return f"{score(values):.3f}"

    return [
        "## Calibration of the soft constraints (`calibration/score_vs_r.png`)",
        "",
        "The relaxation coefficients r of Eq. 22 are open in the paper. One value for all five "
        "constraint families and every case, r = "
        f"-/+{CALIBRATED_RELAXATION:g}, was chosen by `acc-sumo calibrate` "
        "(`calibration/calibration.md`, `calibration/metrics_vs_r.png`): the lowest score, "
        "mean |ln(ours/paper)| over the 16 constant/dynamic MPC numbers the paper prints "
        "(Fig. 7, Fig. 8, Table 3 seed 1), among the values of r that keep every Fig. 7 and "
        "Fig. 8 claim and the Table 3 max-jerk claim in at least 7 of 10 seeds. No parameter "
        "is chosen "
        "per figure. Score of this report's runs: "
        f"{scored(runs.numbers)} with the calibrated r, {scored(runs.literal)} with the "
        "literal r = -/+1 (the `*-literal` presets). The `*-fit` presets relax only the input "
        f"families du, u by -/+{FIT_INPUT_RELAXATION:g} and the output families dd, dv, v by "
        "the literal 1 (`acc-sumo calibrate --output-r 1`, `calibration/grouped/`): score "
        f"{scored(runs.fit)}, closer to the printed numbers, but the constant MPC then "
        "collides with the stationary cars of `ncap_ad_stationary_130kmh` and `_80kmh` in "
        "`acc-sumo check` (even with the AEB at 130 km/h), so they are not the default: the "
        "paper's numbers ask for softer distance and closing-speed bounds than a "
        "collision-free baseline allows.",
    ]


def _comparison_section(case: ComparisonCase, runs: PaperRuns) -> list[str]:
    return [
        f"## {case.figure}: {case.subject} (`{case.stem}/comparison.png`)",
        "",
        f"Scenario `{case.scenario}`: {runs.titles.get(case.key, '-')}.",
        "",
        *_table(case.paper, runs.numbers.get(case.key, {})),
    ]


def _fig12_section(runs: PaperRuns) -> list[str]:
    fig12 = runs.numbers.get("fig12", {})
    labels = [weights_label(w) for w in FIG12_WEIGHTS]
    return [
        f"## Fig. 12: constant weights {' vs '.join(labels)} (`fig12_weights.png`)",
        "",
        f"Scenario `{FIG12_SCENARIO}`: {runs.titles.get('fig12', '-')}.",
        "",
        "| metric | " + " | ".join(labels) + " |",
        "|---" * (1 + len(labels)) + "|",
        *(
            f"| `{k}` | " + " | ".join(shown(fig12.get(w, {}).get(k)) for w in labels) + " |"
            for k in FIG12_ROWS
        ),
    ]


def _fusion_section(runs: PaperRuns) -> list[str]:
    fusion = runs.numbers.get("fusion", {})
    return [
        "## Fig. 10-11: a person crossing (`fig10_11_fusion.png`)",
        "",
        f"Scenario `{FUSION_SCENARIO}`: {runs.titles.get('fusion', '-')}.",
        "",
        "| source | longitudinal RMSE m | lateral RMSE m | lost fraction |",
        "|---|---|---|---|",
        *(
            f"| {s} | {shown(fusion.get(s + '_long_rmse_m'))} | "
            f"{shown(fusion.get(s + '_lat_rmse_m'))} | {shown(fusion.get(s + '_lost_fraction'))} |"
            for s in FUSION_SOURCES
        ),
    ]


def write_report(out: Path, runs: PaperRuns, project: Path = SOURCE_ROOT) -> Path:
    """REPORT.md: our numbers next to the paper's, and a verdict on each claim."""
    sections = [
        [
            "# Reproduction report: Wu et al., MSSP 209 (2024)",
            "",
            f"Generated by `acc-sumo paper` at revision `{_git_revision(project)}` on "
            f"{_dt.date.today().isoformat()}. Simulation cases (Fig. 7, 8) use the `simulation` "
            "preset and ideal sensing, as the paper's Simulink/CarSim study did; the experiment "
            "cases (Fig. 10-13, Table 3) use the `experiment` preset and the radar + camera "
            "fusion. Every figure and table is drawn from the run traces alone "
            "(`*/trace.parquet`, written by the command, not committed).",
        ],
        _claims_section(runs),
        _calibration_section(runs),
        *(_comparison_section(case, runs) for case in COMPARISONS),
        _fig12_section(runs),
        _fusion_section(runs),
        [
            "## Fig. 3-4: the fuzzy scheduler (`fig3_membership.png`, `fig4_surfaces.png`)",
            "",
            "The paper gives the membership shapes only in a figure. The input sets are "
            "spread evenly over each universe; the output sigmoids T and L are fitted once "
            "to the only weight value the paper prints (Q_d = 0.22 early in Fig. 8, "
            "`acc_sumo.controller.fuzzy.PRINTED_WEIGHTS`, `fit_output_shapes`), where evenly "
            "spread ones give 0.94-0.99; Table 1 exactly.",
        ],
        [
            "## The lower loop (`lower_step_response.png`)",
            "",
            "Steps of a_des through the lower controller and the plant, before and after the "
            "anti-windup of issue 14 (open in the paper): the integrator now waits while the "
            "feed-forward is still in transit (dead time and actuator lag), so drive steps no "
            "longer overshoot (24 % before) and the closed loop fits K_L/(T_L s + 1) "
            "(`acc_sumo.vehicle.params.LowerControllerParams.anti_windup`).",
        ],
        ["## Why not", "", *why_not(runs)],
    ]
    report = out / "REPORT.md"
    report.write_text("\n\n".join("\n".join(section) for section in sections) + "\n")
    return report


# --------------------------------------------------------------------------------------------
# Why not: each explanation states its numbers from the runs, and is left out when the numbers
# no longer show what it explains.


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
    du_active = _mpc_values(runs, "soft_du_active_fraction")
    u_active = _mpc_values(runs, "soft_u_active_fraction")
    if not harder or not du_active or not u_active:
        return None
    mpc = PRESETS["experiment"].mpc
    (r_min, r_max), du, u = mpc.relaxation_of("du"), mpc.du_bounds_mps2[1], mpc.u_bounds_mps2[1]
    peaks = "; ".join(
        f"max {'acceleration' if verb == 'accelerate' else 'deceleration'} {text} m/s^2"
        for verb, text in harder
    )
    return (
        "- **Magnitudes of the MPC runs.** The paper's soft constraints (gamma = "
        f"{mpc.slack_weight:g}, relaxation coefficients r = {r_min:g}/{r_max:+g}, which the "
        f"paper leaves open) are cheap: in the optimal plans the {du:g} m/s^2 move limit is "
        f"relaxed in {_span([100 * x for x in du_active])} % of the MPC steps and the +-{u:g} "
        f"m/s^2 acceleration limit in up to {shown(100 * max(u_active))} % (each comparison "
        f"table's `soft_*` rows). So the constant and dynamic MPCs "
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
