"""The repository speaks only of the paper and of itself: no text cites a document a reader of
the repository cannot open (a project brief, a style memo, a tracker's numbered threads).
Cite the paper (Eq., Sec., Table, Fig.), a public source, or the project's docs instead
(``docs/decisions.md``, ``docs/performance.md``, README).

The patterns are built from pieces so that this file does not match itself.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SEARCHED = ("acc_sumo", "tests", "README.md", "docs", "scenarios", "results")
"""What is searched: the package, the tests, the documentation, the scenarios, the results."""
TEXT_SUFFIXES = {".py", ".md", ".toml", ".txt", ".json", ".csv", ".cfg", ".xml"}
SKIPPED_PARTS = {".venv", "__pycache__", ".git"}

_BRIEF, _MEMO = "SP" + "EC", "STY" + "LE"
_THREAD = "[Ii]ss" + "ues?"
MISSING_DOCUMENTS = (
    re.compile(rf"\b(?:{_BRIEF}|{_MEMO})\b"),  # also their .md file names
    re.compile(rf"\b(?:{_BRIEF}|{_MEMO})\.md\b", re.IGNORECASE),
    re.compile(rf"\b{_THREAD} #?\d+"),
)
"""References to documents that are not in the repository: the two memos by name (whole
words, upper case; their file names in any case) and numbered tracker threads."""


def missing_documents(text: str) -> list[str]:
    """``line N: <the line>`` for each line of ``text`` that cites a document not in the
    repository."""
    return [
        f"line {number}: {line.strip()[:120]}"
        for number, line in enumerate(text.splitlines(), start=1)
        if any(pattern.search(line) for pattern in MISSING_DOCUMENTS)
    ]


def _text_files(top: Path) -> list[Path]:
    """The text files at or under ``top`` (binaries, virtual environments and caches left out)."""
    paths = [top] if top.is_file() else sorted(top.rglob("*"))
    return [
        path
        for path in paths
        if path.is_file()
        and path.suffix in TEXT_SUFFIXES
        and not SKIPPED_PARTS & set(path.relative_to(ROOT).parts)
        and b"\0" not in path.read_bytes()[:8192]
    ]


@pytest.mark.parametrize("top", SEARCHED)
def test_no_text_cites_a_document_missing_from_the_repository(top):
    found = [
        f"{path.relative_to(ROOT)} {where}"
        for path in _text_files(ROOT / top)
        for where in missing_documents(path.read_text(errors="replace"))
    ]
    assert not found, f"{len(found)} references to missing documents:\n" + "\n".join(found)


def test_the_patterns_find_what_they_are_for():
    """A check that cannot fail is no check; and ordinary words pass."""
    cited = [
        f"see {_BRIEF} section 12",
        f"{_MEMO} point 14",
        f"in {_BRIEF.lower()}.md",
        "the anti-windup of " + "iss" + "ue 14",
        "Iss" + "ue 9",
        "iss" + "ue #3",
        "iss" + "ues 9",
    ]
    for text in cited:
        assert missing_documents(text), text
    for text in ("the spec of the road", "figures/style.py", "an issue with the QP", "Eq. 22"):
        assert not missing_documents(text), text
