"""In-process delivery between nodes of one context (real rclpy, real DDS, real processes).

Identity of the received object is the proof that nothing was serialized: a message that
went through DDS arrives as a new object.
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
import threading
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest

import sugarcoat.io.intra_process as intra_process
from sugarcoat.io import GenericCallback, Publisher, Topic
from sugarcoat.io.qos import QoSConfig
from tests.io._helpers import Spinner, wait_for

pytestmark = [pytest.mark.ros]


@pytest.fixture
def ctx(ros_context: Any) -> Iterator[Any]:
    intra_process.enable(ros_context)
    yield ros_context
    intra_process.enable(ros_context, False)


@pytest.fixture
def spinner(ros_context: Any) -> Iterator[Spinner]:
    s = Spinner(ros_context)
    yield s
    s.close()


class Sink:
    """A GenericCallback subscribed on its own node; records every message and thread."""

    def __init__(self, context: Any, name: str, topic: Topic) -> None:
        import rclpy

        self.node = rclpy.create_node(name, context=context)
        self.cb = GenericCallback(topic)
        self.got: list[Any] = []
        self.threads: set[str] = set()
        self._lock = threading.Lock()

        def record(msg: Any) -> None:
            with self._lock:
                self.got.append(msg)
                self.threads.add(threading.current_thread().name)

        self.cb.on_callback_execute(record)
        self.cb.subscribe(self.node)

    def snapshot(self) -> list[Any]:
        with self._lock:
            return list(self.got)


def _source(context: Any, name: str, topic: Topic) -> tuple[Any, Publisher]:
    import rclpy

    node = rclpy.create_node(name, context=context)
    pub = Publisher(topic)
    pub.attach(node)
    return node, pub


def test_a_registered_subscription_is_matched_while_it_is_created(ctx: Any) -> None:
    """What the publish rule relies on: Fast DDS matches endpoints of one participant inside
    the create call, so a registered subscription is always counted already."""
    import rclpy
    from std_msgs.msg import Int32

    node = rclpy.create_node("ipc_match", context=ctx)
    pub = node.create_publisher(Int32, "/ipc_match/t", 10)
    for i in range(20):
        sub = intra_process.subscribe(node, Int32, "/ipc_match/t", lambda _m: None, 10)
        assert pub.get_subscription_count() == 1, i
        intra_process.unsubscribe(node, sub)
        assert pub.get_subscription_count() == 0, i
    sub = intra_process.subscribe(node, Int32, "/ipc_match/u", lambda _m: None, 10)
    for i in range(20):  # the other order: a publisher made after the subscription
        later = node.create_publisher(Int32, "/ipc_match/u", 10)
        assert later.get_subscription_count() == 1, i
        node.destroy_publisher(later)


def test_component_to_component_gets_the_same_object_once(ctx: Any, spinner: Spinner) -> None:
    topic = Topic("/ipc/image", "Image", qos_profile=QoSConfig(depth=100))
    sink = Sink(ctx, "ipc_sink", topic)
    spinner.add(sink.node)
    node, pub = _source(ctx, "ipc_source", topic)
    assert pub.local is not None
    sent = []
    for i in range(40):
        img = np.full((48, 64, 3), i, dtype=np.uint8)
        sent.append(pub.publish(img))  # built from Python data: handed over as it is
    assert wait_for(lambda: len(sink.snapshot()) >= 40, timeout=10.0)
    got = sink.snapshot()
    assert len(got) == 40
    assert all(g is s for g, s in zip(got, sent, strict=True))  # same objects, in order
    assert pub.local.in_process == 40 and pub.local.via_dds == 0
    assert sink.threads == {"spin-0"}  # the subscriber's executor thread, not ours
    assert int(sink.cb.get_output()[0, 0, 0]) == 39


def test_a_ready_message_is_copied_once_for_every_local_subscriber(
        ctx: Any, spinner: Spinner) -> None:
    from std_msgs.msg import Int32

    topic = Topic("/ipc/ready", "Int32")
    a, b = Sink(ctx, "ipc_ready_a", topic), Sink(ctx, "ipc_ready_b", topic)
    spinner.add(a.node)
    spinner.add(b.node)
    node, pub = _source(ctx, "ipc_ready_src", topic)
    msg = Int32()
    for i in range(10):
        msg.data = i  # the caller reuses its message: the subscribers must not see that
        pub.publish(msg)
    assert wait_for(lambda: len(a.snapshot()) == 10 and len(b.snapshot()) == 10, timeout=10.0)
    ga, gb = a.snapshot(), b.snapshot()
    assert [m.data for m in ga] == list(range(10)) == [m.data for m in gb]
    assert all(x is y and x is not msg for x, y in zip(ga, gb, strict=True))
    assert pub.local.in_process == 10


def test_keep_last_depth_drops_the_oldest_when_the_subscriber_lags(
        ctx: Any, spinner: Spinner) -> None:
    topic = Topic("/ipc/depth", "Int32", qos_profile=QoSConfig(depth=3))
    sink = Sink(ctx, "ipc_depth_sink", topic)
    ex = spinner.add(sink.node, spin=False)  # its executor does not run yet
    node, pub = _source(ctx, "ipc_depth_src", topic)
    sent = [pub.publish(i) for i in range(10)]
    assert pub.local.in_process == 10
    spinner.spin(ex)
    assert wait_for(lambda: len(sink.snapshot()) >= 3, timeout=10.0)
    assert not wait_for(lambda: len(sink.snapshot()) > 3, timeout=0.3)
    got = sink.snapshot()
    assert [m.data for m in got] == [7, 8, 9] and got[0] is sent[7]


def test_opt_out_keeps_dds(ros_context: Any, spinner: Spinner) -> None:
    topic = Topic("/ipc/off", "Int32")
    sink = Sink(ros_context, "ipc_off_sink", topic)
    spinner.add(sink.node)
    node, pub = _source(ros_context, "ipc_off_src", topic)
    assert pub.local is None
    sent = []
    assert wait_for(lambda: sink.snapshot() != [],
                    on_retry=lambda: sent.append(pub.publish(0)), timeout=10.0)
    assert all(all(g is not s for s in sent) for g in sink.snapshot())  # new objects


def test_transient_local_and_incompatible_qos_stay_on_dds(ctx: Any, spinner: Spinner) -> None:
    latched = Topic("/ipc/latched", "Int32", qos_profile=QoSConfig(durability="transient_local"))
    sink = Sink(ctx, "ipc_latched_sink", latched)
    spinner.add(sink.node)
    node, pub = _source(ctx, "ipc_latched_src", latched)
    assert pub.local is not None and not pub.local.eligible  # late joiners need DDS history
    assert wait_for(lambda: sink.snapshot() != [], timeout=10.0,
                    on_retry=lambda: pub.publish(1))
    assert pub.local.in_process == 0 and pub.local.via_dds >= 1
    best = Topic("/ipc/best", "Int32", qos_profile=QoSConfig(reliability="best_effort"))
    strict = Sink(ctx, "ipc_strict_sink", attr_evolve(best, reliability="reliable"))
    spinner.add(strict.node)
    _n, bpub = _source(ctx, "ipc_best_src", best)
    for i in range(5):
        bpub.publish(i)
    # never matched by DDS (best effort offered, reliable requested): nothing, and no
    # in-process shortcut around that either
    assert bpub.local.in_process == 0
    assert not wait_for(lambda: strict.snapshot() != [], timeout=0.3)


def attr_evolve(topic: Topic, **qos: Any) -> Topic:
    import attrs

    return attrs.evolve(topic, qos_profile=attrs.evolve(topic.qos_profile, **qos))


OUTSIDE = textwrap.dedent(
    """
    import json, sys, time
    import rclpy
    from rclpy.qos import QoSProfile
    from std_msgs.msg import Int32
    rclpy.init()
    node = rclpy.create_node("ipc_outside")
    got = []
    node.create_subscription(Int32, "/ipc/shared", lambda m: got.append(m.data),
                             QoSProfile(depth=1000))
    n = int(sys.argv[1])
    print("ready", flush=True)
    deadline = time.monotonic() + 30
    while len(got) < n and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.05)
    print(json.dumps(got), flush=True)
    node.destroy_node()
    rclpy.try_shutdown()
    """
)


def test_outside_subscriber_gets_every_message_and_local_ones_get_each_once(
        ctx: Any, spinner: Spinner) -> None:
    topic = Topic("/ipc/shared", "Int32", qos_profile=QoSConfig(depth=1000))
    sink = Sink(ctx, "ipc_shared_sink", topic)
    spinner.add(sink.node)
    node, pub = _source(ctx, "ipc_shared_src", topic)
    n = 60
    child = subprocess.Popen([sys.executable, "-c", OUTSIDE, str(n)],  # noqa: S603
                             stdout=subprocess.PIPE, text=True)
    try:
        assert child.stdout is not None and child.stdout.readline().strip() == "ready"
        assert wait_for(lambda: pub.publisher.get_subscription_count() == 2, timeout=20.0)
        sent = [pub.publish(i) for i in range(n)]
        out, _ = child.communicate(timeout=40)
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
    assert json.loads(out.strip().splitlines()[-1]) == list(range(n))
    assert pub.local.via_dds == n and pub.local.in_process == 0
    assert wait_for(lambda: len(sink.snapshot()) >= n, timeout=10.0)
    assert not wait_for(lambda: len(sink.snapshot()) > n, timeout=0.3)
    got = sink.snapshot()
    assert [m.data for m in got] == list(range(n))  # each exactly once, through DDS
    assert all(g is not s for g, s in zip(got, sent, strict=True))
    # the outside subscriber left (its participant said goodbye): in-process again
    assert wait_for(lambda: pub.publisher.get_subscription_count() == 1, timeout=20.0)
    again = [pub.publish(n + i) for i in range(5)]
    assert wait_for(lambda: len(sink.snapshot()) >= n + 5, timeout=10.0)
    assert all(g is s for g, s in zip(sink.snapshot()[n:], again, strict=True))
    assert pub.local.in_process == 5


def test_a_destroyed_subscriber_is_never_counted(ctx: Any, spinner: Spinner) -> None:
    """destroy_node() without unsubscribe: the registry notices the dead subscription, so
    an outside subscriber can never be mistaken for it."""
    topic = Topic("/ipc/gone", "Int32")
    sink = Sink(ctx, "ipc_gone_sink", topic)
    spinner.add(sink.node)
    node, pub = _source(ctx, "ipc_gone_src", topic)
    pub.publish(1)
    assert pub.local.in_process == 1
    sink.node.destroy_node()
    pub.publish(2)
    assert pub.local.in_process == 1 and pub.local.via_dds == 1
    reg = intra_process.registry_of(ctx)
    assert reg is not None and reg.subscriptions(pub.local.key) == ()


def test_switching_paths_keeps_order_and_delivers_each_once(ctx: Any, spinner: Spinner) -> None:
    """An outside subscriber (another context: another participant) comes and goes 10
    times while messages flow: every message arrives once, in order, on both paths."""
    import rclpy
    from rclpy.context import Context
    from std_msgs.msg import Int32

    other_ctx = Context()
    rclpy.init(context=other_ctx)
    try:
        other = rclpy.create_node("ipc_toggle_other", context=other_ctx)
        topic = Topic("/ipc/toggle", "Int32", qos_profile=QoSConfig(depth=1000))
        sink = Sink(ctx, "ipc_toggle_sink", topic)
        spinner.add(sink.node)
        node, pub = _source(ctx, "ipc_toggle_src", topic)
        stop = threading.Event()
        sent = [0]

        def publish() -> None:
            while not stop.is_set():
                pub.publish(sent[0])
                sent[0] += 1
                if sent[0] % 5 == 0:
                    stop.wait(0.0005)

        t = threading.Thread(target=publish, daemon=True)
        t.start()
        try:
            for _ in range(10):
                before = pub.local.via_dds
                s = other.create_subscription(Int32, "/ipc/toggle", lambda _m: None, 10)
                assert wait_for(lambda b=before: pub.local.via_dds > b + 20, timeout=10.0)
                before = pub.local.in_process
                other.destroy_subscription(s)
                assert wait_for(lambda b=before: pub.local.in_process > b + 20, timeout=10.0)
        finally:
            stop.set()
            t.join(timeout=5.0)
        n = sent[0]
        assert wait_for(lambda: len(sink.snapshot()) >= n, timeout=10.0)
        got = [m.data for m in sink.snapshot()]
        assert got == list(range(n))
    finally:
        other_ctx.try_shutdown()


def test_a_node_moved_to_another_executor_still_gets_its_queue(
        ctx: Any, spinner: Spinner) -> None:
    """threads mode moves a node the EventsExecutor refuses to a SingleThreadedExecutor:
    a drain task left on the old executor must not stall the subscription."""
    from rclpy.executors import SingleThreadedExecutor

    topic = Topic("/ipc/moved", "Int32")
    sink = Sink(ctx, "ipc_moved_sink", topic)
    old = spinner.add(sink.node, spin=False)  # never spun: its task never runs
    node, pub = _source(ctx, "ipc_moved_src", topic)
    first = pub.publish(1)
    assert pub.local.in_process == 1
    old.remove_node(sink.node)
    old.shutdown(timeout_sec=0.5)
    new = SingleThreadedExecutor(context=ctx)
    new.add_node(sink.node)
    spinner.executors.append(new)
    spinner.spin(new)
    second = pub.publish(2)
    assert wait_for(lambda: len(sink.snapshot()) == 2, timeout=10.0)
    assert sink.snapshot() == [first, second] and pub.local.in_process == 2
