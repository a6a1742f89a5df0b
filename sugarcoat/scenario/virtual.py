"""A virtual clock that drives :class:`~sugarcoat.core.event_watcher.EventWatcher` offline.

The watcher takes it as ``clock=``: its deadlines (``for``), polls and worker hand-offs
become entries of one time-ordered queue instead of threads, and :meth:`VirtualClock.run`
executes them in order, jumping from one instant to the next. Ten virtual seconds of a
system take milliseconds, and the order is deterministic: by time, then *phase* (message
deliveries, deadlines and actions first, checks last), then insertion order.
"""

from __future__ import annotations

import heapq
import itertools
from collections.abc import Callable
from typing import Any

from sugarcoat.errors import SugarcoatError

__all__ = ["CHECK", "RUN", "VirtualClock", "VirtualTimer"]

RUN = 0
"""Phase of deliveries, deadlines, timers and action dispatch."""
CHECK = 1
"""Phase of a scenario's checks: after everything else due at the same instant."""


class _Scheduler:
    """``schedule(when, fn)`` / ``stop()`` on the virtual clock (the watcher's deadlines)."""

    def __init__(self, clock: VirtualClock) -> None:
        self._clock = clock
        self._stopped = False

    def schedule(self, when: float, fn: Callable[[], None]) -> None:
        if not self._stopped:
            self._clock.at(when, lambda: None if self._stopped else fn())

    def stop(self) -> None:
        self._stopped = True


class _Workers:
    """``submit(slot)`` / ``shutdown()``: a drain runs at the current instant, in order."""

    def __init__(self, clock: VirtualClock, drain: Callable[[Any], None]) -> None:
        self._clock = clock
        self._drain = drain
        self._stopped = False

    def submit(self, slot: Any) -> None:
        if not self._stopped:
            self._clock.at(self._clock.now(), lambda: self._drain(slot))

    def shutdown(self, wait: bool = True, timeout: float = 10.0) -> None:
        self._stopped = True


class VirtualTimer:
    """A periodic callback on the virtual clock (what ``ActionContext.create_timer`` makes)."""

    def __init__(self, clock: VirtualClock, period: float, callback: Callable[[], Any]) -> None:
        self.period = float(period)
        self._clock = clock
        self._callback = callback
        self._cancelled = False
        self._next = clock.now() + self.period
        clock.at(self._next, self._fire)

    def _fire(self) -> None:
        if self._cancelled:
            return
        self._callback()
        if not self._cancelled:
            self._next += self.period
            self._clock.at(self._next, self._fire)

    def cancel(self) -> None:
        """Stop firing."""
        self._cancelled = True

    def is_canceled(self) -> bool:
        """True once cancelled."""
        return self._cancelled


class VirtualClock:
    """Virtual time in seconds (starting at 0) and the queue of what is due.

    Args:
        max_steps: entries run at most (a system whose events trigger each other
            forever ends in a :class:`~sugarcoat.errors.SugarcoatError`, not a hang).
    """

    def __init__(self, max_steps: int = 1_000_000) -> None:
        self._t = 0.0
        self._heap: list[tuple[float, int, int, Callable[[], Any]]] = []
        self._seq = itertools.count()
        self.max_steps = max_steps
        self.steps = 0
        self.errors: list[str] = []

    # the EventWatcher's clock protocol ------------------------------------------------
    def now(self) -> float:
        """The current virtual time."""
        return self._t

    def wall(self) -> float:
        """Trace timestamps: the virtual time too (seconds since the scenario's start)."""
        return self._t

    def scheduler(self, name: str = "") -> _Scheduler:
        """A deadline scheduler on this clock."""
        return _Scheduler(self)

    def workers(self, count: int, name: str, drain: Callable[[Any], None]) -> _Workers:
        """A worker pool on this clock (drains run at the instant they are submitted)."""
        return _Workers(self, drain)

    # driving --------------------------------------------------------------------------
    def at(self, when: float, fn: Callable[[], Any], phase: int = RUN) -> None:
        """Run ``fn`` at virtual time ``when`` (now if it is in the past)."""
        heapq.heappush(self._heap, (max(float(when), self._t), phase, next(self._seq), fn))

    def timer(self, period: float, callback: Callable[[], Any]) -> VirtualTimer:
        """A periodic timer."""
        return VirtualTimer(self, period, callback)

    def run(self, until: float) -> None:
        """Run every entry due up to ``until`` (inclusive), then set the time to it.

        An exception escaping an entry is kept in :attr:`errors` (the watchers log their
        own failures; this catches bugs of the drivers).

        Raises:
            SugarcoatError: more than ``max_steps`` entries ran.
        """
        heap = self._heap
        while heap and heap[0][0] <= until + 1e-9:
            when, _, _, fn = heapq.heappop(heap)
            self._t = when
            self.steps += 1
            if self.steps > self.max_steps:
                raise SugarcoatError(
                    f"more than {self.max_steps} virtual steps by t={when:g} s",
                    hint="events that trigger each other without end, or a very high rate")
            try:
                fn()
            except SugarcoatError:
                raise
            except Exception as err:  # noqa: BLE001 - reported with the run
                self.errors.append(f"t={when:g}: {type(err).__name__}: {err}")
        self._t = max(self._t, until)
