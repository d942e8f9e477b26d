"""Output files written whole or not at all: a full disk or a refused file leaves no truncated
file behind, and says which file it was (docs/decisions.md, "Outputs are written whole or not
at all")."""

from __future__ import annotations

import errno
import os
from collections.abc import Callable
from contextlib import suppress
from pathlib import Path

EXIT_CANNOT_WRITE = 74
"""Exit code when an output file cannot be written (a full disk, a file the system refuses):
``EX_IOERR`` of sysexits.h, for a single run and a batch alike."""

PARTIAL_PREFIX = ".partial-"
"""Name prefix of a file :func:`write_output` is still writing (the suffix stays, so a writer
that picks its format by the suffix still does)."""


FULL_FILE_SYSTEM = frozenset({errno.ENOSPC, errno.EDQUOT, errno.EFBIG, errno.EROFS})
"""``errno`` values of a write the file system refused however the file was opened: reported
like an :class:`OutputError` wherever they arise."""


class OutputError(OSError):
    """An output file that could not be written (a full disk, a file the system refuses):
    ``filename`` names it, ``strerror`` says why; its partial file is already removed."""


def partial_path(path: Path) -> Path:
    """Where :func:`write_output` writes ``path`` until it is complete."""
    return path.with_name(f"{PARTIAL_PREFIX}{path.name}")


def write_output(path: Path, writer: Callable[[Path], object]) -> Path:
    """Write ``path`` by ``writer(partial)``, then rename the complete file into place; on any
    failure the partial file is removed, and an ``OSError`` becomes :class:`OutputError`."""
    partial = partial_path(path)
    try:
        writer(partial)
        _flush_to_disk(partial)
        os.replace(partial, path)
    except BaseException as error:
        with suppress(OSError):
            partial.unlink(missing_ok=True)
        if not isinstance(error, OSError):
            raise
        reason = os.strerror(error.errno) if error.errno else str(error)
        raise OutputError(error.errno, reason, str(path)) from None
    return path


def _flush_to_disk(path: Path) -> None:
    """Make the file system commit ``path`` now: a full disk that some file systems report only
    when the data reach the disk is caught before the rename."""
    handle = os.open(path, os.O_RDONLY)
    try:
        os.fsync(handle)
    finally:
        os.close(handle)
