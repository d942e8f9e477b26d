"""How the CLI reports a bad input: one line on stderr and exit code 2."""

from __future__ import annotations

EXIT_BAD_INPUT = 2
"""Exit code for every user input problem (malformed scenario, unwritable output, ...)."""


class UserInputError(Exception):
    """A problem with what the user gave us; reported as one line, exit code 2."""
