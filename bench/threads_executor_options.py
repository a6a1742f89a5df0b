"""Which executor layout should threads mode use? ``python -m bench.threads_executor_options``.

For each strategy of :class:`sugarcoat.launch.executors.ExecutorPool` (one
SingleThreadedExecutor per node in its own thread, one shared SingleThreadedExecutor,
one MultiThreadedExecutor, rclpy's experimental EventsExecutor per node) it measures, in
one process:

- ``rate``: ``pairs`` publisher/subscriber node pairs, each publisher on a timer at ``hz``,
  for ``duration`` s: the fraction of messages received and the latency median / p99
  (Float64 carrying the send time);
- ``idle``: CPU (% of one core) of 20 nodes each with a 4 Hz heartbeat timer;
- ``spin-up``: time to add 50 nodes to the pool and stop it again.

``--quick`` shortens every run. Prints one table row per strategy.
"""

from __future__ import annotations

import argparse
import statistics
import time
from typing import Any

__all__ = ["main", "measure"]


def _rate(strategy: str, ctx: Any, pairs: int, hz: float, duration: float) -> tuple[float, ...]:
    from rclpy.node import Node
    from std_msgs.msg import Float64

    from sugarcoat.launch.executors import ExecutorPool

    lat: list[float] = []
    sent = [0]
    nodes = []
    pool = ExecutorPool(strategy, context=ctx, spin_timeout=0.5)
    for i in range(pairs):
        pub_node = Node(f"bench_pub_{i}", context=ctx)
        sub_node = Node(f"bench_sub_{i}", context=ctx)
        pub = pub_node.create_publisher(Float64, f"bench_{i}", 100)

        def tick(p: Any = pub) -> None:
            msg = Float64()
            msg.data = time.perf_counter()
            p.publish(msg)
            sent[0] += 1

        def rx(msg: Any) -> None:
            lat.append(time.perf_counter() - msg.data)

        sub_node.create_subscription(Float64, f"bench_{i}", rx, 100)
        nodes += [pub_node, sub_node]
        pool.add(sub_node)
        pool.add(pub_node)
        deadline = time.monotonic() + 5.0
        while pub.get_subscription_count() < 1 and time.monotonic() < deadline:
            time.sleep(0.01)
        pub_node.create_timer(1.0 / hz, tick)
    time.sleep(duration)  # the measurement window itself, not a synchronisation
    total = sent[0]
    time.sleep(0.2)  # let in-flight messages land
    pool.stop()
    for n in nodes:
        n.destroy_node()
    if not lat:
        return (0.0, float("nan"), float("nan"))
    lat.sort()
    return (
        min(1.0, len(lat) / max(1, total)),
        statistics.median(lat) * 1e3,
        lat[int(0.99 * (len(lat) - 1))] * 1e3,
    )


def _idle(strategy: str, ctx: Any, n: int, duration: float) -> float:
    from rclpy.node import Node
    from std_msgs.msg import Float64

    from sugarcoat.launch.executors import ExecutorPool

    pool = ExecutorPool(strategy, context=ctx, spin_timeout=1.0)
    nodes = []
    for i in range(n):
        node = Node(f"bench_idle_{i}", context=ctx)
        pub = node.create_publisher(Float64, f"bench_idle_{i}/status", 1)
        node.create_timer(0.25, lambda p=pub: p.publish(Float64()))
        nodes.append(node)
        pool.add(node)
    time.sleep(0.5)
    c0, t0 = time.process_time(), time.monotonic()
    time.sleep(duration)  # measurement window
    cpu = (time.process_time() - c0) / (time.monotonic() - t0) * 100.0
    pool.stop()
    for node in nodes:
        node.destroy_node()
    return cpu


def _spinup(strategy: str, ctx: Any, n: int) -> float:
    from rclpy.node import Node

    from sugarcoat.launch.executors import ExecutorPool

    nodes = [Node(f"bench_up_{i}", context=ctx) for i in range(n)]
    t0 = time.perf_counter()
    pool = ExecutorPool(strategy, context=ctx)
    for node in nodes:
        pool.add(node)
    pool.stop()
    dt = time.perf_counter() - t0
    for node in nodes:
        node.destroy_node()
    return dt * 1e3


def measure(strategy: str, quick: bool = False) -> dict[str, float]:
    """All measurements for one strategy, in a fresh context."""
    import rclpy
    from rclpy.context import Context

    ctx = Context()
    rclpy.init(context=ctx)
    try:
        dur = 1.0 if quick else 3.0
        out: dict[str, float] = {}
        for hz in (200.0, 1000.0):
            recv, med, p99 = _rate(strategy, ctx, pairs=3, hz=hz, duration=dur)
            out[f"recv@{int(hz)}"] = recv
            out[f"med@{int(hz)}"] = med
            out[f"p99@{int(hz)}"] = p99
        out["idle20_cpu%"] = _idle(strategy, ctx, 20, dur * 2)
        out["spinup50_ms"] = _spinup(strategy, ctx, 50)
        return out
    finally:
        ctx.try_shutdown()


def main(argv: list[str] | None = None) -> None:
    """Run the comparison and print a table."""
    from sugarcoat.launch.executors import STRATEGIES

    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--strategy", action="append", choices=STRATEGIES)
    args = parser.parse_args(argv)
    rows = []
    for strategy in args.strategy or list(STRATEGIES):
        rows.append((strategy, measure(strategy, args.quick)))
        print(strategy, {k: round(v, 3) for k, v in rows[-1][1].items()}, flush=True)
    keys = list(rows[0][1])
    print("| strategy | " + " | ".join(keys) + " |")
    print("|---" * (len(keys) + 1) + "|")
    for strategy, vals in rows:
        print(f"| {strategy} | " + " | ".join(f"{vals[k]:.3g}" for k in keys) + " |")


if __name__ == "__main__":
    main()
