"""P2: the Monitor's cost per message with 10, 100 and 1,000 events spread over 100 topics.

A real :class:`~sugarcoat.core.monitor.Monitor` node, spun as the Launcher spins it, watches
``N`` events, event ``i`` reading topic ``i % 100`` (``std_msgs/Float32``): a mix of
``data > t`` / ``data < t`` (on_change) and ``t1 <= data < t2`` (keep_event_delay) conditions,
each with an inline action. Two measures per case:

- **cost per message (the goal)**: a child process publishes 200 msg/s round-robin over the
  watched topics (each topic ramps 0..99 and wraps: an event fires about once per 100 of
  its messages); the CPU time
  of the Monitor's process per received message, in 1 s windows (rclpy take,
  deserialisation, the callback, blackboard and evaluations, firings);
- the watcher's hot path alone: each call of :meth:`EventWatcher.inject` (what the
  subscription callback calls once rclpy has deserialised the message) timed, in-process.

Baseline in the same run: the 10-event case. Goal: cost per message at 1,000 events ≤ 1.5×
the 10-event case; the ratio printed is median(1,000) / median(10) of the CPU per message.

    python -m bench.p2_monitor_cost [--quick]
"""

from __future__ import annotations

import threading
import time
from typing import Any

from bench.common import BenchResult, as_dict, emit, isolate_ros, parse_args, stats

__all__ = ["build_events", "measure_inject", "main"]

N_TOPICS = 100


def build_events(n_events: int, topics: list[Any], counter: list[int]) -> dict[Any, Any]:
    """``{Event: Action}`` for ``n_events`` events spread over ``topics``."""
    from sugarcoat.core import Action, Event

    lock = threading.Lock()

    def fired() -> bool:
        with lock:
            counter[0] += 1
        return True

    out: dict[Any, Any] = {}
    for i in range(n_events):
        t = topics[i % len(topics)]
        k = i % 3
        thr = float(10 + (i * 7) % 80)
        if k == 0:
            ev = Event(t.msg.data > thr, on_change=True, name=f"p2_gt_{i}")
        elif k == 1:
            ev = Event(t.msg.data < thr, on_change=True, name=f"p2_lt_{i}")
        else:
            ev = Event((t.msg.data >= thr) & (t.msg.data < thr + 5.0), keep_event_delay=0.5,
                       name=f"p2_band_{i}")
        out[ev] = Action(fired)
    return out


def measure_inject(watcher: Any, topic_names: list[str], n_msgs: int) -> list[float]:
    """Per-call time (s) of ``watcher.inject`` for ``n_msgs`` messages round-robin."""
    from std_msgs.msg import Float32

    msgs = [Float32(data=float(v)) for v in range(100)]
    n_t = len(topic_names)
    out = [0.0] * n_msgs
    pc = time.perf_counter
    inject = watcher.inject
    for j in range(n_msgs):
        name = topic_names[j % n_t]
        msg = msgs[(j // n_t) % 100]
        t0 = pc()
        inject(name, msg)
        out[j] = pc() - t0
    return out


_PUBLISHER = r"""
import sys, time, json
import rclpy
from rclpy.node import Node
from std_msgs.msg import Float32
names, rate, duration = json.loads(sys.argv[1])
rclpy.init()
node = Node("p2_publisher")
pubs = [node.create_publisher(Float32, n, 10) for n in names]
deadline = time.monotonic() + 20.0
while any(p.get_subscription_count() < 1 for p in pubs) and time.monotonic() < deadline:
    time.sleep(0.02)
print("ready", flush=True)
period, nxt, j, end = 1.0 / rate, time.perf_counter(), 0, time.monotonic() + duration
while time.monotonic() < end:
    nxt += period
    left = nxt - time.perf_counter()
    if left > 0:
        time.sleep(left)
    pubs[j % len(pubs)].publish(Float32(data=float((j // len(pubs)) % 100)))
    j += 1
print("sent", j, flush=True)
node.destroy_node()
rclpy.shutdown()
"""


def _cpu_windows(watcher: Any, names: list[str], rate: float, windows: int,
                 notes: list[str], label: str) -> tuple[list[float], bool]:
    """Per-message CPU (s) of this process, one value per 1 s window, DDS traffic from a
    child publishing ``rate`` msg/s round-robin on ``names``."""
    import json
    import subprocess
    import sys

    received = [0]
    inner = watcher.inject

    def counting(topic_name: str, msg: Any, now: float | None = None) -> None:
        received[0] += 1
        inner(topic_name, msg, now)

    watcher.inject = counting  # the subscription callbacks look it up per message
    duration = windows + 1.5
    proc = subprocess.Popen(  # noqa: S603
        [sys.executable, "-c", _PUBLISHER, json.dumps([names, rate, duration])],
        stdout=subprocess.PIPE, text=True)
    out: list[float] = []
    ok = True
    try:
        line = proc.stdout.readline() if proc.stdout else ""
        if not line.startswith("ready"):
            notes.append(f"{label}: publisher not ready: {line!r}")
            return out, False
        time.sleep(0.5)  # warm-up, not a synchronisation
        c0, n0 = time.process_time(), received[0]
        for _ in range(windows):
            time.sleep(1.0)  # measurement window
            c1, n1 = time.process_time(), received[0]
            if n1 > n0:
                out.append((c1 - c0) / (n1 - n0))
            c0, n0 = c1, n1
        rest = proc.communicate(timeout=10)[0]
        sent = int(rest.split()[-1]) if rest.strip() else 0
        time.sleep(0.2)
        if received[0] < 0.98 * sent or not out:
            ok = False
            notes.append(f"{label}: received {received[0]} of {sent} messages")
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        watcher.inject = inner
    return out, ok


def _one_case(ctx: Any, n_events: int, n_msgs: int, rate: float, windows: int,
              notes: list[str]) -> tuple[list[float], list[float], bool]:
    from sugarcoat.core.monitor import Monitor
    from sugarcoat.io import Topic
    from sugarcoat.launch.executors import ExecutorPool

    topics = [Topic(f"/p2/t{i}", "Float32") for i in range(N_TOPICS)]
    counter = [0]
    events = build_events(n_events, topics, counter)
    watched = sorted({t.name for ev in events for t in ev.topics()},
                     key=lambda n: int(n.rsplit("t", 1)[1]))
    mon = Monitor(node_name=f"p2_monitor_{n_events}", events_actions=events, context=ctx)
    pool = ExecutorPool("auto", context=ctx)
    pool.add(mon)
    ok = True
    try:
        cpu, good = _cpu_windows(mon.watcher, watched, rate, windows, notes,
                                 f"{n_events} events")
        ok = ok and good
        dds_fired = counter[0]
        if dds_fired == 0:
            ok = False
            notes.append(f"{n_events} events: nothing fired from DDS messages")
        measure_inject(mon.watcher, watched, min(2000, n_msgs))  # warm-up
        fired0 = sum(mon.watcher.fired_count(ev) for ev in events)
        samples = measure_inject(mon.watcher, watched, n_msgs)
        fired = sum(mon.watcher.fired_count(ev) for ev in events) - fired0
        never = [ev.name for ev in events
                 if mon.watcher.fired_count(ev) == 0 and "band" not in ev.name]
        if never:
            ok = False
            notes.append(f"{n_events} events: {len(never)} threshold events never fired")
        notes.append(f"{n_events:5d} events on {len(watched)} topics: {dds_fired} firings "
                     f"from DDS, {fired} in {n_msgs} injected messages")
    finally:
        pool.stop()
        mon.watcher.stop()
        mon.destroy_node()
    return cpu, samples, ok


def main(argv: list[str] | None = None) -> int:
    args = parse_args(__doc__ or "", argv)
    isolate_ros()
    n_msgs = 10_000 if args.quick else 50_000
    rounds, windows = (1, 4) if args.quick else (2, 10)
    rate = 200.0  # msg/s in total: ≤ 20 Hz per subscription

    import rclpy
    from rclpy.context import Context
    from rclpy.signals import SignalHandlerOptions

    ctx = Context()
    rclpy.init(context=ctx, signal_handler_options=SignalHandlerOptions.NO)
    notes: list[str] = []
    ok = True
    cases = (10, 100, 1000)
    samples: dict[int, list[float]] = {n: [] for n in cases}
    cpu: dict[int, list[float]] = {n: [] for n in cases}
    try:
        for r in range(rounds):
            for n in cases if r % 2 == 0 else tuple(reversed(cases)):
                c, s, good = _one_case(ctx, n, n_msgs, rate, windows,
                                       notes if r == 0 else [])
                ok = ok and good
                samples[n].extend(s)
                cpu[n].extend(c)
    finally:
        ctx.try_shutdown()

    st = {n: stats(cpu[n]) for n in cases}
    inj = {n: stats(samples[n]) for n in cases}
    ratio = st[1000].median / st[10].median
    for n in cases:
        s, i = st[n].scaled(1e6), inj[n].scaled(1e6)
        notes.append(f"{n:5d} events: CPU per DDS message median {s.median:.1f} µs "
                     f"({st[n].median / st[10].median:.2f}×); watcher.inject alone median "
                     f"{i.median:.2f} µs, p99 {i.p99:.2f} µs "
                     f"({inj[n].median / inj[10].median:.2f}×)")
    res = BenchResult(
        id="P2", what="Monitor cost per message, 10 → 1,000 events over 100 topics",
        command="python -m bench.p2_monitor_cost" + (" --quick" if args.quick else ""),
        unit="µs", ours=as_dict(st[1000], 1e6), baseline=as_dict(st[10], 1e6), ratio=ratio,
        goal="≤ 1.5× from 10 to 1,000 events", met=ratio <= 1.5, correct=ok, notes=notes,
        quick=args.quick,
        extra={f"cpu_{n}": as_dict(st[n], 1e6) for n in cases}
        | {f"inject_{n}": as_dict(inj[n], 1e6) for n in cases}
        | {"inject_ratio": inj[1000].median / inj[10].median, "rate_hz": rate},
    )
    return emit(res, save=not args.no_save)


if __name__ == "__main__":
    raise SystemExit(main())
