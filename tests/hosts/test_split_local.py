"""One file split over two hosts on one machine: two ``sugar run --host`` processes on the
test's ROS domain (LOCALHOST discovery), observed through the control plane."""

from __future__ import annotations

import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from sugarcoat.control.client import ControlClient
from tests.hosts.harness import Share, trace_records, wait_until


@pytest.fixture
def client() -> Iterator[ControlClient]:
    with ControlClient() as c:
        yield c


@pytest.fixture
def shares(tmp_path: Path) -> Iterator[dict[str, Share]]:
    """base (main) first, robot 2 s later: base's driver must wait for robot's battery."""
    started: dict[str, Share] = {}
    try:
        started["base"] = Share("base", tmp_path)
        time.sleep(0.5)
        started["robot"] = Share("robot", tmp_path)
        yield started
    finally:
        for share in started.values():
            share.stop()


def _rows(client: ControlClient) -> dict[str, dict[str, Any]]:
    try:
        states = client.state("split_demo", timeout=1.0)
    except Exception:  # noqa: BLE001 - not up yet
        return {}
    out: dict[str, dict[str, Any]] = {}
    for host, st in states.items():  # the client leaves out launchers gone silent
        for c in st["components"]:
            if c["phase"] == "lost" or c["name"] not in out:
                out[c["name"]] = {**c, "from": host}
    return out


def test_split_over_two_hosts(shares: dict[str, Share], client: ControlClient) -> None:
    base, robot = shares["base"], shares["robot"]

    def both_active() -> Any:
        for s in shares.values():
            assert s.proc.poll() is None, f"{s.host} ended: {s.output()}"
        rows = _rows(client)
        ok = {n: r for n, r in rows.items() if r["lifecycle_state"] == "active"}
        return rows if set(ok) == {"battery", "driver"} else None

    rows = wait_until(both_active, 60.0)
    assert rows, f"not both active:\nbase:\n{base.output()}\nrobot:\n{robot.output()}"
    assert rows["battery"]["host"] == "robot" and rows["driver"]["host"] == "base"

    # data from robot reaches base's Monitor, whose action runs battery.set_drain on robot
    fired = wait_until(lambda: [r for r in trace_records(base.trace)
                                if r["event"] == "charged"], 20.0)
    assert fired, f"charged never fired on base:\n{base.output()}"
    outcome = {a["action"]: a["ok"] for a in fired[0]["actions"]}
    assert outcome == {"log": True, "battery.set_drain": True}, fired[0]
    # the system event ran once in the whole system: never in robot's share
    time.sleep(0.5)
    assert [r for r in trace_records(robot.trace) if r["event"] == "charged"] == []
    assert len([r for r in trace_records(base.trace) if r["event"] == "charged"]) == 1

    # a lifecycle action of base's Monitor on robot's component: over robot's services
    from tests.control.harness import sugar

    res = sugar("trigger", "split_demo", "park")
    assert res.exit_code == 0, res.stdout + res.stderr
    assert wait_until(lambda: _rows(client).get("battery", {}).get("lifecycle_state")
                      == "inactive", 20.0), f"{base.output()}\n{robot.output()}"

    # kill -9 of robot's launcher: base reports its components lost within 3 s
    robot.kill()
    killed = time.monotonic()
    lost = wait_until(lambda: _rows(client).get("battery", {}).get("phase") == "lost", 10.0,
                      period=0.05)
    took = time.monotonic() - killed
    assert lost, f"battery never shown lost:\n{base.output()}"
    assert took <= 3.0, f"lost reported after {took:.2f} s"
    assert wait_until(lambda: "on_host_lost ran" in base.output(), 5.0), base.output()

    # robot comes back: its components are seen again (and not lost)
    again = base.log_path.parent / "again"
    again.mkdir()
    shares["robot_killed"] = robot
    shares["robot"] = Share("robot", again)
    back = wait_until(lambda: _rows(client).get("battery", {}).get("phase") == "running",
                      60.0)
    assert back, f"battery not seen again:\n{shares['robot'].output()}"


def test_the_other_hosts_watch_the_main_host(shares: dict[str, Share],
                                              client: ControlClient) -> None:
    """kill -9 of the main host's launcher: robot reports base lost within 3 s (its state
    shows base's components ``lost``), runs no ``on_host_lost`` (the main host's), and sees
    base again when it is back."""
    base, robot = shares["base"], shares["robot"]
    up = wait_until(lambda: {n for n, r in _rows(client).items()
                             if r["lifecycle_state"] == "active"} == {"battery", "driver"},
                    60.0)
    assert up, f"not both active:\nbase:\n{base.output()}\nrobot:\n{robot.output()}"
    base.kill()
    killed = time.monotonic()
    lost = wait_until(lambda: (r := _rows(client).get("driver", {})).get("phase") == "lost"
                      and r["from"] == "robot", 10.0, period=0.05)
    took = time.monotonic() - killed
    assert lost, f"driver never shown lost by robot:\n{robot.output()}"
    assert took <= 3.0, f"lost reported after {took:.2f} s"
    assert wait_until(lambda: "main host base of system split_demo is lost"
                      in robot.output(), 5.0), robot.output()
    assert "on_host_lost ran" not in robot.output()
    again = base.log_path.parent / "again"
    again.mkdir()
    shares["base_killed"] = base
    shares["base"] = Share("base", again)
    assert wait_until(lambda: "host base of system split_demo is back" in robot.output(),
                      60.0), robot.output()
    assert wait_until(lambda: _rows(client).get("driver", {}).get("phase") == "running",
                      60.0), shares["base"].output()
