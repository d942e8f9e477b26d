"""One output-folder rule for run, compare, paper and batch; paths in written files relative.

The rule: a new or empty folder, or one the same command made, is written into; a non-empty
folder that acc-sumo did not make (or that another command made) is refused with one line and
exit code 2 unless ``--force`` (or ``--resume`` for a batch); no file acc-sumo did not write is
deleted or changed.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
from shipped_runs import SCENARIOS

from acc_sumo.cli import main
from acc_sumo.scenario import load_scenario
from acc_sumo.scenario.sumo_setup import outside_files_allowed
from acc_sumo.studies.compare import compare_main
from acc_sumo.studies.output import (
    MARKER_FILE,
    FolderRefused,
    check_output_folder,
    copy_scenario,
    mark_output_folder,
    marked_commands,
    portable_path,
)

VALID = """\
title = "t"
duration_s = 1.0
[ego]
speed_mps = 10.0
set_speed_mps = 12.0
[[vehicles]]
id = "lead"
lane = 0
gap_m = 30.0
speed_mps = 10.0
"""
SWEEP = """\
title = "two runs"
scenario = "s.toml"
controllers = ["lqr"]
sensors = "ideal"
[grid]
"vehicles[0].gap_m" = [30.0, 35.0]
"""
USER_FILES = {"notes.txt": "my notes\n", "summary.csv": "mine,not,acc-sumo's\n"}
"""A user's files in a folder acc-sumo did not make; they must survive every command."""


@pytest.fixture
def inputs(tmp_path: Path) -> Path:
    folder = tmp_path / "inputs"
    folder.mkdir()
    (folder / "s.toml").write_text(VALID)
    (folder / "sweep.toml").write_text(SWEEP)
    return folder


def command(name: str, inputs: Path, out: Path, *extra: str) -> list[str]:
    """The argv of ``name`` writing into ``out`` (small, quick inputs)."""
    args = {
        "run": ["run", str(inputs / "s.toml"), "--sensors", "ideal"],
        "compare": ["compare", str(inputs / "s.toml"), "--controllers", "lqr"],
        "batch": ["batch", str(inputs / "sweep.toml"), "--workers", "1"],
    }[name]
    return [*args, "--out", str(out), "--quiet", *extra]


def user_folder(tmp_path: Path) -> Path:
    folder = tmp_path / "mine"
    folder.mkdir()
    for name, text in USER_FILES.items():
        (folder / name).write_text(text)
    return folder


def assert_user_files_intact(folder: Path, overwritten: tuple[str, ...] = ()) -> None:
    """Every user's file as it was, but those ``overwritten`` (the command's own names)."""
    for name, text in USER_FILES.items():
        if name not in overwritten:
            assert (folder / name).read_text() == text, f"{name} was changed or deleted"


@pytest.mark.parametrize("name", ["run", "compare", "batch", "paper"])
def test_a_users_folder_is_refused_with_one_line(name, inputs, tmp_path, capsys):
    folder = user_folder(tmp_path)
    argv = ["paper", "--out", str(folder), "--quiet"] if name == "paper" else None
    code = main(argv or command(name, inputs, folder))
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1, err
    assert "acc-sumo did not write" in err and "--force" in err
    if name == "batch":
        assert "--resume" in err
    assert sorted(p.name for p in folder.iterdir()) == sorted(USER_FILES)  # nothing written
    assert_user_files_intact(folder)


@pytest.mark.parametrize("name", ["run", "compare", "batch"])
def test_force_writes_beside_a_users_files_and_keeps_them(name, inputs, tmp_path):
    """``--force`` overwrites the command's own file names (compare's ``summary.csv``), no
    other file."""
    folder = user_folder(tmp_path)
    assert main(command(name, inputs, folder, "--force")) == 0
    assert_user_files_intact(folder, ("summary.csv",) if name in ("compare", "batch") else ())
    assert not (folder / MARKER_FILE).exists()  # still the user's folder, not acc-sumo's


@pytest.mark.parametrize("name", ["run", "compare"])
def test_a_command_reruns_into_its_own_folder(name, inputs, tmp_path):
    out = tmp_path / "out"
    assert main(command(name, inputs, out)) == 0
    assert marked_commands(out) == {name}
    assert main(command(name, inputs, out)) == 0  # its own folder: no --force needed


def test_a_batch_reruns_into_its_own_folder_with_resume(inputs, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(command("batch", inputs, out)) == 0
    assert marked_commands(out) == {"batch"}
    capsys.readouterr()
    assert main(command("batch", inputs, out)) == 2  # its rows are there: resume or not?
    assert "--resume" in capsys.readouterr().err
    assert main(command("batch", inputs, out, "--resume")) == 0


def test_another_commands_folder_is_refused(inputs, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(command("run", inputs, out)) == 0
    capsys.readouterr()
    assert main(command("compare", inputs, out)) == 2
    assert "output folder of acc-sumo run" in capsys.readouterr().err
    assert main(command("compare", inputs, out, "--force")) == 0
    assert marked_commands(out) == {"compare", "run"}


def test_paper_into_its_own_folder_passes_the_folder_check(tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    mark_output_folder(out, "paper")
    (out / "REPORT.md").write_text("an earlier report\n")
    code = main(["paper", "--out", str(out), "--scenarios", str(tmp_path), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2 and "--scenarios" in err and "acc-sumo did not write" not in err


def test_the_committed_paper_folder_is_the_paper_commands():
    assert marked_commands(Path(__file__).resolve().parents[2] / "results" / "paper") == {"paper"}


def test_the_rule_in_its_own_words(tmp_path):
    check_output_folder(tmp_path / "new", "run")  # a new folder
    empty = tmp_path / "empty"
    empty.mkdir()
    check_output_folder(empty, "run")
    mark_output_folder(empty, "run")
    (empty / "trace.parquet").write_text("")
    check_output_folder(empty, "run")  # its own
    with pytest.raises(FolderRefused, match="output folder of acc-sumo run"):
        check_output_folder(empty, "paper")
    check_output_folder(empty, "paper", force=True)
    (tmp_path / "user" / "x").mkdir(parents=True)
    with pytest.raises(FolderRefused, match=r"did not write \(x\)"):
        check_output_folder(tmp_path / "user", "run")
    mark_output_folder(tmp_path / "user", "run")  # with --force into a user's folder
    assert not (tmp_path / "user" / MARKER_FILE).exists()


def test_written_paths_are_relative(inputs, tmp_path, monkeypatch):
    monkeypatch.chdir(inputs)
    assert main(["run", "s.toml", "--out", str(tmp_path / "r"), "--quiet"]) == 0
    assert json.loads((tmp_path / "r" / "metrics.json").read_text())["scenario_file"] == "s.toml"
    out = tmp_path / "c"
    assert compare_main([inputs / "s.toml"], ["lqr", "bogus"], out, "ideal") == 1  # absolute
    metrics = json.loads((out / "s" / "lqr" / "metrics.json").read_text())
    assert metrics["scenario_file"] == "s.toml"  # inside the current folder: relative to it
    assert "`bogus/error.txt`" in (out / "s" / "comparison.md").read_text()
    for path in [*out.rglob("*"), *(tmp_path / "r").rglob("*")]:
        if path.suffix in (".json", ".md", ".csv", ".toml"):
            assert str(tmp_path) not in path.read_text(), path


def test_portable_path():
    here = Path.cwd()
    assert portable_path(here / "a" / "b.toml") == "a/b.toml"
    assert portable_path("/x/y/s.toml", "/x") == "y/s.toml"
    assert portable_path("/x/y/s.toml", "/z/out") == "../../x/y/s.toml"
    assert portable_path("/x/y/s.toml", "/q", "/x/out") == "../y/s.toml"
    assert not os.path.isabs(portable_path("/somewhere/else.toml", "/x"))


def test_a_copied_byo_scenario_still_finds_its_sumo_files(tmp_path):
    """``run``/``compare`` copy the scenario into the results folder; a ``[sumo]`` table's
    paths (relative to the scenario file) are rewritten so the copy loads the same set-up."""
    source = SCENARIOS / "byo" / "highway_ramp.toml"
    copy = tmp_path / "deep" / "out" / "scenario.toml"
    copy.parent.mkdir(parents=True)
    copy_scenario(source, copy)
    with outside_files_allowed():  # the copy's SUMO files stay beside the original
        original, copied = load_scenario(source), load_scenario(copy)
    assert copied.sumo.config is not None  # loading it checked that the files exist
    moved = (copy.parent / copied.sumo.config).resolve()
    assert moved == (source.parent / original.sumo.config).resolve()
    assert copied.ego == original.ego
    assert copy.read_text().count("\n") == source.read_text().count("\n")  # comments kept


def test_a_scenario_without_sumo_files_is_copied_as_it_is(tmp_path):
    source = SCENARIOS / "cut_in" / "paper_fig7.toml"
    copy_scenario(source, tmp_path / "scenario.toml")
    assert (tmp_path / "scenario.toml").read_text() == source.read_text()


RAM = VALID.replace("gap_m = 30.0\nspeed_mps = 10.0", "gap_m = 3.0\nspeed_mps = 0.0")
"""A run into a parked car: SUMO warns of the collision, so ``sumo.log`` is written."""


def test_compare_force_keeps_a_users_file_of_an_output_name(inputs, tmp_path):
    """A user's ``error.txt`` in a run folder survives ``compare --force``, whose run wrote
    none (it completed)."""
    folder = user_folder(tmp_path)
    (folder / "s" / "lqr").mkdir(parents=True)
    (folder / "s" / "lqr" / "error.txt").write_text("my error notes\n")
    assert main(command("compare", inputs, folder, "--force")) == 0
    assert (folder / "s" / "lqr" / "error.txt").read_text() == "my error notes\n"
    assert (folder / "s" / "lqr" / "trace.parquet").exists()


def test_stale_outputs_of_an_earlier_run_are_removed(inputs, tmp_path):
    """A ``sumo.log`` and a ``sumo_fcd.xml`` of an earlier run into the same folder do not stay
    beside a run that writes neither; a user's file of such a name is kept."""
    (inputs / "ram.toml").write_text(RAM)
    out = tmp_path / "out"
    argv = ["run", str(inputs / "ram.toml"), "--sensors", "ideal", "--out", str(out), "--quiet"]
    assert main([*argv, "--sumo-output", "fcd"]) == 0
    assert (out / "sumo.log").exists() and (out / "sumo_fcd.xml").exists()
    assert main(command("run", inputs, out)) == 0  # no warnings, no SUMO outputs
    assert not (out / "sumo.log").exists() and not (out / "sumo_fcd.xml").exists()
    assert (out / "trace.parquet").exists() and (out / "metrics.json").exists()
    mine = user_folder(tmp_path)
    (mine / "sumo.log").write_text("my log\n")
    assert main(command("run", inputs, mine, "--force")) == 0
    assert main(command("run", inputs, mine, "--force")) == 0
    assert (mine / "sumo.log").read_text() == "my log\n"
    assert_user_files_intact(mine)


def test_a_later_compare_removes_the_error_of_its_earlier_failed_run(inputs, tmp_path, monkeypatch):
    import acc_sumo.studies.compare as comparing

    def broken(*args, **kwargs):
        raise RuntimeError("SUMO went away")

    out = tmp_path / "out"
    with monkeypatch.context() as patch:
        patch.setattr(comparing, "run_scenario", broken)
        assert main(command("compare", inputs, out)) == 1
    run = out / "s" / "lqr"
    assert "SUMO went away" in (run / "error.txt").read_text()
    assert main(command("compare", inputs, out)) == 0
    assert not (run / "error.txt").exists() and (run / "metrics.json").exists()


def test_only_plain_names_of_the_manifest_are_removed(tmp_path):
    from acc_sumo.studies.output import MANIFEST_FILE, remove_stale_outputs

    folder = tmp_path / "out"
    (folder / "sub").mkdir(parents=True)
    outside = tmp_path / "outside.txt"
    outside.write_text("keep\n")
    (folder / "trace.parquet").write_text("old\n")
    (folder / MANIFEST_FILE).write_text("trace.parquet\n../outside.txt\nsub\n/etc/hosts\n")
    remove_stale_outputs(folder)
    assert outside.read_text() == "keep\n" and (folder / "sub").is_dir()
    assert not (folder / "trace.parquet").exists() and not (folder / MANIFEST_FILE).exists()
