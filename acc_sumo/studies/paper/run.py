"""Running the paper's cases: each step runs one case (or draws one figure) and records its
numbers in :class:`PaperRuns`, what the report is written from.

The paper's simulation cases (Fig. 7, 8) ran in MATLAB/Simulink with CarSim and no sensor
models, so they run here with ``--sensors ideal``; its vehicle experiments (Fig. 10-13,
Table 3) used the real radar and camera, so they run with the fused sensors. The presets
follow the paper (``simulation`` / ``experiment``); nothing is tuned per case.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from functools import partial
from pathlib import Path

from acc_sumo.controller import PRESETS
from acc_sumo.controller.presets import FIT_OF, LITERAL_OF
from acc_sumo.scenario import load_scenario
from acc_sumo.scenario.load import parse_scenario, read_toml
from acc_sumo.simulation import SimulationSettings, run_scenario
from acc_sumo.studies.compare import compare, run_title
from acc_sumo.studies.output import portable_path
from acc_sumo.studies.paper.reference import (
    COMPARISONS,
    CONTROLLERS,
    FIG7,
    FIG8,
    FIG12_SCENARIO,
    FIG12_WEIGHTS,
    FUSION_SCENARIO,
    MPC_CONTROLLERS,
    TABLE3,
    ComparisonCase,
    weights_label,
)

ROBUSTNESS_SEEDS = 10
"""Seeds of the noisy-sensing cases whose claims the report counts (seed 1: the main runs)."""
SEEDED_CASES = ("table3", "fig12", "fusion")
"""The cases with the fused sensors (noise and dropouts differ per seed)."""


@dataclass
class PaperRuns:
    """What the report is written from: every case's numbers and scenario title."""

    numbers: dict[str, dict] = field(default_factory=dict)
    """Per case key (:class:`~acc_sumo.studies.paper.reference.ComparisonCase` keys, ``fig12``,
    ``fusion``): run name -> metrics; for ``fusion`` the one run's metrics."""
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


Step = Callable[[Path, Path, PaperRuns], None]
"""One step of the study: what it does with (scenario folder, output folder, runs)."""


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


def steps() -> list[tuple[str, Step]]:
    """The study's steps in order: name, and what it does with (folder, out, runs)."""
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
