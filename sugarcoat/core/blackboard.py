"""The event blackboard: the latest message of every watched topic.

A blackboard is a plain ``dict[topic_name, EventBlackboardEntry]``. Each entry carries
the message, a process-unique id (so an event can tell it already fired on that message)
and the monotonic time it arrived (so stale data counts as absent). Pure: no rclpy.
"""

from __future__ import annotations

import itertools
import time
from typing import Any

__all__ = ["Blackboard", "EventBlackboardEntry", "next_entry_id"]

_ids = itertools.count(1)


def next_entry_id() -> int:
    """A new process-unique message id (``itertools.count`` is atomic under the GIL)."""
    return next(_ids)


class EventBlackboardEntry:
    """One received message on the blackboard.

    Args:
        msg: the ROS message.
        id: a unique id; a new one is drawn when omitted.
        timestamp: monotonic arrival time in seconds; now when omitted.
    """

    __slots__ = ("msg", "id", "timestamp")

    def __init__(self, msg: Any, id: int | None = None, timestamp: float | None = None) -> None:
        self.msg = msg
        self.id = next(_ids) if id is None else id
        self.timestamp = time.monotonic() if timestamp is None else timestamp

    def age(self, now: float | None = None) -> float:
        """Seconds since the message arrived."""
        return (time.monotonic() if now is None else now) - self.timestamp

    def is_stale(self, data_timeout: float, now: float | None = None) -> bool:
        """True when older than ``data_timeout`` (a timeout ≤ 0 never goes stale)."""
        return data_timeout > 0 and self.age(now) > data_timeout

    def __repr__(self) -> str:
        return (
            f"EventBlackboardEntry(id={self.id}, timestamp={self.timestamp:.6f}, "
            f"msg={self.msg!r})"
        )


Blackboard = dict[str, EventBlackboardEntry]
"""Type of a blackboard: topic name → latest entry."""
