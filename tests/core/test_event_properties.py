"""Property tests of the event state machine against simple reference models."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st
from std_msgs.msg import Float32, Int32

from sugarcoat.core.blackboard import EventBlackboardEntry
from sugarcoat.core.event import Event
from sugarcoat.io.topic import Topic

battery = Topic("/p_battery", "Float32", data_timeout=0)
count = Topic("/p_count", "Int32", data_timeout=0)

values = st.lists(st.integers(min_value=0, max_value=40), max_size=60)


def play(event: Event, seq: list[int], dt: list[float] | None = None) -> list[float]:
    ev = event.evaluator()
    board: dict[str, EventBlackboardEntry] = {}
    fired, t = [], 0.0
    for i, v in enumerate(seq):
        t += dt[i] if dt else 0.1
        board["/p_battery"] = EventBlackboardEntry(Float32(data=float(v)), timestamp=t)
        if ev.tick(board, t) is not None:
            fired.append(t)
    return fired


@settings(max_examples=200, deadline=None)
@given(values)
def test_plain_fires_once_per_true_message(seq):
    assert len(play(Event(battery.msg.data < 20), seq)) == sum(v < 20 for v in seq)


@settings(max_examples=200, deadline=None)
@given(values)
def test_on_change_fires_once_per_rising_edge(seq):
    truth = [v < 20 for v in seq]
    edges = sum(1 for i, x in enumerate(truth) if x and (i == 0 or not truth[i - 1]))
    assert len(play(Event(battery.msg.data < 20, on_change=True), seq)) == edges


@settings(max_examples=200, deadline=None)
@given(values)
def test_handle_once_fires_at_most_once(seq):
    fired = play(Event(battery.msg.data < 20, handle_once=True), seq)
    assert len(fired) == min(1, sum(v < 20 for v in seq))


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 40), st.floats(0.01, 1.0)), max_size=60),
       st.floats(0.05, 2.0))
def test_keep_event_delay_matches_the_greedy_model(pairs, delay):
    seq, dt = [v for v, _ in pairs], [d for _, d in pairs]
    fired = play(Event(battery.msg.data < 20, keep_event_delay=delay), seq, dt)
    expected, last, t = [], None, 0.0
    for v, d in pairs:
        t += d
        if v < 20 and (last is None or t - last >= delay):
            expected.append(t)
            last = t
    assert fired == expected


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(st.sampled_from(["/p_battery", "/p_count"]), st.integers(0, 40)),
                max_size=60))
def test_two_topics_never_reuse_a_message(stream):
    ev = Event((battery.msg.data < 20) & (count.msg.data < 20)).evaluator()
    board: dict[str, EventBlackboardEntry] = {}
    used: set[int] = set()
    for i, (name, v) in enumerate(stream):
        msg = Float32(data=float(v)) if name == "/p_battery" else Int32(data=v)
        board[name] = EventBlackboardEntry(msg, timestamp=float(i))
        firing = ev.tick(board, float(i))
        both_true = len(board) == 2 and all(e.msg.data < 20 for e in board.values())
        ids = {e.id for e in board.values()}
        if firing is not None:
            assert both_true
            assert not ids & used  # no message used twice
            used |= ids
        else:
            assert not (both_true and not ids & used)  # fires whenever it may
