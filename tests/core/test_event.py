"""The event firing state machine, tick by tick, with the expected outcome beside each tick.

Each scenario is a list of ticks ``(time, {topic: value or None}, expected_fire)``: the
values are published (a new message, new id) at that time, ``None`` means "no new message,
just tick" (a timer), and the expectation is whether the event fires on that tick.
"""

from __future__ import annotations

import json

import pytest
from std_msgs.msg import Float32, Int32, String

from sugarcoat.core.blackboard import EventBlackboardEntry
from sugarcoat.core.condition import Condition
from sugarcoat.core.event import Event
from sugarcoat.errors import EventError
from sugarcoat.io.topic import Topic

battery = Topic("/battery", "Float32", data_timeout=0)
count = Topic("/count", "Int32", data_timeout=0)
alerts = Topic("/alerts", "String", data_timeout=0)
fresh = Topic("/fresh", "Float32", data_timeout=1.0)

_MSG = {"/battery": lambda v: Float32(data=float(v)), "/count": lambda v: Int32(data=int(v)),
        "/alerts": lambda v: String(data=str(v)), "/fresh": lambda v: Float32(data=float(v))}


def run(event: Event, ticks):
    """Play ticks; assert each expectation; return the firings."""
    ev = event.evaluator()
    board: dict[str, EventBlackboardEntry] = {}
    firings = []
    for i, (t, msgs, expected) in enumerate(ticks):
        for name, value in (msgs or {}).items():
            board[name] = EventBlackboardEntry(_MSG[name](value), timestamp=t)
        got = ev.tick(board, t)
        assert (got is not None) is expected, f"tick {i} at t={t} {msgs}: expected {expected}"
        if got is not None:
            firings.append(got)
    return ev, firings


def test_plain_condition_fires_once_per_matching_message():
    run(Event(battery.msg.data < 20), [
        (0.0, {"/battery": 50}, False),
        (0.1, {"/battery": 10}, True),
        (0.2, {"/battery": 10}, True),    # a new message, still true: fires again
        (0.3, None, False),               # same message: never twice
        (0.4, {"/battery": 30}, False),
    ])


def test_on_change_fires_on_rising_edges_only_and_first_true_is_an_edge():
    ev, firings = run(Event(battery.msg.data < 20, on_change=True), [
        (0.0, {"/battery": 10}, True),    # state before any evaluation is False
        (0.1, {"/battery": 5}, False),
        (0.2, {"/battery": 50}, False),
        (0.3, {"/battery": 15}, True),
        (0.4, {"/battery": 15}, False),
        (0.5, {"/battery": 25}, False),
        (0.6, {"/battery": 1}, True),
    ])
    assert ev.fired_count == 3 and firings[1].msgs["/battery"].data == 15.0


def test_handle_once_fires_exactly_once():
    ticks = [(i * 0.1, {"/battery": 1}, i == 0) for i in range(20)]
    ev, _ = run(Event(battery.msg.data < 20, handle_once=True), ticks)
    assert ev.fired_count == 1 and ev.done


def test_keep_event_delay_suppresses_by_timestamp():
    run(Event(battery.msg.data < 20, keep_event_delay=1.0), [
        (0.0, {"/battery": 1}, True),
        (0.5, {"/battery": 1}, False),
        (0.99, {"/battery": 1}, False),
        (1.0, {"/battery": 1}, True),
        (1.5, {"/battery": 1}, False),
        (2.2, {"/battery": 1}, True),
    ])


def test_keep_event_delay_with_on_change_drops_edges_inside_the_window():
    run(Event(battery.msg.data < 20, on_change=True, keep_event_delay=1.0), [
        (0.0, {"/battery": 1}, True),
        (0.3, {"/battery": 50}, False),
        (0.5, {"/battery": 1}, False),    # edge inside the delay: dropped
        (1.2, {"/battery": 1}, False),    # still true, no new edge
        (1.3, {"/battery": 50}, False),
        (1.4, {"/battery": 1}, True),
    ])


def test_for_duration_fires_once_per_true_stretch_and_rearms():
    ev = Event(battery.msg.data < 20, for_duration=1.0).evaluator()
    board: dict[str, EventBlackboardEntry] = {}

    def msg(t, v):
        board["/battery"] = EventBlackboardEntry(Float32(data=float(v)), timestamp=t)
        return ev.tick(board, t)

    assert msg(0.0, 10) is None and ev.deadline == pytest.approx(1.0)
    assert msg(0.5, 10) is None and ev.deadline == pytest.approx(1.0)
    assert ev.tick(board, 1.0) is not None       # the one-shot timer at the deadline
    assert ev.deadline is None
    assert msg(1.5, 10) is None                  # same stretch: not again
    assert msg(2.0, 50) is None and ev.deadline is None   # false: re-armed
    assert msg(2.5, 10) is None and ev.deadline == pytest.approx(3.5)
    assert msg(3.0, 50) is None                  # went false before the deadline
    assert ev.tick(board, 3.5) is None
    assert msg(4.0, 10) is None
    assert msg(5.1, 10) is not None              # a message after the deadline fires too
    assert ev.fired_count == 2


def test_two_topic_and_fires_only_once_both_have_data_and_needs_fresh_ones_again():
    run(Event((battery.msg.data < 20) & (count.msg.data > 0)), [
        (0.0, {"/battery": 1}, False),            # /count never seen
        (0.1, {"/battery": 1}, False),
        (0.2, {"/count": 3}, True),
        (0.3, {"/battery": 1}, False),            # /count message already used
        (0.4, {"/count": 4}, True),               # both fresh again
        (0.5, {"/count": 5}, False),
        (0.6, {"/battery": 30}, False),
        (0.7, {"/battery": 2}, True),
    ])


def test_on_change_edge_waits_for_fresh_data_on_the_other_topic():
    run(Event((battery.msg.data < 20) & (count.msg.data > 0), on_change=True), [
        (0.0, {"/battery": 1, "/count": 1}, True),
        (0.1, {"/battery": 50}, False),
        (0.2, {"/battery": 1}, False),            # edge, but /count was used: pending
        (0.3, {"/count": 2}, True),               # the pending edge fires
        (0.4, {"/count": 2}, False),
    ])


def test_topic_event_fires_on_every_message_once():
    run(Event(alerts), [
        (0.0, {"/alerts": "a"}, True),
        (0.1, None, False),
        (0.2, {"/alerts": "b"}, True),
        (0.3, {"/alerts": "c"}, True),
    ])
    run(Event(alerts, on_change=True), [
        (0.0, {"/alerts": "a"}, True),
        (0.2, {"/alerts": "b"}, True),            # each message is a new edge
        (0.3, None, False),
    ])


def test_topic_leaf_in_and_and_not():
    run(Event((battery.msg.data >= 80) & ~Condition.topic(alerts), on_change=True), [
        (0.0, {"/battery": 90}, True),
        (0.1, {"/alerts": "x"}, False),
        (0.2, {"/battery": 95}, False),           # the alert is still unused: "alerts" holds
        (0.3, {"/battery": 10}, False),
    ])
    run(Event(Condition.topic(alerts) | (battery.msg.data < 5)), [
        (0.0, {"/alerts": "x"}, False),           # /battery never seen: not yet
        (0.1, {"/battery": 50}, True),            # the unused alert makes it true
        (0.2, {"/battery": 1}, True),
        (0.3, {"/battery": 50}, False),
    ])


def test_stale_data_is_absent():
    run(Event(fresh.msg.data < 20), [
        (0.0, {"/fresh": 1}, True),
        (1.5, None, False),
    ])
    run(Event((fresh.msg.data < 20) & (battery.msg.data < 20)), [
        (0.0, {"/fresh": 1}, False),
        (2.0, {"/battery": 1}, False),            # /fresh is 2 s old: stale
        (2.1, {"/fresh": 1}, True),
    ])


def test_callable_condition_is_polled():
    state = {"v": False}
    ev = Event(lambda: state["v"], on_change=True, check_rate=20.0).evaluator()
    assert ev.event.is_polled and ev.event.poll_period == pytest.approx(0.05)
    assert ev.tick({}, 0.0) is None
    state["v"] = True
    assert ev.tick({}, 0.05) is not None
    assert ev.tick({}, 0.10) is None
    state["v"] = False
    assert ev.tick({}, 0.15) is None
    state["v"] = True
    assert ev.tick({}, 0.20) is not None

    def boom() -> bool:
        raise RuntimeError("x")

    assert Event(boom).evaluator().tick({}, 0.0) is None


def test_firing_carries_messages_and_values():
    _, firings = run(Event((battery.msg.data < 20) & (count.msg.data > 0), name="low"), [
        (0.0, {"/battery": 5, "/count": 2}, True),
    ])
    f = firings[0]
    assert f.event.name == "low" and f.time == 0.0
    assert f.msgs["/battery"].data == 5.0 and f.msgs["/count"].data == 2
    assert f.values == {"/battery.data": 5.0, "/count.data": 2}


def test_event_validation():
    with pytest.raises(EventError):
        Event(42)
    with pytest.raises(EventError):
        Event(battery.msg.data < 1, keep_event_delay=-1)
    with pytest.raises(EventError):
        Event(battery.msg.data < 1, check_rate=0)
    with pytest.raises(EventError):
        Event(battery.msg.data < 1, for_duration="1")
    assert Event(battery).topic_names() == ["/battery"]
    assert Event(battery.msg.data < 1).name == "/battery.data < 1"


def test_json_round_trip():
    e = Event((battery.msg.data < 20.5) | count.msg.data.is_in([1, 2]), on_change=True,
              handle_once=True, keep_event_delay=2.0, for_duration=0.5, check_rate=3.0,
              name="low")
    text = e.to_json()
    back = Event.from_json(text)
    assert json.loads(back.to_json()) == json.loads(text)
    assert (back.on_change, back.handle_once, back.keep_event_delay, back.for_duration,
            back.check_rate, back.name) == (True, True, 2.0, 0.5, 3.0, "low")
    assert back.topics()[0] == battery
    with pytest.raises(EventError):
        Event(lambda: True).to_json()
    with pytest.raises(EventError):
        Event.from_json("[1]")
    with pytest.raises(EventError):
        Event.from_dict({"condition": e.condition.to_dict(), "bogus": 1})


def test_reset_forgets_state():
    ev, _ = run(Event(battery.msg.data < 20, handle_once=True), [(0.0, {"/battery": 1}, True)])
    ev.reset()
    assert not ev.done and ev.fired_count == 0
