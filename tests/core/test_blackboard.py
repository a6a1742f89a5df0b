"""EventBlackboardEntry: ids, timestamps, staleness (pure)."""

from __future__ import annotations

import threading
import time

from std_msgs.msg import Float32

from sugarcoat.core.blackboard import EventBlackboardEntry, next_entry_id


def test_entries_get_unique_increasing_ids_and_a_monotonic_timestamp():
    before = time.monotonic()
    a, b = EventBlackboardEntry(Float32()), EventBlackboardEntry(Float32())
    assert b.id > a.id and before <= a.timestamp <= time.monotonic()
    assert EventBlackboardEntry(Float32(), id=7, timestamp=1.0).id == 7


def test_ids_are_unique_across_threads():
    ids: list[int] = []
    lock = threading.Lock()

    def draw() -> None:
        got = [next_entry_id() for _ in range(2000)]
        with lock:
            ids.extend(got)

    threads = [threading.Thread(target=draw) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(set(ids)) == 8000


def test_age_and_staleness():
    e = EventBlackboardEntry(Float32(data=1.0), timestamp=10.0)
    assert e.age(12.0) == 2.0
    assert e.is_stale(1.0, now=11.5) and not e.is_stale(2.0, now=11.5)
    assert not e.is_stale(0.0, now=1e9)  # a timeout <= 0 never goes stale
    assert "id=" in repr(e)
