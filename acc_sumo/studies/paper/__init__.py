"""``acc-sumo paper``: regenerate every figure and table of the paper's results, and REPORT.md.

The parts depend downward, each on the ones before it only:

- :mod:`~acc_sumo.studies.paper.reference`: the paper's printed numbers and the cases that
  reproduce them;
- :mod:`~acc_sumo.studies.paper.claims`: its qualitative claims as records, and :func:`judge`;
- :mod:`~acc_sumo.studies.paper.score`: the score of our MPC numbers against the printed ones
  (also what ``acc-sumo calibrate`` minimises);
- :mod:`~acc_sumo.studies.paper.run`: running the cases into :class:`PaperRuns`;
- :mod:`~acc_sumo.studies.paper.why_not` and :mod:`~acc_sumo.studies.paper.report`: REPORT.md,
  every sentence that states a number computed from the runs.

:func:`run_paper`, the command, runs the steps and writes the report.
"""

from __future__ import annotations

from pathlib import Path

from acc_sumo.studies.paper.reference import scenario_dir
from acc_sumo.studies.paper.report import write_report
from acc_sumo.studies.paper.run import PaperRuns, steps
from acc_sumo.studies.progress import Progress

__all__ = ["run_paper"]


def run_paper(out: Path, progress: Progress | None = None, scenarios: Path | None = None) -> Path:
    """Run every case, write the figures and tables under ``out`` and ``out/REPORT.md``.

    ``progress`` is told the steps done (a case each, then the report), labelled by name.
    """
    folder = scenario_dir(scenarios)
    out.mkdir(parents=True, exist_ok=True)
    todo = steps()
    total = len(todo) + 1
    if progress is not None:
        progress(0, total, "")
    runs = PaperRuns()
    for done, (name, step) in enumerate(todo, start=1):
        step(folder, out, runs)
        if progress is not None:
            progress(done, total, name)
    report = write_report(out, runs, folder.parent)
    if progress is not None:
        progress(total, total, "report")
    return report
