"""EventWatcher on real rclpy: real publishers, real DDS, exact firing counts."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from typing import Any

import pytest
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from std_msgs.msg import Float32, Int32

from sugarcoat.core.action import Action
from sugarcoat.core.condition import Condition
from sugarcoat.core.event import Event
from sugarcoat.core.event_watcher import EventWatcher, split_by_owner
from sugarcoat.errors import EventError
from sugarcoat.io.topic import Topic

pytestmark = pytest.mark.ros


def wait_until(pred: Callable[[], Any], timeout: float = 5.0, interval: float = 0.002) -> bool:
    """Poll ``pred`` until true or ``timeout`` s: the wait helper of these tests."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if pred():
            return True
        time.sleep(interval)
    return bool(pred())


class RosHarness:
    """A context, a SingleThreadedExecutor spun in a thread, and the nodes on it."""

    def __init__(self, context: Any) -> None:
        self.context = context
        self.executor = SingleThreadedExecutor(context=context)
        self.nodes: list[Node] = []
        self._run = True
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        while self._run and self.context.ok():
            self.executor.spin_once(timeout_sec=0.05)

    def node(self, name: str, cls: type = Node, **kw: Any) -> Any:
        n = cls(name, context=self.context, **kw)
        self.add(n)
        return n

    def add(self, node: Any) -> Any:
        self.nodes.append(node)
        self.executor.add_node(node)
        return node

    def publisher(self, node: Node, topic: Topic, subscribers: int = 1) -> Any:
        pub = node.create_publisher(topic.ros_msg_type, topic.name, topic.qos_profile.to_ros())
        assert wait_until(lambda: pub.get_subscription_count() >= subscribers), "no match"
        return pub

    def close(self, before: Callable[[], Any] | None = None) -> None:
        if before is not None:
            before()
        self._run = False
        self._thread.join(timeout=5)
        for n in self.nodes:
            self.executor.remove_node(n)
            n.destroy_node()
        self.executor.shutdown(timeout_sec=1)


@pytest.fixture
def ros(ros_context):
    h = RosHarness(ros_context)
    yield h
    h.close()


class Recorder:
    """An action body that records its arguments (thread-safe)."""

    def __init__(self) -> None:
        self.calls: list[Any] = []
        self.lock = threading.Lock()

    def __call__(self, *args: Any, **kwargs: Any) -> bool:
        with self.lock:
            self.calls.append(kwargs or (args[0] if len(args) == 1 else args))
        return True

    @property
    def n(self) -> int:
        return len(self.calls)


def make_watcher(ros: RosHarness, name: str = "watcher") -> tuple[Node, EventWatcher]:
    node = ros.node(name)
    watcher = EventWatcher(node)
    return node, watcher


def publish_each(ros: RosHarness, pub: Any, seen: Recorder, msgs: list[Any]) -> None:
    """Publish one by one, each after the previous was seen (nothing lost, no sleeps)."""
    start = seen.n
    for i, m in enumerate(msgs):
        pub.publish(m)
        assert wait_until(lambda i=i: seen.n >= start + i + 1), f"message {i} not delivered"


def test_handle_once_exactly_one_for_twenty_messages(ros):
    t = Topic("/w_once", "Float32")
    node, w = make_watcher(ros)
    once, every = Recorder(), Recorder()
    ev_once = Event(t.msg.data < 20, handle_once=True, name="once")
    w.add(ev_once, Action(once))
    w.add(Event(t, name="every"), Action(every))
    w.start()
    pub = ros.publisher(node, t)
    publish_each(ros, pub, every, [Float32(data=1.0)] * 20)
    assert wait_until(lambda: w.trace.total >= 21)
    assert once.n == 1 and every.n == 20
    assert w.fired_count(ev_once) == 1
    w.stop()


def test_on_change_exactly_n_rising_edges(ros):
    t = Topic("/w_edge", "Float32")
    node, w = make_watcher(ros)
    edges, every = Recorder(), Recorder()
    w.add(Event(t.msg.data < 20, on_change=True), Action(edges))
    w.add(Event(t), Action(every))
    w.start()
    values = [10, 5, 30, 15, 15, 40, 50, 1, 90, 2]  # rising edges at 10, 15, 1, 2 -> 4
    publish_each(ros, ros.publisher(node, t), every, [Float32(data=float(v)) for v in values])
    assert wait_until(lambda: edges.n >= 4)
    assert wait_until(lambda: w.trace.total >= len(values) + 4)
    assert edges.n == 4
    w.stop()


def test_two_topic_and_needs_both(ros):
    a, b = Topic("/w_a", "Float32"), Topic("/w_b", "Int32")
    node, w = make_watcher(ros)
    both, seen_a, seen_b = Recorder(), Recorder(), Recorder()
    w.add(Event((a.msg.data < 20) & (b.msg.data > 0)), Action(both))
    w.add(Event(a), Action(seen_a))
    w.add(Event(b), Action(seen_b))
    w.start()
    pa, pb = ros.publisher(node, a), ros.publisher(node, b)
    publish_each(ros, pa, seen_a, [Float32(data=1.0)] * 3)
    assert both.n == 0
    publish_each(ros, pb, seen_b, [Int32(data=1)])
    assert wait_until(lambda: both.n == 1)
    publish_each(ros, pa, seen_a, [Float32(data=1.0)])  # /w_b message already used
    publish_each(ros, pb, seen_b, [Int32(data=2)])
    assert wait_until(lambda: both.n == 2)
    assert wait_until(lambda: w.trace.total >= 8) and both.n == 2
    w.stop()


def test_for_duration_fires_after_the_condition_held(ros):
    t = Topic("/w_for", "Float32", data_timeout=0)
    node, w = make_watcher(ros)
    held, every = Recorder(), Recorder()
    w.add(Event(t.msg.data < 20, for_duration=0.3), Action(lambda: held(time.monotonic())))
    w.add(Event(t), Action(every))
    w.start()
    pub = ros.publisher(node, t)
    t0 = time.monotonic()
    publish_each(ros, pub, every, [Float32(data=1.0)])
    assert wait_until(lambda: held.n == 1, timeout=3)
    assert held.calls[0] - t0 >= 0.3
    # false before the deadline: no firing for that stretch
    publish_each(ros, pub, every, [Float32(data=50.0), Float32(data=1.0), Float32(data=50.0)])
    t1 = time.monotonic()
    publish_each(ros, pub, every, [Float32(data=2.0)])
    assert wait_until(lambda: held.n == 2, timeout=3)
    assert held.calls[1] - t1 >= 0.3
    w.stop()


def test_keep_event_delay_suppresses_refiring(ros):
    t = Topic("/w_delay", "Float32")
    node, w = make_watcher(ros)
    fired, every = Recorder(), Recorder()
    w.add(Event(t.msg.data < 20, keep_event_delay=30.0), Action(fired))
    w.add(Event(t), Action(every))
    w.start()
    publish_each(ros, ros.publisher(node, t), every, [Float32(data=1.0)] * 6)
    assert wait_until(lambda: w.trace.total >= 7)
    assert fired.n == 1
    w.stop()


def test_data_timeout_makes_old_data_absent(ros):
    a = Topic("/w_stale_a", "Float32", data_timeout=0.2)
    b = Topic("/w_stale_b", "Int32", data_timeout=0)
    node, w = make_watcher(ros)
    both, seen_a, seen_b = Recorder(), Recorder(), Recorder()
    w.add(Event((a.msg.data < 20) & (b.msg.data > 0)), Action(both))
    w.add(Event(a), Action(seen_a))
    w.add(Event(b), Action(seen_b))
    w.start()
    pa, pb = ros.publisher(node, a), ros.publisher(node, b)
    publish_each(ros, pa, seen_a, [Float32(data=1.0)])
    aged = time.monotonic() + 0.3
    assert wait_until(lambda: time.monotonic() > aged)  # let /w_stale_a go stale
    publish_each(ros, pb, seen_b, [Int32(data=1)])
    assert wait_until(lambda: w.trace.total >= 2) and both.n == 0
    publish_each(ros, pa, seen_a, [Float32(data=1.0)])
    assert wait_until(lambda: both.n == 1)
    w.stop()


def test_live_arguments_are_typed_and_interpolated(ros):
    t = Topic("/w_live", "Float32")
    node, w = make_watcher(ros)
    rec = Recorder()
    w.add(Event(t.msg.data < 20),
          Action(rec, kwargs={"field": t.msg.data, "exact": "${/w_live.data}",
                              "short": "${w_live.data}", "text": "battery at ${w_live.data}%",
                              "nested": {"v": [t.msg.data]}}))
    w.start()
    ros.publisher(node, t).publish(Float32(data=12.5))
    assert wait_until(lambda: rec.n == 1)
    got = rec.calls[0]
    assert got["field"] == 12.5 and isinstance(got["field"], float)
    assert got["exact"] == 12.5 and got["short"] == 12.5
    assert got["text"] == "battery at 12.5%"
    assert got["nested"] == {"v": [12.5]}
    w.stop()


def test_live_value_from_another_topic(ros):
    trig, other = Topic("/w_trig", "Int32"), Topic("/w_other", "Float32")
    node, w = make_watcher(ros)
    rec, seen = Recorder(), Recorder()
    w.add(Event(trig), Action(rec, kwargs={"v": other.msg.data}))
    w.start()
    assert "/w_other" in w.topic_names()
    w2 = EventWatcher(node)
    w2.add(Event(other), Action(seen))
    w2.start()
    po = ros.publisher(node, other, subscribers=2)
    publish_each(ros, po, seen, [Float32(data=7.0)])
    ros.publisher(node, trig).publish(Int32(data=1))
    assert wait_until(lambda: rec.n == 1)
    assert rec.calls[0] == {"v": 7.0}
    w.stop()
    w2.stop()


def test_failing_action_does_not_stop_later_firings(ros):
    t = Topic("/w_fail", "Int32")
    node, w = make_watcher(ros)
    after = Recorder()

    def boom() -> None:
        raise RuntimeError("boom")

    w.add(Event(t, name="flaky"), [Action(boom), Action(after)])
    w.start()
    pub = ros.publisher(node, t)
    for i in range(3):
        pub.publish(Int32(data=i))
    assert wait_until(lambda: w.trace.total == 3)
    assert after.n == 3
    recs = w.trace.records("flaky")
    assert [o.ok for o in recs[0].actions] == [False, True]
    assert "RuntimeError: boom" in recs[0].actions[0].message
    w.stop()


def test_triggers_arriving_during_an_action_are_queued_in_order(ros):
    t = Topic("/w_queue", "Int32", qos_profile={"depth": 50})
    node, w = make_watcher(ros)
    gate = threading.Event()
    got: list[int] = []
    seen = Recorder()

    def slow(v: int) -> None:
        gate.wait(5)
        got.append(v)

    w.add(Event(t, name="slow"), Action(slow, args=(t.msg.data,)))
    w2 = EventWatcher(node)
    w2.add(Event(t), Action(seen))
    w.start()
    w2.start()
    pub = ros.publisher(node, t, subscribers=2)
    publish_each(ros, pub, seen, [Int32(data=i) for i in range(8)])
    assert got == []  # the first action is still blocked
    gate.set()
    assert wait_until(lambda: len(got) == 8)
    assert got == list(range(8))
    w.stop()
    w2.stop()


def test_callable_condition_polled_at_check_rate(ros):
    node, w = make_watcher(ros)
    flag = {"v": False}
    rec = Recorder()
    w.add(Event(lambda: flag["v"], on_change=True, check_rate=50.0), Action(rec))
    w.start()
    flag["v"] = True
    assert wait_until(lambda: rec.n == 1, timeout=2)
    flag["v"] = False
    assert wait_until(lambda: w._slots[0].evaluator._prev is False, timeout=2)
    flag["v"] = True
    assert wait_until(lambda: rec.n == 2, timeout=2)
    w.stop()


def test_one_subscription_per_topic_and_type_clash(ros):
    t = Topic("/w_shared", "Float32")
    node, w = make_watcher(ros)
    for i in range(10):
        w.add(Event(t.msg.data > i), Action(Recorder()))
    w.start()
    subs = [s for s in node.subscriptions if s.topic_name == "/w_shared"]
    assert len(subs) == 1
    with pytest.raises(EventError):
        w.add(Event(Topic("/w_shared", "Int32")), Action(Recorder()))
    late = Topic("/w_late", "Int32")
    rec = Recorder()
    w.add(Event(late), Action(rec))  # added after start: subscribed now
    ros.publisher(node, late).publish(Int32(data=1))
    assert wait_until(lambda: rec.n == 1)
    w.stop()
    assert [s for s in node.subscriptions if s.topic_name == "/w_shared"] == []


def test_inject_is_the_subscription_path():
    class FakeNode:  # pure: inject() needs no ROS once started without subscriptions
        def get_name(self) -> str:
            return "fake"

    w = EventWatcher(FakeNode())
    t = Topic("/inj", "Int32")
    rec = Recorder()
    w.add(Event(t.msg.data > 2), Action(rec, args=(t.msg.data,)))
    w.start(subscribe=False)
    for v in range(6):
        w.inject("/inj", Int32(data=v))
    assert wait_until(lambda: rec.n == 3)
    assert rec.calls == [3, 4, 5]
    w.stop()


def test_split_by_owner():
    class Comp:
        def __init__(self, name: str) -> None:
            self.name = name

        def get_name(self) -> str:
            return self.name

        def halt(self) -> bool:
            return True

    a, b = Comp("a"), Comp("b")
    t = Topic("/own", "Int32")
    e1, e2, e3 = Event(t, name="1"), Event(t, name="2"), Event(t, name="3")
    mon, comps = split_by_owner({e1: [a.halt], e2: [a.halt, b.halt], e3: print})
    assert set(comps) == {"a"} and list(comps["a"]) == [e1]
    assert set(mon) == {e2, e3}
    assert Condition.topic(t).topic_names() == ["/own"]


def test_a_blocked_action_does_not_block_other_events(ros):
    a, b = Topic("/w_block_a", "Int32"), Topic("/w_block_b", "Int32")
    node, w = make_watcher(ros)
    gate, started = threading.Event(), threading.Event()
    other = Recorder()

    def blocker() -> None:
        started.set()
        gate.wait(5)

    w.add(Event(a), Action(blocker))
    w.add(Event(b), Action(other))
    w.start()
    ros.publisher(node, a).publish(Int32(data=1))
    assert started.wait(5)
    ros.publisher(node, b).publish(Int32(data=1))
    assert wait_until(lambda: other.n == 1)  # the executor and the pool kept going
    gate.set()
    w.stop()


class _FakeNode:
    def get_name(self) -> str:
        return "fake"


def test_many_events_only_those_on_the_topic_are_evaluated():
    topics = [Topic(f"/many{i}", "Int32") for i in range(100)]
    w = EventWatcher(_FakeNode(), max_workers=2)
    hits: dict[int, int] = {}
    lock = threading.Lock()

    def hit(k: int) -> None:
        with lock:
            hits[k] = hits.get(k, 0) + 1

    events = []
    for k in range(1000):
        ev = Event(topics[k % 100].msg.data > 0, name=f"e{k}")
        events.append(ev)
        w.add(ev, Action(hit, args=(k,)))
    w.start(subscribe=False)
    assert len(w._by_topic["/many7"]) == 10
    w.inject("/many7", Int32(data=1))
    w.inject("/many8", Int32(data=0))
    assert w.trace.wait_for(10, timeout=5)
    assert sorted(hits) == [k for k in range(1000) if k % 100 == 7]
    assert sum(w.fired_count(e) for e in events) == 10
    w.stop()


def test_stop_from_inside_an_action_does_not_deadlock():
    t = Topic("/self_stop", "Int32")
    w = EventWatcher(_FakeNode())
    done = threading.Event()

    def stop_me() -> None:
        w.stop()
        done.set()

    w.add(Event(t), Action(stop_me))
    w.start(subscribe=False)
    w.inject("/self_stop", Int32(data=1))
    assert done.wait(5)
    w.inject("/self_stop", Int32(data=2))  # stopped: ignored
    assert w.fired_count(w.events[0]) == 1


def test_workers_start_on_demand():
    t = Topic("/lazy", "Int32")
    w = EventWatcher(_FakeNode(), max_workers=3)
    gate = threading.Event()
    started = []

    def block(k: int) -> None:
        started.append(k)
        gate.wait(5)

    evs = [Event(t.msg.data == k, name=f"k{k}") for k in range(5)]
    for k, ev in enumerate(evs):
        w.add(ev, Action(block, args=(k,)))
    w.start(subscribe=False)
    assert w._pool.size == 1
    for k in range(5):
        w.inject("/lazy", Int32(data=k))
    assert wait_until(lambda: len(started) == 3)
    assert w._pool.size == 3  # capped at max_workers; the other two wait their turn
    gate.set()
    assert wait_until(lambda: len(started) == 5)
    w.stop()


def test_exact_counts_with_a_reentrant_group_on_a_multithreaded_executor(ros_context):
    from rclpy.callback_groups import ReentrantCallbackGroup
    from rclpy.executors import MultiThreadedExecutor

    a = Topic("/mt_a", "Int32", qos_profile={"depth": 200})
    b = Topic("/mt_b", "Int32", qos_profile={"depth": 200})
    node = Node("mt_watcher", context=ros_context)
    src = Node("mt_src", context=ros_context)
    ex = MultiThreadedExecutor(num_threads=3, context=ros_context)
    ex.add_node(node)
    run = {"on": True}

    def spin() -> None:
        while run["on"]:
            ex.spin_once(timeout_sec=0.05)

    th = threading.Thread(target=spin, daemon=True)
    th.start()
    w = EventWatcher(node, callback_group=ReentrantCallbackGroup())
    every_a, every_b, either = Recorder(), Recorder(), Recorder()
    w.add(Event(a), Action(every_a))
    w.add(Event(b), Action(every_b))
    w.add(Event(Condition.topic(a) | Condition.topic(b)), Action(either))
    w.start()
    try:
        pa = src.create_publisher(Int32, "/mt_a", 200)
        pb = src.create_publisher(Int32, "/mt_b", 200)
        assert wait_until(lambda: pa.get_subscription_count() and pb.get_subscription_count())
        for i in range(40):
            pa.publish(Int32(data=i))
            pb.publish(Int32(data=i))
        assert wait_until(lambda: every_a.n == 40 and every_b.n == 40, timeout=10)
        assert wait_until(lambda: w.trace.total >= 80 + either.n, timeout=5)
        # every message fired its own event exactly once; "either" never reused a message
        assert every_a.n == 40 and every_b.n == 40 and 40 <= either.n <= 80
    finally:
        w.stop()
        run["on"] = False
        th.join(timeout=5)
        ex.shutdown(timeout_sec=1)
        node.destroy_node()
        src.destroy_node()
