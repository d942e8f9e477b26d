"""SUMO's command line: the options of every run, and SUMO's own outputs a run may write."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from acc_sumo.checks import require
from acc_sumo.scenario import Scenario
from acc_sumo.traffic.gui import GuiOptions

LATERAL_RESOLUTION_M = 0.4
"""Sublane width of SUMO's sublane model: lane changes move vehicles laterally over time."""

SUMO_OUTPUTS: dict[str, str] = {
    "fcd": "--fcd-output",
    "tripinfo": "--tripinfo-output",
    "collisions": "--collision-output",
}
"""SUMO's own outputs a run can write (``--sumo-output fcd,tripinfo,collisions``): every
vehicle's position and speed per step, each trip's summary, each collision."""


@dataclass(frozen=True)
class SumoOutputs:
    """Which of SUMO's own outputs to write, and where (``<folder>/sumo_<kind>.xml``)."""

    folder: Path | None = None
    kinds: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        known = set(self.kinds) <= set(SUMO_OUTPUTS)
        require(known, self, "kinds", f"SUMO outputs among {sorted(SUMO_OUTPUTS)}")
        require(not self.kinds or self.folder is not None, self, "folder", "given for SUMO outputs")

    def options(self) -> dict[str, str]:
        """SUMO command-line options writing the outputs."""
        if self.folder is None:
            return {}
        return {SUMO_OUTPUTS[k]: str(self.folder / f"sumo_{k}.xml") for k in self.kinds}


def run_options(
    scenario: Scenario, outputs: SumoOutputs, gui: GuiOptions | None, log: Path
) -> dict[str, str]:
    """The options of every run (the generated highway's and a bring-your-own set-up's):
    the control period as SUMO's step, ballistic update, no teleporting, collisions only
    on physical contact, seeded, warnings to the log, SUMO's outputs, the GUI's."""
    options = {
        "--step-length": repr(scenario.step_s),
        "--step-method.ballistic": "true",
        "--time-to-teleport": "-1",
        "--collision.action": "warn",
        "--collision.check-junctions": "true",
        "--collision.mingap-factor": "0",
        "--seed": str(scenario.seed),
        "--no-step-log": "true",
        "--no-warnings": "true",
        "--xml-validation": "never",
        "--error-log": str(log),  # warnings to the log only (--no-warnings: console)
        **outputs.options(),
    }
    if gui is not None:
        options.update(gui.options(scenario.step_s))
    return options


def highway_command(network: Path, routes: Path, options: dict[str, str], binary: str) -> list[str]:
    """SUMO's command line on the generated highway: its network and route file, the sublane
    model, and the ``options`` of every run."""
    command = {
        "--net-file": str(network),
        "--route-files": str(routes),
        "--lateral-resolution": repr(LATERAL_RESOLUTION_M),
        **options,
    }
    return [binary, *(item for pair in command.items() for item in pair)]
