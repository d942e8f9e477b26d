"""How the CLI reports a bad input (one line on stderr, exit code 2) and an output it cannot
write (one line, exit code 74)."""

from __future__ import annotations

from acc_sumo.files import EXIT_CANNOT_WRITE

__all__ = ["EXIT_BAD_INPUT", "EXIT_CANNOT_WRITE", "EXIT_CODES", "UserInputError"]

EXIT_BAD_INPUT = 2
"""Exit code for every user input problem (malformed scenario, unwritable output folder, a usage
error, ...)."""
EXIT_CODES = (
    "Exit codes: 0 done; 1 a run failed or a checked case fails; 2 bad input (one line naming "
    "the file or option and the key); 74 an output file could not be written (full disk, "
    "unwritable file; one line naming it, the partial file removed, what was saved kept); 130 a "
    "batch stopped by Ctrl-C."
)
"""The ``--help`` epilog of every command."""


class UserInputError(Exception):
    """A problem with what the user gave us; reported as one line, exit code 2."""
