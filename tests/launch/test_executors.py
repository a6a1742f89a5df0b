"""ExecutorPool with real rclpy nodes: strategies, errors, guard-condition fallback."""

from __future__ import annotations

import threading
import time

import pytest

from sugarcoat.launch.executors import STRATEGIES, ExecutorPool
from tests.launch.helpers import wait_until

pytestmark = pytest.mark.ros


@pytest.mark.parametrize("strategy", [s for s in STRATEGIES if s != "multi"])
def test_timers_run_and_stop_is_prompt(ros_context, strategy):
    from rclpy.node import Node

    nodes = [Node(f"pool_{strategy.replace('-', '_')}_{i}", context=ros_context)
             for i in range(3)]
    ticks = [0, 0, 0]
    for i, node in enumerate(nodes):
        node.create_timer(0.01, lambda i=i: ticks.__setitem__(i, ticks[i] + 1))
    pool = ExecutorPool(strategy, context=ros_context)
    for node in nodes:
        pool.add(node)
    try:
        assert wait_until(lambda: min(ticks) >= 5, 5.0), ticks
    finally:
        t0 = time.monotonic()
        assert pool.stop()
        assert time.monotonic() - t0 < 1.0
        for node in nodes:
            node.destroy_node()
    assert all(not t.is_alive() for t in threading.enumerate() if t.name.startswith(
        "sugar-spin-pool_"))


def test_exceptions_are_counted_and_loop_survives(ros_context):
    from rclpy.node import Node

    node = Node("pool_raiser", context=ros_context)
    calls = []

    def boom() -> None:
        calls.append(1)
        raise ValueError("boom")

    node.create_timer(0.01, boom)
    seen: list[tuple[str, BaseException]] = []
    pool = ExecutorPool("auto", context=ros_context, on_error=lambda n, e: seen.append((n, e)))
    pool.add(node, "raiser")
    try:
        assert wait_until(lambda: len(calls) >= 5, 5.0)
        assert pool.errors["raiser"] >= 4
        assert seen and seen[0][0] == "raiser" and isinstance(seen[0][1], ValueError)
        assert all(t.is_alive() for t in pool.threads)
    finally:
        pool.stop()
        node.destroy_node()


def test_auto_moves_guard_condition_users_to_single_threaded(ros_context):
    from rclpy.node import Node

    early = Node("pool_guard_early", context=ros_context)
    fired = threading.Event()
    g_early = early.create_guard_condition(fired.set)
    late = Node("pool_guard_late", context=ros_context)
    ticks = []
    late.create_timer(0.01, lambda: ticks.append(1))
    pool = ExecutorPool("auto", context=ros_context)
    pool.add(early)
    pool.add(late)
    try:
        g_early.trigger()
        assert fired.wait(5.0)
        assert wait_until(lambda: len(ticks) >= 3, 5.0)
        # a guard condition added after the node is spun by an EventsExecutor
        late_fired = threading.Event()
        g_late = late.create_guard_condition(late_fired.set)
        loop = next(lp for lp in pool._loops if lp.node is late)
        assert wait_until(lambda: not loop.events, 5.0)  # moved off the EventsExecutor
        g_late.trigger()
        assert late_fired.wait(5.0)
        n = len(ticks)
        assert wait_until(lambda: len(ticks) > n + 3, 5.0)
        assert pool.errors.get("pool_guard_late", 0) == 0
    finally:
        pool.stop()
        early.destroy_node()
        late.destroy_node()
