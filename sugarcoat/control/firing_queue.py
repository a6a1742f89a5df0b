"""Firings handed from the trace (an event's worker, the hot path) to a publishing thread.

:meth:`FiringQueue.put` is what a trace listener does per firing: a deque append, and a
wake-up of the publishing thread only when the queue was empty — a burst of firings
wakes it once, not once per firing. :meth:`FiringQueue.wait` is the publishing thread's
side: it returns at once for the first firing after a quiet spell, and otherwise lets at
least :data:`BATCH_GAP` pass since the previous batch, so that at a high firing rate
(P1: 100 Hz) the thread wakes ~20 times a second and publishes the firings in batches
instead of competing with every next message for the two cores and the GIL.
"""

from __future__ import annotations

import collections
import threading
import time
from typing import Any

__all__ = ["FiringQueue", "BATCH_GAP"]

#: seconds at least between two batches of firings (the latency a client sees at most
#: added to a firing during a burst; the first one after a quiet spell goes out at once)
BATCH_GAP = 0.05


class FiringQueue:
    """A bounded queue of firings with one wake-up per batch.

    Args:
        maxlen: firings kept at most (a burst beyond is dropped, the listener never
            blocks).
        gap: :data:`BATCH_GAP` by default.
    """

    def __init__(self, maxlen: int, gap: float = BATCH_GAP) -> None:
        self._items: collections.deque[Any] = collections.deque()
        self._max = maxlen
        self._gap = gap
        self._wake = threading.Event()
        self._last = 0.0  # monotonic time the last batch was taken

    def put(self, item: Any) -> None:
        """Queue ``item`` (any thread; hot path: no lock, no wake-up when one is due)."""
        items = self._items
        if len(items) < self._max:
            items.append(item)
            if len(items) == 1:  # after the append: a consumer taking meanwhile takes it too
                self._wake.set()

    def wake(self) -> None:
        """Wake the consumer now (a state change, a command, the stop)."""
        self._wake.set()

    def wait(self, timeout: float, stop: threading.Event | None = None) -> None:
        """Block until items wait or :meth:`wake` (at most ``timeout`` s); when items wait
        and the previous batch was taken less than the gap ago, wait for the rest of the
        gap (returns early on ``stop``)."""
        self._wake.wait(timeout)
        self._wake.clear()
        if self._items and (stop is None or not stop.is_set()):
            left = self._last + self._gap - time.monotonic()
            if left > 0:
                if stop is not None:
                    stop.wait(left)
                else:
                    time.sleep(left)

    def take(self) -> list[Any]:
        """Every queued item, oldest first (the consumer's thread)."""
        items = self._items
        out = []
        while items:
            out.append(items.popleft())
        if out:
            self._last = time.monotonic()
        return out

    def __len__(self) -> int:
        return len(self._items)
