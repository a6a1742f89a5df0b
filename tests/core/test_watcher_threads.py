"""The event workers: threads on demand, never an item waiting behind a busy thread while
another could be started."""

from __future__ import annotations

import threading

from sugarcoat.core.watcher_threads import Workers
from sugarcoat.testing import wait_until


def test_a_burst_starts_a_thread_per_waiting_item_up_to_the_cap() -> None:
    gate = threading.Event()
    started: list[int] = []

    def block(k: int) -> None:
        started.append(k)
        gate.wait(10)

    w = Workers(3, "burst", block)
    try:
        assert w.size == 1
        # a burst before the one thread takes anything: the decision is made in submit,
        # so the sizes are exact whatever the scheduler does
        w.submit(0)
        assert w.size == 1  # the idle thread will take it
        w.submit(1)
        assert w.size == 2  # one waiting more than there are idle threads
        w.submit(2)
        assert w.size == 3
        w.submit(3)
        w.submit(4)
        assert w.size == 3  # capped; 3 and 4 wait their turn
        assert wait_until(lambda: sorted(started) == [0, 1, 2], 10.0), started
        gate.set()
        assert wait_until(lambda: sorted(started) == [0, 1, 2, 3, 4], 10.0), started
    finally:
        gate.set()
        w.shutdown(timeout=5.0)


def test_an_idle_thread_is_reused() -> None:
    done = threading.Semaphore(0)
    w = Workers(4, "reuse", lambda _k: done.release())
    try:
        for k in range(20):
            w.submit(k)
            assert done.acquire(timeout=10.0)
            # each item finished before the next: one thread is enough (it may not be idle
            # yet when the next arrives, so at most one more)
        assert w.size <= 2
    finally:
        w.shutdown(timeout=5.0)
