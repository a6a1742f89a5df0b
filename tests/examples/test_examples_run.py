"""Each example system runs with ``sugar run`` and its events fire, seen from outside.

The test process is an ordinary ROS node in the same (private) domain: it subscribes to
the topics the example's actions touch (and to /rosout for ``log`` actions) and waits, with
a deadline, for the effect of each event. Then it stops ``sugar run`` with SIGINT and
checks the exit status, the trace file and that no process is left behind.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from sugarcoat.testing import pid_alive, wait_until
from tests.examples.observe import run_and_observe

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples" / "systems"


def _float(value: float) -> Callable[[Any], bool]:
    return lambda m: abs(m.data - value) < 1e-3


def _through_shared_memory(topic: str) -> bool:
    """A running launcher of this user has a shared-memory segment for ``topic`` (Image):
    its publisher sends through shared memory (sugarcoat.io.shm_delivery)."""
    import glob
    import os

    from sensor_msgs.msg import Image

    from sugarcoat.io.shm_delivery import topic_directory

    sub = os.path.basename(topic_directory("/", topic, Image))
    return bool(glob.glob(f"/dev/shm/sugarcoat-{os.getuid()}-*/{sub}/p-*.shm"))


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
    "camera_brightness.yaml": (None, [
        ("/rosout", "rcl_interfaces/msg/Log", lambda m: "gain raised to 4" in m.msg,
         "too_dark raised the camera's gain and logged it"),
        ("/camera/brightness", "std_msgs/msg/Float32",
         lambda m: m.data > 35.0 and _through_shared_memory("/camera/image"),
         "the images are bright again, and they go through shared memory"),
        ("/rosout", "rcl_interfaces/msg/Log", lambda m: "bright again" in m.msg,
         "bright_again logged"),
    ], ["too_dark", "bright_again"]),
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
        ("/rosout", "rcl_interfaces/msg/Log", lambda m: m.msg == "flaky gave up",
         "the fallbacks gave up and logged it (steps: tests/examples/test_self_healing.py)"),
    ], ["flaky_alive"]),
}


@pytest.mark.parametrize("example", sorted(CASES))
def test_example_runs_and_its_events_fire(example: str, tmp_path: Path) -> None:
    mode, checks, traced = CASES[example]
    path = EXAMPLES / example
    assert path.exists(), f"missing example {example}"
    trace = tmp_path / "trace.jsonl"
    argv = [str(path), "--no-live", "--trace", str(trace), "--duration", "40"]
    if mode:
        argv += ["--mode", mode]
    run = run_and_observe(argv, checks)
    out = run.output
    assert run.observed, run.why()
    assert run.returncode == 0, out[-3000:]
    assert "Traceback" not in out
    records = [json.loads(line) for line in trace.read_text().splitlines() if line.strip()]
    fired = {r["event"] for r in records}
    assert set(traced) <= fired, (fired, out[-2000:])
    failed = [(r["event"], a) for r in records for a in r["actions"] if not a["ok"]]
    assert failed == [], failed  # every action of every firing succeeded
    wait_until(lambda: not any(pid_alive(c) for c in run.children), 5.0)
    assert [c for c in run.children if pid_alive(c)] == []
