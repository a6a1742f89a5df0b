"""FiringQueue: the trace listener's hand-off to the control plane's publishing thread."""

from __future__ import annotations

import threading
import time

from sugarcoat.control.firing_queue import FiringQueue
from sugarcoat.control.names import MAX_RECORD
from sugarcoat.control.records import fill_firing, record_json
from sugarcoat.core.trace import ActionOutcome, TraceRecord


def test_a_burst_wakes_the_consumer_once_and_keeps_the_order() -> None:
    q = FiringQueue(maxlen=50)
    q.put(0)
    assert q._wake.is_set()
    q._wake.clear()
    for i in range(1, 100):  # items already wait: no wake-up per item
        q.put(i)
    assert not q._wake.is_set()
    assert len(q) == 50  # bounded: the rest of the burst is dropped
    assert q.take() == list(range(50)) and len(q) == 0
    q.put("next")  # the first one after the queue emptied wakes it again
    assert q._wake.is_set()


def test_batches_are_a_gap_apart_and_stop_cuts_the_gap() -> None:
    q = FiringQueue(maxlen=10, gap=0.2)
    q.put(1)
    q.wait(5.0)  # the first batch after a quiet spell: no gap to wait for
    assert q.take() == [1]
    taken = time.monotonic()
    q.put(2)
    q.wait(5.0)
    assert time.monotonic() - taken >= 0.2 and q.take() == [2]

    slow = FiringQueue(maxlen=10, gap=30.0)
    slow.put(1)
    slow.take()
    slow.put(2)
    stop = threading.Event()
    done = threading.Event()
    t = threading.Thread(target=lambda: (slow.wait(30.0, stop), done.set()))
    t.start()
    stop.set()
    slow.wake()
    assert done.wait(10.0), "wait() did not return on stop"
    t.join(10.0)
    assert slow.take() == [2]


def test_a_consumer_thread_gets_every_item_of_concurrent_producers() -> None:
    q = FiringQueue(maxlen=10_000, gap=0.01)
    got: list[int] = []
    stop = threading.Event()

    def consume() -> None:
        while not stop.is_set() or len(q):
            q.wait(0.05, stop)
            got.extend(q.take())

    c = threading.Thread(target=consume)
    c.start()
    producers = [threading.Thread(target=lambda k=k: [q.put(k * 1000 + i) for i in range(500)])
                 for k in range(4)]
    for p in producers:
        p.start()
    for p in producers:
        p.join(10.0)
    deadline = time.monotonic() + 10.0
    while len(got) < 2000 and time.monotonic() < deadline:
        time.sleep(0.01)
    stop.set()
    q.wake()
    c.join(10.0)
    assert sorted(got) == sorted(k * 1000 + i for k in range(4) for i in range(500))
    for k in range(4):  # each producer's items in its order
        mine = [x for x in got if x // 1000 == k]
        assert mine == sorted(mine)


def test_a_firing_reuses_the_record_line() -> None:
    from sugarcoat_interfaces.msg import EventFiring

    rec = TraceRecord("low", 1.5, {"/b.data": 0.5}, (ActionOutcome("stop", True),), "mon")
    msg = fill_firing(EventFiring(), rec, "sys", "host")
    assert msg.record_json == rec.json_line() == record_json(rec.to_dict())
    assert (msg.event, msg.owner, msg.time, msg.ok) == ("low", "mon", 1.5, True)
    big = TraceRecord("big", 1.0, {f"/t{i}.data": "x" * 5000 for i in range(40)})
    assert len(big.json_line()) > MAX_RECORD >= len(record_json(big))  # still capped
    failed = TraceRecord("low", float("nan"), {}, (ActionOutcome("stop", False, "x"),), "mon")
    msg = fill_firing(EventFiring(), failed.to_dict(), "sys", "host")
    assert (msg.time, msg.ok) == (0.0, False)
