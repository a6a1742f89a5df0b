"""Internal events: the requests from the Monitor to the Launcher, their kinds, payloads
and queue.

Lifecycle requests (``start``, ``stop``, ``restart`` of a component) and ``shutdown`` cannot
be carried out by the Monitor alone in processes mode: the Launcher owns the processes.
The Monitor puts an :class:`InternalEvent` on an :class:`InternalEventQueue`; the Launcher
consumes it and dispatches each event to the :class:`OnInternalEvent` handlers registered
for its kind (it serves every kind of :data:`KINDS`). Pure Python, thread-safe, no rclpy.

Example:
    >>> q = InternalEventQueue()
    >>> seen = []
    >>> handlers = [OnInternalEvent("restart", seen.append)]
    >>> q.put(InternalEvent("restart", "driver", event_name="low_battery"))
    >>> q.close()
    >>> q.run(handlers)
    1
    >>> seen[0].component
    'driver'
"""

from __future__ import annotations

import collections
import logging
import threading
import time
from collections.abc import Callable, Iterable, Mapping
from typing import Any

from sugarcoat.errors import LaunchError

__all__ = [
    "ANY_KIND",
    "KINDS",
    "InternalEvent",
    "InternalEventQueue",
    "OnInternalEvent",
    "PAYLOADS",
    "QueueClosed",
    "dispatch_internal_event",
]

_log = logging.getLogger("sugarcoat.internal_events")

PAYLOADS: dict[str, frozenset[str]] = {
    "start": frozenset(),
    "stop": frozenset(),
    "restart": frozenset({"wait_time"}),
    "shutdown": frozenset(),
}
"""Each kind and the payload keys it may carry (``restart``: ``wait_time`` in seconds,
bounded by whoever serves it with ``limits.MAX_WAIT_S``)."""

KINDS = frozenset(PAYLOADS)
"""The kinds there are: the Launcher has a handler for each (``shutdown``: the whole
system; the others concern one component)."""

ANY_KIND = "*"
"""An :class:`OnInternalEvent` for this kind receives every event."""


class QueueClosed(LaunchError):
    """The queue was closed and is empty."""


class InternalEvent:
    """One request to the Launcher.

    Args:
        kind: what to do, one of :data:`KINDS`.
        component: the component it concerns (``""`` for system-wide requests).
        payload: extra data, keys of :data:`PAYLOADS` (``{"wait_time": 2.0}``).
        event_name: the event whose action asked for it (for logs and traces).

    Raises:
        LaunchError: an unknown kind or payload key.
    """

    __slots__ = ("kind", "component", "payload", "event_name", "created")

    def __init__(
        self,
        kind: str,
        component: str = "",
        payload: Mapping[str, Any] | None = None,
        event_name: str | None = None,
    ) -> None:
        if not isinstance(kind, str) or kind not in KINDS:
            raise LaunchError("an internal event needs one of the kinds",
                              expected=sorted(KINDS), got=kind)
        extra = sorted(set(payload or {}) - PAYLOADS[kind])
        if extra:
            raise LaunchError(f"a {kind} internal event carries no {', '.join(extra)}",
                              path="payload", expected=sorted(PAYLOADS[kind]), got=extra)
        self.kind = kind
        self.component = component
        self.payload: dict[str, Any] = dict(payload or {})
        self.event_name = event_name
        self.created = time.monotonic()

    def __repr__(self) -> str:
        return (
            f"InternalEvent({self.kind!r}, {self.component!r}, payload={self.payload!r}, "
            f"event_name={self.event_name!r})"
        )

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, InternalEvent):
            return NotImplemented
        return (self.kind, self.component, self.payload, self.event_name) == (
            other.kind, other.component, other.payload, other.event_name)

    __hash__ = None  # type: ignore[assignment]


class OnInternalEvent:
    """A handler registered for one kind of internal event (or :data:`ANY_KIND`).

    Args:
        kind: the kind handled.
        handler: called with the :class:`InternalEvent`.
    """

    __slots__ = ("kind", "handler")

    def __init__(self, kind: str, handler: Callable[[InternalEvent], Any]) -> None:
        if not callable(handler):
            raise LaunchError("an internal event handler must be callable", got=handler)
        self.kind = kind
        self.handler = handler

    def matches(self, event: InternalEvent) -> bool:
        """True when this handler takes ``event``."""
        return self.kind == ANY_KIND or self.kind == event.kind

    def __call__(self, event: InternalEvent) -> Any:
        return self.handler(event)

    def __repr__(self) -> str:
        return f"OnInternalEvent({self.kind!r}, {self.handler!r})"


def dispatch_internal_event(event: InternalEvent, handlers: Iterable[OnInternalEvent]) -> int:
    """Call every matching handler; a failing handler is logged, never raised.

    Returns:
        How many handlers ran.
    """
    count = 0
    for h in handlers:
        if h.matches(event):
            count += 1
            try:
                h(event)
            except Exception:
                _log.exception("internal event handler %r failed on %r", h, event)
    if count == 0:
        _log.warning("no handler for internal event %r", event)
    return count


class InternalEventQueue:
    """A thread-safe FIFO of :class:`InternalEvent` with close semantics.

    ``put`` after :meth:`close` raises :class:`QueueClosed`; ``get`` drains what is left
    and then raises :class:`QueueClosed`.
    """

    def __init__(self) -> None:
        self._items: collections.deque[InternalEvent] = collections.deque()
        self._cond = threading.Condition()
        self._closed = False

    def put(self, event: InternalEvent) -> None:
        """Enqueue ``event`` and wake a waiting consumer."""
        if not isinstance(event, InternalEvent):
            raise LaunchError("only InternalEvent objects go on the queue", got=event)
        with self._cond:
            if self._closed:
                raise QueueClosed("the internal event queue is closed", got=event)
            self._items.append(event)
            self._cond.notify()

    def get(self, timeout: float | None = None) -> InternalEvent | None:
        """The next event; None on timeout.

        Raises:
            QueueClosed: the queue is closed and empty.
        """
        deadline = None if timeout is None else time.monotonic() + timeout
        with self._cond:
            while not self._items:
                if self._closed:
                    raise QueueClosed("the internal event queue is closed")
                remaining = None if deadline is None else deadline - time.monotonic()
                if remaining is not None and remaining <= 0:
                    return None
                self._cond.wait(remaining)
            return self._items.popleft()

    def get_nowait(self) -> InternalEvent | None:
        """The next event or None, without waiting (also after close)."""
        with self._cond:
            return self._items.popleft() if self._items else None

    def close(self) -> None:
        """Refuse new events and wake every waiting consumer."""
        with self._cond:
            self._closed = True
            self._cond.notify_all()

    @property
    def closed(self) -> bool:
        """True after :meth:`close`."""
        return self._closed

    def __len__(self) -> int:
        with self._cond:
            return len(self._items)

    def run(self, handlers: Iterable[OnInternalEvent], stop: threading.Event | None = None,
            poll: float = 0.5) -> int:
        """Consume events until the queue is closed (and drained) or ``stop`` is set.

        Blocks: run it in the Launcher's thread. ``poll`` only bounds how late ``stop``
        is noticed; events are handled as soon as they arrive.

        Returns:
            How many events were consumed.
        """
        handlers = list(handlers)
        n = 0
        while stop is None or not stop.is_set():
            try:
                event = self.get(timeout=poll if stop is not None else None)
            except QueueClosed:
                break
            if event is None:
                continue
            n += 1
            dispatch_internal_event(event, handlers)
        return n
