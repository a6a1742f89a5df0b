"""The EventWatcher's real-time threads: one deadline scheduler and a worker pool.

``sugar run`` uses these; offline scenarios give the watcher a virtual clock instead
(:mod:`sugarcoat.scenario.virtual`), whose scheduler and workers have the same methods.
"""

from __future__ import annotations

import heapq
import itertools
import queue
import threading
import time
from collections.abc import Callable
from typing import Any

__all__ = ["Scheduler", "Workers"]


class Scheduler:
    """One thread running callbacks at deadlines; sleeps until the earliest one."""

    def __init__(self, name: str) -> None:
        self._heap: list[tuple[float, int, Callable[[], None]]] = []
        self._cond = threading.Condition()
        self._seq = itertools.count()
        self._stop = False
        self._thread: threading.Thread | None = None
        self._name = name

    def schedule(self, when: float, fn: Callable[[], None]) -> None:
        with self._cond:
            if self._stop:
                return
            heapq.heappush(self._heap, (when, next(self._seq), fn))
            if self._thread is None:
                self._thread = threading.Thread(target=self._loop, name=self._name, daemon=True)
                self._thread.start()
            self._cond.notify()

    def _loop(self) -> None:
        while True:
            with self._cond:
                while not self._stop:
                    if self._heap and self._heap[0][0] <= time.monotonic():
                        break
                    wait = self._heap[0][0] - time.monotonic() if self._heap else None
                    self._cond.wait(wait)
                if self._stop:
                    return
                _, _, fn = heapq.heappop(self._heap)
            try:
                fn()
            except Exception:  # noqa: S110 - the callbacks log their own failures
                pass

    def stop(self) -> None:
        with self._cond:
            self._stop = True
            self._heap.clear()
            self._cond.notify_all()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout=5.0)


class Workers:
    """Up to ``count`` threads draining event slots from one SimpleQueue (a cheap C hand-off).

    Threads are started on demand: a new one whenever more items wait than there are idle
    threads to take them. (Deciding from the idle count alone let items pile up behind one
    busy thread: a burst submitted before the only thread woke saw it "idle" every time.)
    """

    def __init__(self, count: int, name: str, target: Callable[[Any], None]) -> None:
        self._q: queue.SimpleQueue[Any] = queue.SimpleQueue()
        self._target = target
        self._max = max(1, count)
        self._name = name
        self._threads: list[threading.Thread] = []
        self._idle = 0  # threads not running ``target`` (a new one counts from its spawn)
        self._queued = 0  # items submitted and not yet taken by a thread
        self._lock = threading.Lock()
        with self._lock:
            self._spawn()

    def _spawn(self) -> None:
        """Start one more thread; the caller holds ``_lock``."""
        self._idle += 1
        t = threading.Thread(target=self._loop, name=f"{self._name}-{len(self._threads)}",
                             daemon=True)
        self._threads.append(t)
        t.start()

    def _loop(self) -> None:
        get, target, lock = self._q.get, self._target, self._lock
        while True:
            item = get()
            with lock:
                self._idle -= 1
                self._queued -= 1
            if item is None:
                return
            target(item)
            with lock:
                self._idle += 1

    def submit(self, item: Any) -> None:
        with self._lock:
            self._queued += 1
            if self._queued > self._idle and len(self._threads) < self._max:
                self._spawn()
        self._q.put(item)

    @property
    def size(self) -> int:
        """Threads started so far."""
        return len(self._threads)

    def shutdown(self, wait: bool = True, timeout: float = 10.0) -> None:
        with self._lock:
            threads = list(self._threads)
            self._max = 0  # no more spawning
            self._queued += len(threads)
        for _ in threads:
            self._q.put(None)
        if wait:
            me = threading.current_thread()
            deadline = time.monotonic() + timeout
            for t in threads:
                if t is not me:
                    t.join(timeout=max(0.0, deadline - time.monotonic()))
