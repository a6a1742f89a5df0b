"""Helpers shared by the demo components."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from sugarcoat.errors import ComponentError

__all__ = ["require_topic"]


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
