"""Errors a user can act on, and the exit codes the command line gives them.

Every problem with the input raises :class:`CaseError` (or a subclass) with the file, the line
and the element it concerns; the command line prints the message alone, never a traceback.
"""
from __future__ import annotations

from dataclasses import dataclass

#: exit code for bad input (a case file, an option, a missing file)
EXIT_INPUT = 2
#: exit code for a run stopped because it went unstable (NaN, blow-up, particles lost)
EXIT_UNSTABLE = 3


class SphflexError(Exception):
    """Base class of the errors sphflex reports to a user without a traceback."""

    exit_code = EXIT_INPUT


@dataclass
class Where:
    """A place in an input file."""

    file: str | None = None
    line: int | None = None
    element: str | None = None

    def __str__(self) -> str:
        parts = []
        if self.file:
            parts.append(self.file if self.line is None else f"{self.file}:{self.line}")
        elif self.line is not None:
            parts.append(f"line {self.line}")
        if self.element:
            parts.append(f"<{self.element}>")
        return ": ".join(parts)


class CaseError(SphflexError):
    """An error in a case file: says where, what is wrong and, when it helps, what is accepted."""

    def __init__(self, message: str, where: Where | None = None, accepted=None):
        self.message = message
        self.where = where or Where()
        self.accepted = list(accepted) if accepted is not None else None
        super().__init__(str(self))

    def __str__(self) -> str:
        text = self.message
        if self.accepted:
            text += " (accepted: " + ", ".join(str(a) for a in self.accepted) + ")"
        loc = str(self.where)
        return f"{loc}: {text}" if loc else text


class OutputError(SphflexError):
    """An output file or folder that cannot be written: no permission, a read-only file system,
    a path under a regular file, a full disk or an exceeded quota. The message names the path."""

    exit_code = EXIT_INPUT


class RunUnstable(SphflexError):
    """A simulation stopped because its state became invalid."""

    exit_code = EXIT_UNSTABLE
