"""The internal event queue between the Monitor and the Launcher (pure, thread-safe)."""

from __future__ import annotations

import threading
import time

import pytest

from sugarcoat.errors import LaunchError
from sugarcoat.protocol.events import (
    ANY_KIND,
    KINDS,
    PAYLOADS,
    InternalEvent,
    InternalEventQueue,
    OnInternalEvent,
    QueueClosed,
    dispatch_internal_event,
)


def test_fifo_put_get_and_timeout():
    q = InternalEventQueue()
    q.put(InternalEvent("stop", "a", event_name="e1"))
    q.put(InternalEvent("restart", "b", {"wait_time": 1.0}))
    assert len(q) == 2
    assert q.get(timeout=1).component == "a"
    got = q.get(timeout=1)
    assert (got.kind, got.payload) == ("restart", {"wait_time": 1.0})
    t0 = time.monotonic()
    assert q.get(timeout=0.05) is None and time.monotonic() - t0 >= 0.05
    assert q.get_nowait() is None


def test_get_wakes_on_put_from_another_thread():
    q = InternalEventQueue()
    threading.Timer(0.05, lambda: q.put(InternalEvent("start", "late"))).start()
    assert q.get(timeout=5).component == "late"


def test_close_drains_then_raises_and_refuses_puts():
    q = InternalEventQueue()
    q.put(InternalEvent("stop", "a"))
    q.close()
    assert q.closed
    with pytest.raises(QueueClosed):
        q.put(InternalEvent("stop", "b"))
    assert q.get().component == "a"
    with pytest.raises(QueueClosed):
        q.get(timeout=1)


def test_close_wakes_a_blocked_consumer():
    q = InternalEventQueue()
    done = threading.Event()

    def consume() -> None:
        try:
            q.get()
        except QueueClosed:
            done.set()

    t = threading.Thread(target=consume)
    t.start()
    q.close()
    assert done.wait(5)
    t.join()


def test_handlers_by_kind_any_and_failures_do_not_propagate():
    seen: list[str] = []
    handlers = [OnInternalEvent("restart", lambda e: seen.append("restart:" + e.component)),
                OnInternalEvent(ANY_KIND, lambda e: seen.append("any:" + e.kind)),
                OnInternalEvent("restart", lambda e: 1 / 0)]
    assert dispatch_internal_event(InternalEvent("restart", "d"), handlers) == 3
    assert dispatch_internal_event(InternalEvent("stop", "d"), handlers[:1]) == 0
    assert seen == ["restart:d", "any:restart"]


def test_run_consumes_until_closed_or_stopped():
    q = InternalEventQueue()
    seen: list[InternalEvent] = []
    for i in range(5):
        q.put(InternalEvent("start", f"c{i}"))
    q.close()
    assert q.run([OnInternalEvent("start", seen.append)]) == 5
    assert [e.component for e in seen] == [f"c{i}" for i in range(5)]
    q2, stop = InternalEventQueue(), threading.Event()
    t = threading.Thread(target=q2.run, args=([],), kwargs={"stop": stop, "poll": 0.02})
    t.start()
    stop.set()
    t.join(timeout=5)
    assert not t.is_alive()


def test_validation_and_equality():
    with pytest.raises(LaunchError):
        InternalEvent("")
    with pytest.raises(LaunchError):
        OnInternalEvent("stop", "not callable")
    with pytest.raises(LaunchError):
        InternalEventQueue().put("not an event")
    assert InternalEvent("stop", "a", event_name="e") == InternalEvent("stop", "a", None, "e")
    assert InternalEvent("stop", "a") != InternalEvent("stop", "b")
    assert "stop" in repr(InternalEvent("stop", "a"))


# kind, payload -> accepted (else: the refusal names this)
EVENTS = [
    ("start", None, None),
    ("stop", {}, None),
    ("restart", {"wait_time": 2.0}, None),
    ("shutdown", None, None),
    ("restart", {"why": "x"}, "carries no why"),
    ("stop", {"wait_time": 1.0}, "carries no wait_time"),
    ("reconfigure", None, "one of the kinds"),  # no handler served it: gone
    ("custom", None, "one of the kinds"),
    ("", None, "one of the kinds"),
]


@pytest.mark.parametrize(("kind", "payload", "refused"), EVENTS)
def test_kinds_and_payloads_table(kind: str, payload: dict | None, refused: str | None) -> None:
    if refused is None:
        assert InternalEvent(kind, "c", payload).payload == dict(payload or {})
    else:
        with pytest.raises(LaunchError, match=refused):
            InternalEvent(kind, "c", payload)



def test_every_kind_has_a_payload_spec() -> None:
    assert set(PAYLOADS) == KINDS
