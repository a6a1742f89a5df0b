"""Each example system runs with ``sugar run`` and its events fire, seen from outside.

The test process is an ordinary ROS node in the same (private) domain: it subscribes to
the topics the example's actions touch (and to /rosout for ``log`` actions) and waits, with
a deadline, for the effect of each event. Then it stops ``sugar run`` with SIGINT and
checks the exit status, the trace file and that no process is left behind.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from sugarcoat.testing import children_of, pid_alive

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples" / "systems"
SUGAR = str(Path(sys.executable).with_name("sugar"))


def _float(value: float) -> Callable[[Any], bool]:
    return lambda m: abs(m.data - value) < 1e-3


# example file -> (mode override or None, [(topic, type, predicate, what)], events in trace)
CASES: dict[str, tuple[str | None, list[tuple[str, str, Callable[[Any], bool], str]],
                       list[str]]] = {
    "battery_patrol.yaml": (None, [
        ("/alerts", "std_msgs/msg/String", lambda m: m.data == "battery low",
         "low_battery published the alert"),
        ("/cmd_vel", "geometry_msgs/msg/Twist", lambda m: m.linear.x == 0.0,
         "low_battery halted the driver"),
        ("/rosout", "rcl_interfaces/msg/Log", lambda m: "battery at" in m.msg,
         "low_battery logged the live value"),
    ], ["low_battery"]),
    "battery_patrol.toml": ("processes", [
        ("/alerts", "std_msgs/msg/String", lambda m: m.data == "battery low",
         "low_battery published the alert"),
        ("/cmd_vel", "geometry_msgs/msg/Twist", lambda m: m.linear.x == 0.0,
         "low_battery halted the driver"),
    ], ["low_battery"]),
    "odometry_geofence.yaml": (None, [
        ("/geofence_alerts", "std_msgs/msg/String", lambda m: m.data == "left the geofence",
         "left_geofence published the alert"),
    ], ["left_geofence"]),
    "odometry_geofence.toml": (None, [
        ("/geofence_alerts", "std_msgs/msg/String", lambda m: m.data == "left the geofence",
         "left_geofence published the alert"),
    ], ["left_geofence"]),
    "threshold_alerts.yaml": (None, [
        ("/battery_level", "std_msgs/msg/Float32", lambda m: m.data > 80.0,
         "still_low recharged the battery"),
        ("/rosout", "rcl_interfaces/msg/Log", lambda m: "watcher says" in m.msg,
         "alert_raised logged the watcher's alert"),
        ("/rosout", "rcl_interfaces/msg/Log", lambda m: "recharged after" in m.msg,
         "still_low logged after the recharge (info after a warn line: one logger)"),
    ], ["still_low", "alert_raised"]),
    "self_healing.yaml": (None, [
        ("/rosout", "rcl_interfaces/msg/Log", lambda m: "flaky publishes" in m.msg,
         "flaky_alive fired"),
        ("/rosout", "rcl_interfaces/msg/Log", lambda m: "flaky: fixed" in m.msg,
         "the on_component_fail fallback fix() healed flaky"),
    ], ["flaky_alive"]),
}


class _Observer:
    """A plain rclpy node recording which predicates have held."""

    def __init__(self, checks: list[tuple[str, str, Callable[[Any], bool], str]]) -> None:
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import QoSDurabilityPolicy, QoSProfile, QoSReliabilityPolicy

        from sugarcoat.io.introspection import msg_class_from_name

        self.ctx = Context()
        rclpy.init(context=self.ctx)
        self.node = rclpy.create_node("example_observer", context=self.ctx)
        self.seen: dict[str, bool] = {what: False for *_, what in checks}
        self.lock = threading.Lock()
        for topic, type_name, pred, what in checks:
            cls = msg_class_from_name(type_name)
            # /rosout keeps its history for late joiners (transient local, like rqt_console)
            durability = (QoSDurabilityPolicy.TRANSIENT_LOCAL if topic == "/rosout"
                          else QoSDurabilityPolicy.VOLATILE)
            qos = QoSProfile(depth=1000 if topic == "/rosout" else 100,
                             reliability=QoSReliabilityPolicy.RELIABLE, durability=durability)

            def cb(msg: Any, pred: Callable[[Any], bool] = pred, what: str = what) -> None:
                try:
                    ok = bool(pred(msg))
                except Exception:
                    ok = False
                if ok:
                    with self.lock:
                        self.seen[what] = True

            self.node.create_subscription(cls, topic, cb, qos)
        self.executor = SingleThreadedExecutor(context=self.ctx)
        self.executor.add_node(self.node)
        self._stop = threading.Event()
        self.thread = threading.Thread(target=self._spin, daemon=True)
        self.thread.start()

    def _spin(self) -> None:
        while not self._stop.is_set():
            self.executor.spin_once(timeout_sec=0.1)

    def wait_all(self, timeout: float, proc: subprocess.Popen[str]) -> bool:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            with self.lock:
                if all(self.seen.values()):
                    return True
            if proc.poll() is not None:
                return False
            time.sleep(0.05)
        return False

    def close(self) -> None:
        self._stop.set()
        self.thread.join(timeout=5)
        self.executor.shutdown()
        self.node.destroy_node()
        self.ctx.try_shutdown()


@pytest.mark.parametrize("example", sorted(CASES))
def test_example_runs_and_its_events_fire(example: str, tmp_path: Path) -> None:
    mode, checks, traced = CASES[example]
    path = EXAMPLES / example
    assert path.exists(), f"missing example {example}"
    trace = tmp_path / "trace.jsonl"
    argv = [SUGAR, "run", str(path), "--no-live", "--trace", str(trace), "--duration", "40"]
    if mode:
        argv += ["--mode", mode]
    observer = _Observer(checks)
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            env=dict(os.environ))
    children: set[int] = set()
    try:
        ok = False
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and proc.poll() is None:
            children.update(children_of(proc.pid))
            if observer.wait_all(0.5, proc):
                ok = True
                break
        children.update(children_of(proc.pid))
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
        observer.close()
    assert ok, f"not observed: {[w for w, s in observer.seen.items() if not s]}\n{out[-3000:]}"
    assert proc.returncode == 0, out[-3000:]
    assert "Traceback" not in out
    records = [json.loads(line) for line in trace.read_text().splitlines() if line.strip()]
    fired = {r["event"] for r in records}
    assert set(traced) <= fired, (fired, out[-2000:])
    failed = [(r["event"], a) for r in records for a in r["actions"] if not a["ok"]]
    assert failed == [], failed  # every action of every firing succeeded
    deadline = time.monotonic() + 5
    while time.monotonic() < deadline and any(pid_alive(c) for c in children):
        time.sleep(0.05)
    assert [c for c in children if pid_alive(c)] == []
