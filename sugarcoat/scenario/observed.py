"""What a run observed, in one form for offline and live runs.

Both runners fill an :class:`Observed`: event firings (from trace records: time, values,
owner), actions that left the process (``component.method`` or service names, with
arguments when known), messages published by actions, and log lines. Times are seconds
since the scenario's start. Pure.
"""

from __future__ import annotations

from typing import Any

import attrs

__all__ = ["ActionCall", "Firing", "LogText", "Message", "Observed"]


@attrs.define(frozen=True)
class Firing:
    """An event fired at ``time`` with the condition's field values."""

    event: str
    time: float
    values: dict[str, Any]
    owner: str = ""


@attrs.define(frozen=True)
class ActionCall:
    """An action called at ``time`` (``args`` None when the run cannot know them)."""

    name: str
    time: float
    args: Any = None


@attrs.define(frozen=True)
class Message:
    """A message published by an action on topic ``topic`` (a ROS name)."""

    topic: str
    time: float
    msg: Any


@attrs.define(frozen=True)
class LogText:
    """A log line."""

    text: str
    time: float
    level: str = "info"


@attrs.define
class Observed:
    """Everything a run saw."""

    firings: list[Firing] = attrs.Factory(list)
    calls: list[ActionCall] = attrs.Factory(list)
    messages: list[Message] = attrs.Factory(list)
    logs: list[LogText] = attrs.Factory(list)
    errors: list[str] = attrs.Factory(list)

    def until(self, t: float) -> Observed:
        """What was seen up to time ``t`` (inclusive)."""
        eps = 1e-9
        return Observed([f for f in self.firings if f.time <= t + eps],
                        [c for c in self.calls if c.time <= t + eps],
                        [m for m in self.messages if m.time <= t + eps],
                        [g for g in self.logs if g.time <= t + eps], list(self.errors))
