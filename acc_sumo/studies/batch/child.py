"""One bounded run in its own process (:func:`~acc_sumo.studies.batch.worker.run_bounded`).

``python -m acc_sumo.studies.batch.child RESULT PARENT_PID [TRACES_DIR]`` reads a pickled
:class:`~acc_sumo.studies.sweep.RunSpec` on stdin, does the run and writes its pickled row to
``RESULT`` (whole or not at all); it dies with the process ``PARENT_PID``.
"""

from __future__ import annotations

import os
import pickle
import sys
from pathlib import Path

from acc_sumo.studies.batch.worker import die_with_parent, run_one


def main(argv: list[str]) -> int:
    """Do the run of the spec on stdin; its row goes to ``argv[0]``."""
    result, parent_pid, *traces = argv
    die_with_parent(int(parent_pid))
    spec = pickle.load(sys.stdin.buffer)
    row = run_one(spec, traces[0] if traces else None)
    tmp = Path(f"{result}.tmp")
    tmp.write_bytes(pickle.dumps(row))
    os.replace(tmp, result)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
