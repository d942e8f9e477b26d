"""``acc-sumo bench``: its counts are checked as they are parsed."""

from __future__ import annotations

import pytest

from acc_sumo.cli import main


@pytest.mark.parametrize("states", ["0", "-3", "many"])
def test_bench_refuses_a_state_count_below_one(states, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["bench", "--states", states])
    assert exit_info.value.code == 2
    assert "--states" in capsys.readouterr().err
