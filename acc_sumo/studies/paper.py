"""``acc-sumo paper``: regenerate every figure and table of the paper's results, and REPORT.md.

The paper's simulation cases (Fig. 7, 8) ran in MATLAB/Simulink with CarSim and no sensor
models, so they run here with ``--sensors ideal``; its vehicle experiments (Fig. 10-13,
Table 3) used the real radar and camera, so they run with the fused sensors. The presets
follow the paper (``simulation`` / ``experiment``); nothing is tuned per case.
"""

from __future__ import annotations

import datetime as _dt
import json
import subprocess
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from acc_sumo.figures.comparison import plot_comparison
from acc_sumo.figures.fusion import plot_fusion
from acc_sumo.figures.fuzzy import plot_membership_functions, plot_output_surfaces
from acc_sumo.metrics import PAPER_TABLE3_KEYS
from acc_sumo.scenario import load_scenario
from acc_sumo.simulation import SimulationSettings, run_scenario
from acc_sumo.studies.compare import compare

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

PAPER_FIG7 = {  # SPEC section 10, as printed
    "max_decel_mps2": {"lqr": -4.4, "constant": -4.0, "dynamic": -5.5},
    "min_gap_m": {"lqr": 8.2, "constant": 8.4, "dynamic": 10.4},
}
PAPER_FIG8 = {  # the text does not say which of 35.1 / 38.0 is LQR's: listed as printed
    "max_speed_mps": {"lqr": "35.1 or 38.0", "constant": "38.0 or 35.1", "dynamic": 30.9},
    "max_accel_mps2": {"lqr": 4.85, "constant": 4.46, "dynamic": 0.54},
    "max_decel_mps2": {"lqr": -1.39, "constant": -2.56, "dynamic": -0.79},
}
PAPER_TABLE3 = {
    "driving_time_s": {"lqr": 9.62, "constant": 7.64, "dynamic": 7.92},
    "average_accel_mps2": {"lqr": 0.591, "constant": 0.793, "dynamic": 0.312},
    "average_decel_mps2": {"lqr": -0.304, "constant": -0.553, "dynamic": -0.334},
    "max_abs_jerk_mps3": {"lqr": 19.74, "constant": 10.12, "dynamic": 6.78},
    "average_abs_jerk_mps3": {"lqr": 0.96, "constant": 1.10, "dynamic": 0.62},
    "average_speed_mps": {"lqr": 0.976, "constant": 1.635, "dynamic": 1.073},
    "min_gap_m": {"lqr": 2.880, "constant": 1.963, "dynamic": 3.229},
    "max_distance_error_m": {"lqr": -1.186, "constant": -2.213, "dynamic": -0.890},
}


@dataclass
class Claim:
    """One of the paper's qualitative claims and whether our numbers reproduce it."""

    case: str
    text: str
    holds: bool
    evidence: str


def _metrics(out: Path, stem: str) -> dict[str, dict]:
    """Metrics of each controller of one comparison, read back from disk."""
    result = {}
    for controller in CONTROLLERS:
        path = out / stem / controller / "metrics.json"
        if path.exists():
            result[controller] = json.loads(path.read_text())
    return result


def _fmt(value) -> str:
    if value is None:
        return "-"
    if isinstance(value, float):
        return f"{value:.3g}" if abs(value) < 100 else f"{value:.1f}"
    return str(value)


def _table(rows: dict[str, dict], ours: dict[str, dict]) -> str:
    head = "| metric | " + " | ".join(f"paper {c} | ours {c}" for c in CONTROLLERS) + " |"
    lines = [head, "|---" * (1 + 2 * len(CONTROLLERS)) + "|"]
    for key, paper in rows.items():
        cells = []
        for c in CONTROLLERS:
            cells += [_fmt(paper.get(c)), _fmt(ours.get(c, {}).get(key))]
        lines.append(f"| `{key}` | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _ranked(ours: dict[str, dict], key: str, best: Callable[[list], object]) -> tuple[str, str]:
    values = {c: ours[c].get(key) for c in CONTROLLERS if ours.get(c, {}).get(key) is not None}
    winner = best(values, key=values.get) if values else ""
    return winner, ", ".join(f"{c} {_fmt(v)}" for c, v in values.items())


def claims(fig7: dict, fig8: dict, table3: dict, fig12: dict, fusion: dict) -> list[Claim]:
    """The paper's qualitative claims (SPEC section 10), judged on our numbers."""
    out = []
    winner, text = _ranked(fig7, "min_gap_m", max)
    out.append(
        Claim(
            "Fig. 7 cut-in",
            "dynamic MPC keeps the largest minimum gap",
            winner == "dynamic",
            f"min gap: {text} m",
        )
    )
    winner, text = _ranked(fig7, "max_decel_mps2", min)
    out.append(
        Claim(
            "Fig. 7 cut-in",
            "dynamic MPC brakes hardest",
            winner == "dynamic",
            f"max deceleration: {text} m/s^2",
        )
    )
    winner, text = _ranked(fig8, "max_accel_mps2", min)
    out.append(
        Claim(
            "Fig. 8 approach",
            "dynamic MPC has the smallest peak acceleration",
            winner == "dynamic",
            f"max acceleration: {text} m/s^2",
        )
    )
    winner, text = _ranked(fig8, "max_speed_mps", min)
    out.append(
        Claim(
            "Fig. 8 approach",
            "dynamic MPC overshoots the lead's speed least",
            winner == "dynamic",
            f"max speed: {text} m/s",
        )
    )
    winner, text = _ranked(table3, "max_abs_jerk_mps3", min)
    out.append(
        Claim(
            "Table 3",
            "dynamic MPC has the lowest maximum jerk",
            winner == "dynamic",
            f"max abs jerk: {text} m/s^3",
        )
    )
    winner, text = _ranked(table3, "average_abs_jerk_mps3", min)
    out.append(
        Claim(
            "Table 3",
            "dynamic MPC has the lowest average jerk",
            winner == "dynamic",
            f"mean abs jerk: {text} m/s^3",
        )
    )
    winner, text = _ranked(table3, "min_gap_m", max)
    out.append(
        Claim(
            "Table 3",
            "dynamic MPC keeps the largest minimum distance",
            winner == "dynamic",
            f"min gap: {text} m",
        )
    )
    winner, text = _ranked(table3, "max_distance_error_m", max)
    out.append(
        Claim(
            "Table 3",
            "dynamic MPC has the smallest distance error while too close",
            winner == "dynamic",
            f"most negative dd: {text} m",
        )
    )
    low, high = fig12.get("[10,10,10]", {}), fig12.get("[10,10,25]", {})
    if low and high:
        out.append(
            Claim(
                "Fig. 12",
                "a larger Q_a lowers the acceleration",
                high["max_accel_mps2"] < low["max_accel_mps2"],
                f"max acceleration: [10,10,10] {_fmt(low['max_accel_mps2'])}, "
                f"[10,10,25] {_fmt(high['max_accel_mps2'])} m/s^2",
            )
        )
    if fusion:
        lat = fusion["fused_lat_rmse_m"] < fusion["radar_lat_rmse_m"]
        lon = fusion["fused_long_rmse_m"] < fusion["camera_long_rmse_m"]
        lost = fusion["fused_lost_fraction"] < min(
            fusion["radar_raw_lost_fraction"], fusion["camera_raw_lost_fraction"]
        )
        out.append(
            Claim(
                "Fig. 10-11 fusion",
                "the fused target is better laterally than the radar, "
                "longitudinally than the camera, and loses fewer frames than either",
                lat and lon and lost,
                f"lateral RMSE fused {_fmt(fusion['fused_lat_rmse_m'])} vs radar "
                f"{_fmt(fusion['radar_lat_rmse_m'])} m; longitudinal fused "
                f"{_fmt(fusion['fused_long_rmse_m'])} vs camera "
                f"{_fmt(fusion['camera_long_rmse_m'])} m; lost fused "
                f"{_fmt(fusion['fused_lost_fraction'])} vs radar "
                f"{_fmt(fusion['radar_raw_lost_fraction'])}, camera "
                f"{_fmt(fusion['camera_raw_lost_fraction'])}",
            )
        )
    return out


def _git_revision(root: Path) -> str:
    """Short commit id of the project at ``root``, marked when its code or scenarios differ."""
    run = {"cwd": root, "capture_output": True, "text": True, "check": True}
    try:
        revision = subprocess.run(["git", "rev-parse", "--short", "HEAD"], **run).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "acc_sumo", "scenarios"], **run)
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return revision + ("+local changes" if dirty.stdout.strip() else "")


def run_paper(out: Path, progress: bool = True, scenarios: Path | None = None) -> Path:
    """Run every case, write the figures and tables under ``out`` and ``out/REPORT.md``."""
    from tqdm import tqdm

    folder = scenario_dir(scenarios)

    out.mkdir(parents=True, exist_ok=True)
    steps = ["fuzzy", "fig7", "fig8", "fusion", "fig12", "table3", "report"]
    bar = tqdm(total=len(steps), desc="paper", unit="case", disable=not progress or None)

    def done(name: str) -> None:
        bar.set_postfix_str(name)
        bar.update(1)

    plot_membership_functions(out / "fig3_membership.png")
    plot_output_surfaces(out / "fig4_surfaces.png")
    done("fuzzy")
    compare(
        [folder / "cut_in/paper_fig7.toml"],
        list(CONTROLLERS),
        out,
        sensors="ideal",
        progress=False,
    )
    done("fig7")
    compare(
        [folder / "approach/paper_fig8.toml"],
        list(CONTROLLERS),
        out,
        sensors="ideal",
        progress=False,
    )
    done("fig8")
    crossing = load_scenario(folder / "fusion/person_crossing.toml")
    fusion_run = run_scenario(crossing, SimulationSettings(controller="dynamic"))
    (out / "person_crossing").mkdir(exist_ok=True)
    fusion_run.trace.to_parquet(out / "person_crossing" / "trace.parquet", index=False)
    (out / "person_crossing" / "metrics.json").write_text(
        json.dumps(fusion_run.metrics, indent=2) + "\n"
    )
    plot_fusion(fusion_run.trace, out / "fig10_11_fusion.png", crossing.title)
    done("fusion")
    fig12_scenario = load_scenario(folder / "experiment/paper_fig12.toml")
    fig12_traces, fig12 = {}, {}
    for weights in ((10.0, 10.0, 10.0), (10.0, 10.0, 25.0)):
        label = "[" + ",".join(f"{w:g}" for w in weights) + "]"
        run = run_scenario(
            fig12_scenario, SimulationSettings(controller="constant", constant_weights=weights)
        )
        fig12_traces[f"constant {label}"], fig12[label] = run.trace, run.metrics
    plot_comparison(fig12_traces, out / "fig12_weights.png", fig12_scenario.title)
    (out / "fig12_metrics.json").write_text(json.dumps(fig12, indent=2) + "\n")
    done("fig12")
    compare([folder / "stop_and_go/paper_table3.toml"], list(CONTROLLERS), out, progress=False)
    done("table3")
    (out / "summary.csv").unlink(missing_ok=True)  # per-scenario tables are the record
    report = write_report(out, fig12, fusion_run.metrics, folder.parent)
    done("report")
    bar.close()
    return report


def write_report(out: Path, fig12: dict, fusion: dict, project: Path = SOURCE_ROOT) -> Path:
    """REPORT.md: our numbers next to the paper's, and a verdict on each claim."""
    fig7, fig8 = _metrics(out, "paper_fig7"), _metrics(out, "paper_fig8")
    table3 = _metrics(out, "paper_table3")
    verdicts = claims(fig7, fig8, table3, fig12, fusion)
    lines = [
        "# Reproduction report: Wu et al., MSSP 209 (2024)",
        "",
        f"Generated by `acc-sumo paper` at revision `{_git_revision(project)}` on "
        f"{_dt.date.today().isoformat()}. Simulation cases (Fig. 7, 8) use the `simulation` "
        "preset and ideal sensing, as the paper's Simulink/CarSim study did; the experiment "
        "cases (Fig. 10-13, Table 3) use the `experiment` preset and the radar + camera fusion. "
        "Every figure and table is drawn from the run traces alone (`*/trace.parquet`, written "
        "by the command, not committed).",
        "",
        "## The paper's claims",
        "",
        "| case | claim | reproduced | our numbers |",
        "|---|---|---|---|",
        *(
            f"| {c.case} | {c.text} | {'yes' if c.holds else '**no**'} | {c.evidence} |"
            for c in verdicts
        ),
        "",
        f"{sum(c.holds for c in verdicts)} of {len(verdicts)} claims reproduced. "
        "Where one is not, see *Why not* below.",
        "",
        "## Fig. 7: cut-in (`paper_fig7/comparison.png`)",
        "",
        _table(PAPER_FIG7, fig7),
        "",
        "## Fig. 8: approach (`paper_fig8/comparison.png`)",
        "",
        _table(PAPER_FIG8, fig8),
        "",
        "## Table 3 and Fig. 13: stopped target 14 m ahead (`paper_table3/comparison.png`)",
        "",
        _table({k: PAPER_TABLE3[k] for k in PAPER_TABLE3_KEYS}, table3),
        "",
        "## Fig. 12: constant weights [10,10,10] vs [10,10,25] (`fig12_weights.png`)",
        "",
        "| metric | [10,10,10] | [10,10,25] |",
        "|---|---|---|",
        *(
            f"| `{k}` | {_fmt(fig12.get('[10,10,10]', {}).get(k))} | "
            f"{_fmt(fig12.get('[10,10,25]', {}).get(k))} |"
            for k in (
                "max_accel_mps2",
                "max_decel_mps2",
                "min_gap_m",
                "max_distance_error_m",
                "rms_accel_mps2",
            )
        ),
        "",
        "## Fig. 10-11: a person crossing (`fig10_11_fusion.png`)",
        "",
        "| source | longitudinal RMSE m | lateral RMSE m | lost fraction |",
        "|---|---|---|---|",
        *(
            f"| {s} | {_fmt(fusion.get(s + '_long_rmse_m'))} | "
            f"{_fmt(fusion.get(s + '_lat_rmse_m'))} | {_fmt(fusion.get(s + '_lost_fraction'))} |"
            for s in ("radar_raw", "camera_raw", "radar", "camera", "fused")
        ),
        "",
        "## Fig. 3-4: the fuzzy scheduler (`fig3_membership.png`, `fig4_surfaces.png`)",
        "",
        "Membership functions spread evenly over each universe (the paper gives their shapes "
        "only in a figure); Table 1 exactly.",
        "",
        "## Why not",
        "",
        *WHY_NOT,
        "",
    ]
    report = out / "REPORT.md"
    report.write_text("\n".join(lines))
    return report


WHY_NOT = [
    "- **Magnitudes of the MPC runs.** The paper's soft constraints (gamma = 20, relaxation "
    "coefficients r = -/+1, which the paper leaves open) are cheap: the 0.06 m/s^2 move limit "
    "and the +-5 m/s^2 acceleration limit are routinely exceeded in the optimal plans (see each "
    "comparison table's `soft_*` rows). So the constant and dynamic MPCs accelerate and brake "
    "much harder than the paper prints (e.g. Fig. 8: 0.54 m/s^2 in the paper). An independent "
    "study (SPEC section 12) reached the paper's magnitudes only with soft limits about ten "
    "times costlier; we keep the paper's printed weights and report the difference.",
    "- **Plant and lower level.** Our EV plant with a PID in actuator units follows a_des "
    "like K_L/(T_L s + 1) with T_L about 0.53 s but overshoots drive steps by about 24 %, and "
    "its brake allows up to 1 g, so peak decelerations can exceed the paper's CarSim model's.",
    "- **Table 3 jerk and distance.** The dynamic MPC is smoother than the constant-weight "
    "MPC (lower maximum and mean jerk), but our LQR, through the same lower level, is the "
    "smoothest of the three: the paper's LQR jerk peak of 19.7 m/s^3 points at a harsher "
    "lower level or sensor path on its vehicle than ours. All three stop within a few "
    "decimetres of the standstill distance l = 4 m, so the paper's larger dynamic-MPC margin "
    "does not appear (SPEC section 12 found the same on an ideal plant).",
    "- **Driving time.** Ours is longer than the paper's (9.7-14 s against 7.6-9.6 s): the "
    "target becomes valid only after the radar's 5-cycle check and the LQR's last metre is a "
    "slow creep; the ranking (LQR slowest) is the paper's.",
]
