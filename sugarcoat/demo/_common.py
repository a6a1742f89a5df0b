"""Helpers shared by the demo components."""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

from sugarcoat.errors import ComponentError

__all__ = ["StepClock", "require_topic"]


def require_topic(component: str, topics: Sequence[Any] | None, kind: str, what: str) -> Any:
    """The first topic of ``topics``, or ComponentError saying the component needs one."""
    if not topics:
        raise ComponentError(
            f"{component} needs at least one {kind} ({what})",
            path=f"{kind}s",
            expected=f"a {what} topic",
            got=[],
        )
    return topics[0]


class StepClock:
    """Seconds between a simulator's steps: :meth:`restart` at activation, then
    :meth:`elapsed` at each step (0.0 the first time when it was never restarted)."""

    def __init__(self) -> None:
        self._last: float | None = None

    def restart(self) -> None:
        """Count from now."""
        self._last = time.monotonic()

    def elapsed(self) -> float:
        """Seconds since the last call (or :meth:`restart`); counts from now on."""
        now = time.monotonic()
        dt = 0.0 if self._last is None else now - self._last
        self._last = now
        return dt
