"""``acc-sumo --help`` without the heavy imports (issue 15): the parser's choices are written out
in ``acc_sumo.cli`` and must stay equal to the modules' own."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from acc_sumo import cli

ROOT = Path(__file__).resolve().parents[1]
HEAVY = ("pandas", "scipy", "libsumo", "pydantic", "matplotlib")


def _loaded_after(code: str) -> list[str]:
    probe = f"{code}; import sys; print(sorted(m for m in {HEAVY!r} if m in sys.modules))"
    result = subprocess.run(
        [sys.executable, "-c", probe], capture_output=True, text=True, check=False, cwd=ROOT
    )
    return result.stdout.strip().splitlines()[-1]


def test_importing_the_cli_loads_no_pandas_scipy_libsumo_or_pydantic():
    assert _loaded_after("import acc_sumo.cli") == "[]"


def test_help_of_every_command_loads_none_of_them():
    for argv in ([], ["run"], ["bench"], ["batch"]):
        code = (
            "import contextlib, io, acc_sumo.cli as c\n"
            "with contextlib.suppress(SystemExit), contextlib.redirect_stdout(io.StringIO()):\n"
            f"    c.main({[*argv, '--help']!r})"
        )
        assert _loaded_after(f"exec({code!r})") == "[]", argv


def test_the_written_out_choices_equal_the_modules_own():
    from acc_sumo.controller import CONTROLLERS, SOLVERS, SUMO_PEERS
    from acc_sumo.simulation import SENSORS
    from acc_sumo.traffic.sumo import SUMO_OUTPUTS

    assert cli.CONTROLLERS == CONTROLLERS
    assert tuple(SUMO_PEERS) == cli.SUMO_PEERS
    assert cli.SOLVERS == SOLVERS
    assert cli.SENSORS == SENSORS
    assert tuple(SUMO_OUTPUTS) == cli.SUMO_OUTPUTS


def test_the_network_cache_key_reads_the_packaged_netconvert_version():
    from acc_sumo.traffic import road

    binary = road.netconvert_binary()
    asked = subprocess.run([binary, "--version"], capture_output=True, text=True, check=True)
    assert road._tool_version(binary) == tuple(asked.stdout.splitlines()[:1])
    assert road._packaged_version("/usr/local/bin/netconvert") is None  # another netconvert
