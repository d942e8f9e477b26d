"""docs/decisions.md holds one entry per open choice, and every pointer to it names an entry.

A pointer is either the file name followed by quoted entry titles (as docstrings and comments
write it) or a link to an entry's anchor. Every entry has the four parts of the format: the
choice, why, the evidence measured and the alternatives tried (a part that is genuinely empty
says so in one line).
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DECISIONS = ROOT / "docs" / "decisions.md"
SEARCHED = ("acc_sumo", "tests", "README.md", "docs", "scenarios")
"""Where pointers to the decisions are looked for."""
TEXT_SUFFIXES = {".py", ".md", ".toml", ".txt", ".cfg"}
SKIPPED_PARTS = {".venv", "__pycache__", ".git"}
PARTS = ("Choice", "Why", "Evidence", "Alternatives")
"""The bold lead words every entry carries, in this order."""

_FILE = r"decisions\.md"  # split from the quotes below so this file holds no pointer itself
_QUOTED = r'"[^"]+"'
TITLE_POINTER = re.compile(
    _FILE + r",\s*(" + _QUOTED + r"(?:(?:,\s*|,?\s+and\s+)" + _QUOTED + ")*)"
)
"""The file name, a comma, then one or more quoted titles (``"A", "B" and "C"``)."""
ANCHOR_POINTER = re.compile(_FILE + r"#([\w-]+)")
LOCAL_ANCHOR = re.compile(r"\]\(#([\w-]+)\)")
"""A link inside docs/decisions.md to one of its own entries."""


def anchor(title: str) -> str:
    """The anchor GitHub gives a heading: lower case, punctuation dropped, spaces to hyphens."""
    return re.sub(r"[^\w\- ]", "", title.strip().lower()).replace(" ", "-")


def entries(text: str) -> dict[str, str]:
    """Title -> body of each ``## `` entry of ``text`` (a ``# `` line ends a group's last one)."""
    found: dict[str, str] = {}
    title: str | None = None
    body: list[str] = []
    for line in [*text.splitlines(), "# end"]:
        if line.startswith("#") and title is not None:
            found[title] = "\n".join(body)
            title = None
        if line.startswith("## "):
            title, body = line[3:].strip(), []
        elif title is not None:
            body.append(line)
    return found


def unwrapped(text: str) -> str:
    """``text`` with its lines joined, indentation and comment markers dropped, so that a title
    wrapped across two lines of a docstring or a ``#`` comment reads as one."""
    return " ".join(line.strip().lstrip("#").strip() for line in text.splitlines())


def pointers(text: str) -> list[tuple[str, str]]:
    """``("title", t)`` and ``("anchor", a)`` for each pointer to the decisions in ``text``."""
    flat = unwrapped(text)
    found = [
        ("title", title)
        for match in TITLE_POINTER.finditer(flat)
        for title in re.findall(r'"([^"]+)"', match.group(1))
    ]
    return found + [("anchor", a) for a in ANCHOR_POINTER.findall(text)]


def _text_files() -> list[Path]:
    paths: list[Path] = []
    for top in SEARCHED:
        base = ROOT / top
        for path in [base] if base.is_file() else sorted(base.rglob("*")):
            rel_parts = set(path.relative_to(ROOT).parts)
            if path.is_file() and path.suffix in TEXT_SUFFIXES and not SKIPPED_PARTS & rel_parts:
                paths.append(path)
    return paths


ENTRIES = entries(DECISIONS.read_text())


def test_the_entries_have_distinct_titles_and_anchors():
    text = DECISIONS.read_text()
    titles = [line[3:].strip() for line in text.splitlines() if line.startswith("## ")]
    assert len(titles) == len(set(titles)) == len(ENTRIES)
    anchors = [anchor(title) for title in titles]
    assert len(anchors) == len(set(anchors)), "two entries would share a link anchor"


@pytest.mark.parametrize("title", sorted(ENTRIES))
def test_every_entry_has_the_four_parts(title):
    body = ENTRIES[title]
    leads = [part for part in PARTS if f"**{part}.**" in body]
    assert leads == list(PARTS), f"{title!r} lacks {sorted(set(PARTS) - set(leads))}"
    positions = [body.index(f"**{part}.**") for part in PARTS]
    assert positions == sorted(positions), f"{title!r}: parts out of order"


def test_every_pointer_names_an_existing_entry():
    anchors = {anchor(title) for title in ENTRIES}
    broken = []
    for path in _text_files():
        for kind, name in pointers(path.read_text(errors="replace")):
            ok = name in ENTRIES if kind == "title" else name in anchors
            if not ok:
                broken.append(f"{path.relative_to(ROOT)}: {kind} {name!r}")
    assert not broken, "pointers to no entry of docs/decisions.md:\n" + "\n".join(broken)


def test_links_between_entries_resolve():
    anchors = {anchor(title) for title in ENTRIES}
    missing = sorted(set(LOCAL_ANCHOR.findall(DECISIONS.read_text())) - anchors)
    assert not missing, f"links inside docs/decisions.md to no entry: {missing}"


def test_the_pointer_reader_finds_wrapped_and_listed_titles():
    """A check that cannot fail is no check."""
    name = "docs/decisions" + ".md"
    text = f'see {name}, "First\n    title", "Second" and "Third")\n# ({name}, "Fourth\n#   one")'
    found = [t for _, t in pointers(text)]
    assert found == ["First title", "Second", "Third", "Fourth one"]
    assert pointers(f"[entry]({name}#osqp-settings)") == [("anchor", "osqp-settings")]
    assert anchor("Input-family fit of r (*-fit presets), not the default") == (
        "input-family-fit-of-r--fit-presets-not-the-default"
    )
