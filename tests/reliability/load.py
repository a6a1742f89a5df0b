"""Load: N topics at R Hz into one Monitor with many events; nothing may be missed.

``python -m tests.reliability.load --duration 60`` (defaults: 20 topics × 100 Hz, 200
events, threads mode) writes a system file, starts ``sugar run --trace FILE`` as a
subprocess, publishes from this process (its own ROS node), then compares, per on-any
event, the messages published on its topic with the firings the trace file recorded, and
fits a slope to the ``sugar run`` process's VmRSS (sampled from /proc once a second).

The events: on each topic ``on_any_per_topic`` on-any events (``when: tK``: every
message fires them) and the rest field events that never fire (``when: tK.data < -1``:
evaluated on every message, firing never), so ``events`` = topics × (on-any + field).
Each event's action is a ``log`` at debug level (below the logger's level: the cost
measured is the engine's, not the console's).

Prints one JSON object (the figures) on stdout; exit 0 when no firing was missed or
duplicated.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections import Counter
from pathlib import Path
from typing import Any

from tests.reliability.procs import (
    SUGAR,
    children_of,
    kill_tree,
    rss_kb,
    wait_until,
)

__all__ = ["write_system", "run_load", "main"]


def write_system(path: Path, topics: int, on_any_per_topic: int, field_per_topic: int,
                 depth: int = 1000, mode: str = "threads") -> dict[str, list[str]]:
    """Write the load system; returns ``{topic_name: [on-any event names]}``."""
    lines = [
        "version: 1", "name: load_test", "launch:", f"  mode: {mode}",
        "  activation_timeout: 30.0", "topics:",
    ]
    for k in range(topics):
        lines.append(f"  t{k}: {{name: /load/t{k}, type: Int32, qos: {{depth: {depth}}}}}")
    lines += [
        "components:",
        "  idle:",
        "    type: demo.flaky",
        "    config: {loop_rate: 1.0, fail_after: 0.0}",
        "events:",
    ]
    on_any: dict[str, list[str]] = {}
    for k in range(topics):
        names = on_any.setdefault(f"/load/t{k}", [])
        for j in range(on_any_per_topic):
            name = f"any_{k}_{j}"
            names.append(name)
            lines += [f"  {name}:", f"    when: t{k}",
                      "    do: {action: log, level: debug, msg: 'x'}"]
        for j in range(field_per_topic):
            lines += [f"  never_{k}_{j}:", f"    when: t{k}.data < -1",
                      "    do: {action: log, level: debug, msg: 'y'}"]
    path.write_text("\n".join(lines) + "\n")
    return on_any


class _Publisher:
    """A node publishing Int32 sequence numbers on every topic at a fixed rate."""

    def __init__(self, topic_names: list[str], depth: int) -> None:
        import rclpy
        from rclpy.context import Context
        from rclpy.qos import QoSProfile, QoSReliabilityPolicy
        from std_msgs.msg import Int32

        self.ctx = Context()
        rclpy.init(context=self.ctx)
        self.node = rclpy.create_node("load_publisher", context=self.ctx)
        qos = QoSProfile(depth=depth, reliability=QoSReliabilityPolicy.RELIABLE)
        self.pubs = {n: self.node.create_publisher(Int32, n, qos) for n in topic_names}
        self.msg_cls = Int32
        self.sent: Counter[str] = Counter()
        self.late_ticks = 0

    def matched(self) -> bool:
        return all(p.get_subscription_count() >= 1 for p in self.pubs.values())

    def publish_for(self, duration: float, rate: float) -> float:
        """Publish every topic once per period for ``duration`` s; returns the real rate."""
        period = 1.0 / rate
        msg = self.msg_cls()
        t0 = time.monotonic()
        n = 0
        while True:
            target = t0 + n * period
            if target - t0 >= duration:
                break
            delay = target - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            elif delay < -period:
                self.late_ticks += 1
            for name, pub in self.pubs.items():
                msg.data = self.sent[name]
                pub.publish(msg)
                self.sent[name] += 1
            n += 1
        elapsed = time.monotonic() - t0
        return n / elapsed if elapsed > 0 else 0.0

    def close(self) -> None:
        self.node.destroy_node()
        self.ctx.try_shutdown()


def _count_firings(trace: Path) -> Counter[str]:
    counts: Counter[str] = Counter()
    try:
        with open(trace, encoding="utf-8") as fh:
            for line in fh:
                if line.endswith("\n"):
                    counts[json.loads(line)["event"]] += 1
    except FileNotFoundError:
        pass
    return counts


def _line_count(trace: Path) -> int:
    try:
        with open(trace, "rb") as fh:
            return sum(chunk.count(b"\n") for chunk in iter(lambda: fh.read(1 << 20), b""))
    except FileNotFoundError:
        return 0


def _slope_kb_per_min(samples: list[tuple[float, int]]) -> float:
    """Least-squares slope of (t s, rss KB) in KB/min."""
    if len(samples) < 3:
        return 0.0
    n = len(samples)
    mt = sum(t for t, _ in samples) / n
    mr = sum(r for _, r in samples) / n
    num = sum((t - mt) * (r - mr) for t, r in samples)
    den = sum((t - mt) ** 2 for t, _ in samples)
    return 60.0 * num / den if den else 0.0


def run_load(duration: float = 60.0, topics: int = 20, rate: float = 100.0,
             events: int = 200, on_any_per_topic: int = 1, mode: str = "threads",
             depth: int = 1000, workdir: Path | None = None,
             drain_timeout: float = 30.0) -> dict[str, Any]:
    """Run the load once; returns the figures (see the module doc)."""
    if events % topics:
        raise ValueError("events must be a multiple of topics")
    per_topic = events // topics
    field_per_topic = per_topic - on_any_per_topic
    if field_per_topic < 0:
        raise ValueError("on_any_per_topic > events per topic")
    tmp = Path(workdir or tempfile.mkdtemp(prefix="sugarcoat-load-"))
    system, trace = tmp / "load.yaml", tmp / "trace.jsonl"
    trace.unlink(missing_ok=True)
    on_any = write_system(system, topics, on_any_per_topic, field_per_topic, depth, mode)
    proc = subprocess.Popen(
        [SUGAR, "run", str(system), "--no-live", "--trace", str(trace)],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=dict(os.environ),
        start_new_session=True)
    out_lines: list[str] = []
    reader = threading.Thread(target=lambda: out_lines.extend(proc.stdout or []), daemon=True)
    reader.start()
    pub = _Publisher(list(on_any), depth)
    samples: list[tuple[float, int]] = []
    stop_sampling = threading.Event()

    def sample() -> None:
        t0 = time.monotonic()
        while not stop_sampling.wait(1.0):
            kb = rss_kb(proc.pid)
            if kb:
                samples.append((time.monotonic() - t0, kb))

    try:
        if not wait_until(lambda: pub.matched() or proc.poll() is not None, 60.0, 0.05) \
                or proc.poll() is not None:
            raise RuntimeError("sugar run did not subscribe:\n" + "".join(out_lines[-40:]))
        # the Monitor subscribes before the components are up: wait for ACTIVE
        if not wait_until(lambda: any("idle: active" in ln for ln in out_lines), 60.0, 0.05):
            raise RuntimeError("idle never became active:\n" + "".join(out_lines[-40:]))
        rss_start = rss_kb(proc.pid)
        sampler = threading.Thread(target=sample, daemon=True)
        sampler.start()
        cpu0 = _cpu_seconds(proc.pid)
        t_pub = time.monotonic()
        real_rate = pub.publish_for(duration, rate)
        pub_elapsed = time.monotonic() - t_pub
        expected = sum(pub.sent[t] * len(names) for t, names in on_any.items())
        # drain: wait until the trace stops growing or has everything
        last, last_change = -1, time.monotonic()
        deadline = time.monotonic() + drain_timeout
        while time.monotonic() < deadline:
            n = _line_count(trace)
            if n >= expected:
                break
            if n != last:
                last, last_change = n, time.monotonic()
            elif time.monotonic() - last_change > 3.0:
                break
            time.sleep(0.2)
        drain_s = time.monotonic() - t_pub - pub_elapsed
        cpu = _cpu_seconds(proc.pid) - cpu0
        stop_sampling.set()
        sampler.join(timeout=5)
        rss_end = rss_kb(proc.pid)
        fired = _count_firings(trace)
    finally:
        stop_sampling.set()
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                pass
        kill_tree(proc)
        reader.join(timeout=5)
        pub.close()
    missed = duplicated = 0
    worst: list[tuple[str, int, int]] = []
    for topic, names in on_any.items():
        for name in names:
            d = fired.get(name, 0) - pub.sent[topic]
            if d < 0:
                missed -= d
            elif d > 0:
                duplicated += d
            if d:
                worst.append((name, pub.sent[topic], fired.get(name, 0)))
    never_fired = sum(v for k, v in fired.items() if k.startswith("never_"))
    half = [s for s in samples if s[0] >= samples[-1][0] / 2] if samples else []
    published = sum(pub.sent.values())
    return {
        "mode": mode, "topics": topics, "rate_hz": rate, "events": events,
        "on_any_events": topics * on_any_per_topic, "duration_s": round(pub_elapsed, 2),
        "publish_rate_real_hz": round(real_rate, 1), "published": published,
        "publisher_late_ticks": pub.late_ticks,
        "firings_expected": expected, "firings_recorded": sum(fired.values()) - never_fired,
        "missed": missed, "duplicated": duplicated, "field_events_fired": never_fired,
        "drain_s": round(drain_s, 2),
        "cpu_s_sugar_run": round(cpu, 1), "cpu_pct_of_core": round(100 * cpu / max(
            pub_elapsed + drain_s, 1e-9), 1),
        "rss_kb_start": rss_start, "rss_kb_end": rss_end,
        "rss_slope_kb_per_min": round(_slope_kb_per_min(samples), 1),
        "rss_slope_second_half_kb_per_min": round(_slope_kb_per_min(half), 1),
        "rss_samples": len(samples),
        "rss_kb_every_30s": [min(samples, key=lambda s, m=m: abs(s[0] - m))[1]
                             for m in range(0, int(samples[-1][0]) + 1, 30)] if samples else [],
        "exit_code": proc.returncode,
        "worst": worst[:5],
    }


def _cpu_seconds(pid: int) -> float:
    """utime+stime of ``pid`` and its live children, in seconds."""
    total = 0.0
    tick = os.sysconf("SC_CLK_TCK")
    for p in [pid, *children_of(pid)]:
        try:
            fields = Path(f"/proc/{p}/stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        total += (int(fields[11]) + int(fields[12])) / tick
    return total


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--topics", type=int, default=20)
    ap.add_argument("--rate", type=float, default=100.0)
    ap.add_argument("--events", type=int, default=200)
    ap.add_argument("--on-any-per-topic", type=int, default=1)
    ap.add_argument("--mode", choices=("threads", "processes"), default="threads")
    ap.add_argument("--depth", type=int, default=1000)
    args = ap.parse_args(argv)
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    os.environ.setdefault("ROS_DOMAIN_ID", str(100 + os.getpid() % 100))
    figures = run_load(args.duration, args.topics, args.rate, args.events,
                       args.on_any_per_topic, args.mode, args.depth)
    print(json.dumps(figures, indent=2))
    return 0 if figures["missed"] == 0 and figures["duplicated"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
