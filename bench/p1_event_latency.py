"""P1: event latency in threads mode, publish → first line of the action body.

Messages are ``std_msgs/Float64`` carrying ``time.perf_counter()`` at publish, sent from
the main thread at ``RATE`` Hz. Measured in one process, in interleaved rounds:

- baseline: raw rclpy publish → subscription callback, the subscribing node spun by a
  ``SingleThreadedExecutor`` and (separately) by rclpy's ``EventsExecutor``; the faster
  (lower median) is the baseline;
- ``component``: an Event on every message of a topic whose action is a component's
  ``@component_action`` hosted by the component (``add_event_actions``), the message's
  ``data`` passed as a live value; the component runs under :class:`Launcher` (threads);
- ``monitor``: the same Event with an inline action (a plain function) run by the Monitor.

Goal: p50 ≤ 1.5×, p99 ≤ 2× the baseline, for the faster of the two sugarcoat paths.
The ratio printed is p50(ours) / p50(baseline).

    python -m bench.p1_event_latency [--quick]
"""

from __future__ import annotations

import threading
import time
from typing import Any

from bench.common import BenchResult, as_dict, emit, isolate_ros, parse_args, stats

__all__ = ["main"]

RATE = 100.0  # Hz: well under the ~200 Hz a single subscription takes safely here
#: history depth of every path, baseline and ours alike: deeper than a round, so a stall of
#: the loaded machine delays messages (seen in p99) instead of dropping them (KEEP_LAST 10
#: lost 5 of 150 on the raw single-threaded path once, and the run said WRONG RESULTS)
DEPTH = 1000


class _Collector:
    """Latency samples of one path with a 'wait for n' condition."""

    def __init__(self) -> None:
        self.samples: list[float] = []
        self.cond = threading.Condition()

    def add(self, sent: float) -> bool:
        dt = time.perf_counter() - sent
        with self.cond:
            self.samples.append(dt)
            self.cond.notify_all()
        return True

    def wait(self, n: int, timeout: float) -> bool:
        with self.cond:
            return self.cond.wait_for(lambda: len(self.samples) >= n, timeout)


def _wait_matched(pub: Any, timeout: float = 10.0) -> bool:
    deadline = time.monotonic() + timeout
    while pub.get_subscription_count() < 1:
        if time.monotonic() > deadline:
            return False
        time.sleep(0.01)
    return True


def _spin_loop(executor: Any, stop: threading.Event) -> None:
    while not stop.is_set():
        executor.spin_once(timeout_sec=0.25)


def _send(pub: Any, n: int, samples: list[float], timeout: float = 5.0) -> list[float]:
    """Publish ``n`` messages at RATE; return the new samples (waits for them)."""
    from std_msgs.msg import Float64

    start = len(samples)
    period = 1.0 / RATE
    nxt = time.perf_counter()
    for _ in range(n):
        nxt += period
        while True:
            left = nxt - time.perf_counter()
            if left <= 0:
                break
            time.sleep(left)
        pub.publish(Float64(data=time.perf_counter()))
    deadline = time.monotonic() + timeout
    while len(samples) < start + n and time.monotonic() < deadline:
        time.sleep(0.005)
    return samples[start:]


def main(argv: list[str] | None = None) -> int:
    args = parse_args(__doc__ or "", argv)
    isolate_ros()
    rounds, per_round = (2, 150) if args.quick else (6, 500)
    warmup = 20

    import rclpy
    from rclpy.context import Context
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.experimental import EventsExecutor
    from rclpy.node import Node
    from rclpy.signals import SignalHandlerOptions
    from std_msgs.msg import Float64

    from bench._components import LatencySink
    from sugarcoat.core import Action, Event
    from sugarcoat.io import Topic
    from sugarcoat.launch import Launcher

    ctx = Context()
    rclpy.init(context=ctx, signal_handler_options=SignalHandlerOptions.NO)
    launcher = None
    spinners: list[tuple[Any, threading.Thread]] = []
    nodes: list[Any] = []
    ok = True
    notes: list[str] = []
    stop = threading.Event()
    try:
        pub_node = Node("p1_pub", context=ctx)
        nodes.append(pub_node)

        # --- raw rclpy baselines: one subscriber node per executor kind --------------
        base: dict[str, _Collector] = {}
        base_pubs: dict[str, Any] = {}
        for kind, cls in (("single", SingleThreadedExecutor), ("events", EventsExecutor)):
            col = _Collector()
            node = Node(f"p1_raw_{kind}", context=ctx)
            node.create_subscription(Float64, f"/p1/raw_{kind}",
                                     lambda m, c=col: c.add(m.data), DEPTH)
            ex = cls(context=ctx)
            ex.add_node(node)
            # spin_once loop, as ExecutorPool does: EventsExecutor.spin() (rclpy 7.1.6)
            # busy-spins holding the GIL and starves every other thread
            th = threading.Thread(target=_spin_loop, args=(ex, stop), name=f"p1-{kind}",
                                  daemon=True)
            th.start()
            spinners.append((ex, th))
            nodes.append(node)
            base[kind] = col
            base_pubs[kind] = pub_node.create_publisher(Float64, f"/p1/raw_{kind}", DEPTH)

        # --- sugarcoat: hosted component action, and a Monitor inline action ---------
        t_comp = Topic("/p1/component", "Float64", qos_profile={"depth": DEPTH})
        t_mon = Topic("/p1/monitor", "Float64", qos_profile={"depth": DEPTH})
        sink = LatencySink("p1_sink", context=ctx)
        sink.add_event_actions(Event(t_comp, name="p1_component"),
                               [Action(sink.on_sample, kwargs={"sent": t_comp.msg.data})])
        mon = _Collector()
        launcher = Launcher(activation_timeout=20.0, name="p1")
        launcher.add_pkg([sink], events_actions={
            Event(t_mon, name="p1_monitor"): Action(mon.add, kwargs={"sent": t_mon.msg.data}),
        })
        launcher.start()
        states = {n: i.lifecycle_state for n, i in launcher.status().items()}
        if set(states.values()) != {"active"}:
            ok = False
            notes.append(f"components not ACTIVE: {states}")
        ours_pubs = {"component": pub_node.create_publisher(Float64, "/p1/component", DEPTH),
                     "monitor": pub_node.create_publisher(Float64, "/p1/monitor", DEPTH)}
        ours_samples = {"component": sink.samples, "monitor": mon.samples}
        for pub in list(base_pubs.values()) + list(ours_pubs.values()):
            if not _wait_matched(pub):
                ok = False
                notes.append(f"no subscriber on {pub.topic_name}")

        paths = {**{k: (base_pubs[k], base[k].samples) for k in base},
                 **{k: (ours_pubs[k], ours_samples[k]) for k in ours_pubs}}
        results: dict[str, list[float]] = {k: [] for k in paths}
        for pub, samples in paths.values():  # warm-up, discarded
            _send(pub, warmup, samples)
        for r in range(rounds):
            order = list(paths) if r % 2 == 0 else list(reversed(paths))
            for key in order:
                pub, samples = paths[key]
                got = _send(pub, per_round, samples)
                if len(got) < per_round:
                    ok = False
                    notes.append(f"{key}: round {r} got {len(got)}/{per_round} messages")
                results[key].extend(got)
    finally:
        if launcher is not None:
            launcher.stop()
        stop.set()
        for ex, th in spinners:
            th.join(timeout=2.0)
            ex.shutdown(timeout_sec=1.0)
        for node in nodes:
            try:
                node.destroy_node()
            except Exception:  # noqa: S110
                pass
        ctx.try_shutdown()

    st = {k: stats(v) for k, v in results.items()} if ok or all(results.values()) else {}
    if not st or not all(s.n for s in st.values()):
        res = BenchResult(id="P1", what="event latency, threads mode", command="", unit="ms",
                          ours={}, baseline=None, ratio=float("nan"), goal="", met=False,
                          correct=False, notes=notes, quick=args.quick)
        return emit(res, save=not args.no_save)
    base_key = min(("single", "events"), key=lambda k: st[k].median)
    ours_key = min(("component", "monitor"), key=lambda k: st[k].median)
    b, o = st[base_key], st[ours_key]
    r50, r99 = o.median / b.median, o.p99 / b.p99
    for k in ("single", "events", "component", "monitor"):
        s = st[k].scaled(1e3)
        notes.append(f"{k:9s} n={s.n} min {s.min:.3f} ms, median {s.median:.3f} ms, "
                     f"p99 {s.p99:.3f} ms")
    other = "monitor" if ours_key == "component" else "component"
    notes.append(f"baseline = raw rclpy {base_key} executor; ours = {ours_key} path; "
                 f"p50 ratio {r50:.2f}, p99 ratio {r99:.2f}; {other} path p50 ratio "
                 f"{st[other].median / b.median:.2f}, p99 ratio {st[other].p99 / b.p99:.2f}")
    res = BenchResult(
        id="P1", what="event latency, threads mode: publish → first line of the action",
        command="python -m bench.p1_event_latency" + (" --quick" if args.quick else ""),
        unit="ms", ours=as_dict(o, 1e3), baseline=as_dict(b, 1e3), ratio=r50,
        goal="p50 ≤ 1.5×, p99 ≤ 2× raw rclpy (faster executor)",
        met=r50 <= 1.5 and r99 <= 2.0, correct=ok, notes=notes, quick=args.quick,
        extra={k: as_dict(v, 1e3) for k, v in st.items()} | {
            "baseline_path": base_key, "ours_path": ours_key, "p99_ratio": r99,
            "rate_hz": RATE},
    )
    return emit(res, save=not args.no_save)


if __name__ == "__main__":
    raise SystemExit(main())
