"""Giving freed memory back to the operating system.

After a burst of large messages (20 MB strings on a watched topic), the references are
gone (each callback and the event blackboard keep only the latest message per topic, trace
records keep bounded copies) but glibc's allocator keeps the freed heap, so the RSS stays
at its peak. :class:`HeapTrimmer` calls ``malloc_trim(0)`` at most every ``period``
seconds from a loop that already ticks (the launcher's main loop, a component process's
spin loop). Without glibc it does nothing.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import time
from collections.abc import Callable
from typing import Any

__all__ = ["HeapTrimmer", "trim_heap", "TRIM_PERIOD_S"]

#: seconds between two trims
TRIM_PERIOD_S = 5.0
_TRIM: list[Callable[[int], Any] | None] = []


def _malloc_trim() -> Callable[[int], Any] | None:
    if not _TRIM:
        fn = None
        try:
            libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
            fn = getattr(libc, "malloc_trim", None)
        except OSError:
            fn = None
        _TRIM.append(fn)
    return _TRIM[0]


def trim_heap() -> bool:
    """Return the free heap to the OS now; True when something was released."""
    fn = _malloc_trim()
    if fn is None:
        return False
    return bool(fn(0))


class HeapTrimmer:
    """Calls :func:`trim_heap` from :meth:`maybe` at most every ``period`` seconds."""

    def __init__(self, period: float = TRIM_PERIOD_S) -> None:
        self.period = period
        self._next = time.monotonic() + period

    def maybe(self) -> None:
        """Trim when ``period`` s have passed since the last trim."""
        now = time.monotonic()
        if now >= self._next:
            self._next = now + self.period
            trim_heap()
