"""The paper's printed numbers and the cases that reproduce them.

Each number is the paper's, as printed (its Sec. 5.1-5.2 text on Fig. 7-8, its Table 3); each
case names the scenario file and the sensing that reproduce one figure or table.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from acc_sumo.controller.presets import Weights
from acc_sumo.metrics import PAPER_TABLE3_KEYS

SOURCE_ROOT = Path(__file__).resolve().parents[3]
"""The checkout this package lives in (an editable install); site-packages otherwise."""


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
    """A case that runs the three controllers on one scenario (``acc-sumo compare``)."""

    key: str
    """Name of its numbers in the runs (``PaperRuns.numbers``) and in the claims."""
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
