"""Output folders of the studies: one rule for every command, and paths written portably.

The rule (``acc-sumo run``, ``compare``, ``paper``, ``batch``): a command writes into a folder
that is new or empty, or that it made itself before; a folder holding anything else is refused
unless the user says ``--force`` (or ``--resume`` for a batch). Every folder acc-sumo makes is
marked by :data:`MARKER_FILE`, a text file naming the commands that wrote there, one per line
(``acc-sumo compare``), so re-running a command into its own folder is allowed. No command
deletes a file it did not write: every folder acc-sumo writes outputs into holds a manifest
(:data:`MANIFEST_FILE`) naming the files it wrote there, and only those are ever removed, as
the stale outputs of an earlier run (:func:`remove_stale_outputs`).

Paths inside the files a study writes (``metrics.json``'s ``scenario_file``, the Markdown
tables) are relative (:func:`portable_path`), so a results folder reads the same on every
machine.
"""

from __future__ import annotations

import os
import re
import tomllib
from collections.abc import Iterable
from pathlib import Path

from acc_sumo.files import partial_path, write_output

MARKER_FILE = ".acc-sumo"
"""Marker of a folder acc-sumo made: one line ``acc-sumo <command>`` per command that wrote
there."""
LOCK_FILE = ".acc-sumo.lock"
"""Lock file of a running batch in its output folder
(:func:`acc_sumo.studies.batch.storage.batch_lock`)."""
MANIFEST_FILE = ".acc-sumo-files"
"""Manifest of a folder acc-sumo wrote outputs into: the name of each file it wrote there, one
per line, recorded before the file is written (docs/decisions.md, "Only files acc-sumo wrote
are removed, and its stale ones are")."""
IGNORED_FILES: frozenset[str] = frozenset({MARKER_FILE, LOCK_FILE, MANIFEST_FILE, ".write-test"})
"""Names that do not make a folder "non-empty" (the marker, the batch lock, the manifest, the
CLI's write probe)."""


class FolderRefused(Exception):
    """The output folder holds files this command did not write; the message (``it holds
    ...``, to follow the folder's name) says why."""


def marked_commands(folder: Path) -> set[str]:
    """The commands that :data:`MARKER_FILE` in ``folder`` names (empty: not acc-sumo's)."""
    try:
        text = (folder / MARKER_FILE).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return set()
    return {line.split()[1] for line in text.splitlines() if line.startswith("acc-sumo ")}


def _foreign_entries(folder: Path) -> list[str]:
    """Names in ``folder`` other than :data:`IGNORED_FILES`, sorted (none: empty or new)."""
    if not folder.is_dir():
        return []
    return sorted(entry.name for entry in folder.iterdir() if entry.name not in IGNORED_FILES)


def check_output_folder(folder: Path, command: str, force: bool = False) -> None:
    """Raise :class:`FolderRefused` unless ``command`` may write into ``folder``.

    Allowed: a new or empty folder, a folder whose marker names ``command``, or anything with
    ``force``. Refused: a non-empty folder without a marker (not acc-sumo's), or one that
    another command made.
    """
    if force:
        return
    entries = _foreign_entries(folder)
    if not entries:
        return
    commands = marked_commands(folder)
    if command in commands:
        return
    if commands:
        owners = " and ".join(f"acc-sumo {name}" for name in sorted(commands))
        raise FolderRefused(f"it is the output folder of {owners}")
    shown = ", ".join(entries[:3]) + (f" and {len(entries) - 3} more" if len(entries) > 3 else "")
    raise FolderRefused(f"it holds files acc-sumo did not write ({shown})")


def mark_output_folder(folder: Path, command: str) -> None:
    """Name ``command`` in ``folder``'s marker, when the folder is acc-sumo's: a marker exists
    already, or nothing but ignored names is in it (a new folder). A user's folder written
    into with ``--force`` stays unmarked."""
    commands = marked_commands(folder)
    if command in commands:
        return
    if not commands and _foreign_entries(folder):
        return
    lines = [f"acc-sumo {name}" for name in sorted(commands | {command})]
    (folder / MARKER_FILE).write_text("\n".join(lines) + "\n", encoding="utf-8")


def recorded_outputs(folder: Path) -> set[str]:
    """The files :data:`MANIFEST_FILE` in ``folder`` says acc-sumo wrote there: plain names
    only, so that no manifest, however edited, reaches outside ``folder``."""
    try:
        text = (folder / MANIFEST_FILE).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return set()
    return {name for name in text.splitlines() if _plain_name(name)}


def _plain_name(name: str) -> bool:
    plain = name not in ("", ".", "..") and "/" not in name and "\\" not in name
    return plain and name not in IGNORED_FILES


def record_outputs(folder: Path, names: Iterable[str]) -> None:
    """Add ``names`` to ``folder``'s manifest, before they are written (a run cut short still
    has them listed, so the next run removes them)."""
    recorded, names = recorded_outputs(folder), set(names)
    if names <= recorded:
        return
    text = "".join(f"{name}\n" for name in sorted(recorded | names))
    folder.mkdir(parents=True, exist_ok=True)
    write_output(folder / MANIFEST_FILE, lambda path: path.write_text(text, encoding="utf-8"))


def remove_stale_outputs(folder: Path) -> None:
    """Remove the files an earlier run of acc-sumo wrote into ``folder`` (those its manifest
    names, and their partial files) and the manifest: a new run's outputs never sit beside an
    older run's. A file acc-sumo did not write there is never touched, nor is a folder."""
    for name in recorded_outputs(folder):
        for path in (folder / name, partial_path(folder / name)):
            if path.is_symlink() or path.is_file():
                path.unlink(missing_ok=True)
    (folder / MANIFEST_FILE).unlink(missing_ok=True)


def portable_path(path: str | os.PathLike[str], *bases: str | os.PathLike[str]) -> str:
    """``path`` as it is written into a result file: relative, with ``/`` separators.

    Relative to the first of ``bases`` (default: the current folder, the project folder where
    the README runs the commands) that contains it; else relative to the last base (``..``
    steps); a path on another drive stays absolute.
    """
    target = Path(os.path.abspath(path))
    roots = [Path(os.path.abspath(base)) for base in bases] or [Path.cwd()]
    for root in roots:
        if target.is_relative_to(root):
            return target.relative_to(root).as_posix()
    try:
        return Path(os.path.relpath(target, roots[-1])).as_posix()
    except ValueError:  # another drive (Windows)
        return target.as_posix()


_SUMO_PATH_KEY = re.compile(r"^(\s*(?:config|net|routes)\s*=\s*)(.*)$")
_QUOTED = re.compile(r'"([^"\\]*)"')


def copy_scenario(source: str | os.PathLike[str], copy: Path) -> None:
    """Copy a scenario file into a results folder so that the copy still runs: the paths of a
    ``[sumo]`` table (relative to the scenario file) are rewritten relative to the copy.

    The rest of the file is copied as it is (comments included); a table that cannot be
    rewritten line by line (a path split over lines, escapes in it) is copied unchanged."""
    source, copy = Path(source), Path(copy)
    if copy.exists() and copy.samefile(source):
        return
    text = source.read_text()
    lines, in_sumo = [], False
    for line in text.splitlines(keepends=True):
        stripped = line.strip()
        if stripped.startswith("["):
            in_sumo = stripped.split("#")[0].strip() == "[sumo]"
        match = _SUMO_PATH_KEY.match(line) if in_sumo else None
        if match is not None:
            value = _QUOTED.sub(
                lambda m: '"' + _moved(m.group(1), source.parent, copy.parent) + '"',
                match.group(2),
            )
            line = match.group(1) + value + ("\n" if line.endswith("\n") else "")
        lines.append(line)
    rewritten = "".join(lines)
    kept = rewritten if _same_setup(text, rewritten, source, copy) else text
    write_output(copy, lambda path: path.write_text(kept))


def _moved(path: str, old_base: Path, new_base: Path) -> str:
    """``path`` (relative to ``old_base``, or absolute) relative to ``new_base``."""
    target = Path(path) if Path(path).is_absolute() else old_base / path
    return portable_path(target, new_base)


def _same_setup(text: str, rewritten: str, source: Path, copy: Path) -> bool:
    """Both texts name the same SUMO files, each read relative to its own file."""

    def files(document: str, base: Path) -> list[Path]:
        sumo = tomllib.loads(document).get("sumo", {})
        names = [sumo.get("config"), sumo.get("net"), *sumo.get("routes", [])]
        return [Path(os.path.abspath(base / n)) for n in names if isinstance(n, str)]

    try:
        return files(text, source.parent) == files(rewritten, copy.parent)
    except (tomllib.TOMLDecodeError, TypeError, AttributeError):
        return False
