"""Diagnostics: what the validator found, where, and how to render it.

A :class:`Diagnostic` is one finding (an error or a warning) with the file, line and
column of the offending value, its path inside the file and a hint. Rendered as text::

    robot.yaml:41:17: error: unknown component 'planer' @ events.replan.do[0]
      hint: did you mean 'planner'?

or as JSON (a list of objects, one per diagnostic).
"""

from __future__ import annotations

import difflib
import json
from collections.abc import Iterable
from typing import Any

import attrs

from sugarcoat.protocol.field_path import format_path

__all__ = [
    "Diagnostic",
    "ERROR",
    "WARNING",
    "format_path",
    "did_you_mean",
    "render_text",
    "render_json",
    "has_errors",
]

ERROR = "error"
WARNING = "warning"

PathT = tuple[str | int, ...]


def did_you_mean(word: str, candidates: Iterable[str]) -> str | None:
    """A ``did you mean 'x'?`` hint for a misspelt name, or ``None``.

    Args:
        word: what the user wrote.
        candidates: the names in scope.

    Returns:
        The hint text, or ``None`` when nothing is close.
    """
    pool = sorted({str(c) for c in candidates})
    close = difflib.get_close_matches(str(word), pool, n=1, cutoff=0.6)
    if not close:
        lowered = {c.lower(): c for c in pool}
        if str(word).lower() in lowered:
            close = [lowered[str(word).lower()]]
    return f"did you mean '{close[0]}'?" if close else None


@attrs.define(frozen=True, kw_only=True)
class Diagnostic:
    """One finding of the validator.

    Attributes:
        severity: ``"error"`` or ``"warning"``.
        message: what is wrong, in one line.
        path: the key path of the value inside the file (``events.x.do[0]``).
        line: 1-based line of the value (0 when unknown).
        col: 1-based column of the value (0 when unknown).
        hint: how to fix it, where one helps.
        file: the file the value is in.
        stage: the validation stage that found it (``parse``, ``schema``, ``references``...).
    """

    severity: str = ERROR
    message: str
    path: str = ""
    line: int = 0
    col: int = 0
    hint: str | None = None
    file: str = ""
    stage: str = ""

    @property
    def is_error(self) -> bool:
        """True for errors, False for warnings."""
        return self.severity == ERROR

    def sort_key(self) -> tuple[Any, ...]:
        """Key ordering diagnostics by file, position, then message."""
        return (self.file, self.line, self.col, self.path, self.message)

    def to_text(self) -> str:
        """The ``FILE:LINE:COL: severity: MESSAGE @ PATH`` line, and a hint line."""
        where = f"{self.file}:{self.line}:{self.col}"
        text = f"{where}: {self.severity}: {self.message}"
        if self.path:
            text += f" @ {self.path}"
        if self.hint:
            text += f"\n  hint: {self.hint}"
        return text

    def to_dict(self) -> dict[str, Any]:
        """A JSON-friendly dict of every attribute."""
        return attrs.asdict(self)


def has_errors(diagnostics: Iterable[Diagnostic], strict: bool = False) -> bool:
    """Whether the diagnostics make the file invalid.

    Args:
        diagnostics: the findings.
        strict: warnings count as errors too.
    """
    return any(d.is_error or strict for d in diagnostics)


def render_text(diagnostics: Iterable[Diagnostic]) -> str:
    """Render diagnostics one per line (hints on the next line), in file order."""
    return "\n".join(d.to_text() for d in sorted(diagnostics, key=Diagnostic.sort_key))


def render_json(diagnostics: Iterable[Diagnostic]) -> str:
    """Render diagnostics as a JSON list of objects, in file order."""
    items = [d.to_dict() for d in sorted(diagnostics, key=Diagnostic.sort_key)]
    return json.dumps(items, indent=2)
