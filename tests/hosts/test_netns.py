"""One file split over two hosts that are two network namespaces joined by a veth pair:
DDS discovery crosses the link by multicast (SUBNET range), as between two machines.

Needs root (``ip netns``); skipped with the reason otherwise (CI runs as root).
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import time
import uuid
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from tests.hosts.harness import SUGAR, Share, trace_records, wait_until

pytestmark = [
    pytest.mark.skipif(os.geteuid() != 0, reason="network namespaces need root (ip netns)"),
    pytest.mark.skipif(shutil.which("ip") is None, reason="iproute2 (ip) is not installed"),
]


def _ip(*args: str) -> None:
    subprocess.run(["ip", *args], check=True, capture_output=True, timeout=10)  # noqa: S603,S607


@pytest.fixture
def netns(monkeypatch: pytest.MonkeyPatch) -> Iterator[dict[str, str]]:
    """Two fresh namespaces (unique names) joined by a veth pair: ``{host: namespace}``."""
    tag = uuid.uuid4().hex[:6]
    names = {"base": f"sgc_{tag}_a", "robot": f"sgc_{tag}_b"}
    veth = (f"sga{tag}", f"sgb{tag}")
    made: list[str] = []
    try:
        for ns in names.values():
            _ip("netns", "add", ns)
            made.append(ns)
        _ip("link", "add", veth[0], "type", "veth", "peer", "name", veth[1])
        octet = int(tag[:2], 16) % 250 + 1
        for i, (ns, dev) in enumerate(zip(names.values(), veth, strict=True)):
            _ip("link", "set", dev, "netns", ns)
            _ip("-n", ns, "addr", "add", f"10.{octet}.77.{i + 1}/24", "dev", dev)
            _ip("-n", ns, "link", "set", dev, "up", "multicast", "on")
            _ip("-n", ns, "link", "set", "lo", "up")
        # discovery by multicast over the link, as between two machines on one subnet
        monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "SUBNET")
        monkeypatch.delenv("ROS_STATIC_PEERS", raising=False)
        names["_veth_robot"] = veth[1]
        yield names
    finally:
        for ns in made:  # (the veth pair goes with its namespaces)
            for pid in subprocess.run(["ip", "netns", "pids", ns], capture_output=True,  # noqa: S603,S607
                                      text=True, timeout=10).stdout.split():
                try:
                    os.kill(int(pid), signal.SIGKILL)  # only what this test started there
                except (ProcessLookupError, ValueError):
                    pass
            subprocess.run(["ip", "netns", "del", ns], capture_output=True, timeout=10)  # noqa: S603,S607


@pytest.fixture(params=["threads"])
def shares(netns: dict[str, str], tmp_path: Path, request: pytest.FixtureRequest
           ) -> Iterator[dict[str, Share]]:
    started: dict[str, Share] = {}
    try:
        for host in ("base", "robot"):
            started[host] = Share(host, tmp_path, prefix=("ip", "netns", "exec", netns[host]),
                                  mode=request.param)
        yield started
    finally:
        for share in started.values():
            share.stop()


def _status(ns: str) -> dict[str, Any] | None:
    res = subprocess.run(["ip", "netns", "exec", ns, SUGAR, "status", "split_demo",  # noqa: S603,S607
                          "--format", "json", "--timeout", "4"], capture_output=True,
                         text=True, timeout=30)
    return json.loads(res.stdout) if res.returncode == 0 else None


def _components(status: dict[str, Any] | None) -> dict[str, dict[str, Any]]:
    out: dict[str, dict[str, Any]] = {}
    for st in (status or {}).get("hosts", {}).values():
        for c in st["components"]:
            out.setdefault(c["name"], c)
    return out


def _assert_lost_within(base: Share, since: float, bound: float) -> None:
    """Base reports host robot lost within ``bound`` s of ``since`` (monotonic)."""
    seen = wait_until(lambda: "host robot of system split_demo is lost" in base.output(),
                      10.0, period=0.05)
    took = time.monotonic() - since
    assert seen, base.output()
    assert took <= bound, f"host lost reported after {took:.2f} s"


def _both_active(netns: dict[str, str], shares: dict[str, Share]) -> Any:
    def ready() -> Any:
        for s in shares.values():
            assert s.proc.poll() is None, f"{s.host} ended: {s.output()}"
        comps = _components(_status(netns["base"]))
        return comps if {n for n, c in comps.items() if c["lifecycle_state"] == "active"} \
            == {"battery", "driver"} else None

    return wait_until(ready, 90.0, period=0.5)


def test_split_over_two_namespaces(netns: dict[str, str], shares: dict[str, Share]) -> None:
    base, robot = shares["base"], shares["robot"]
    comps = _both_active(netns, shares)
    assert comps, f"not both active:\nbase:\n{base.output()}\nrobot:\n{robot.output()}"
    assert comps["battery"]["host"] == "robot" and comps["driver"]["host"] == "base"
    # sugar status from the other namespace shows both hosts too
    # (a fresh client may answer before it discovered the remote host: asked again)
    other = wait_until(lambda: (lambda st: st if st and set(st["hosts"]) == {"base", "robot"}
                                else None)(_status(netns["robot"])), 30.0, period=0.2)
    assert other is not None, "sugar status in robot's namespace never showed both hosts"

    # data from robot reaches base's event, whose action runs battery.set_drain on robot
    fired = wait_until(lambda: [r for r in trace_records(base.trace)
                                if r["event"] == "charged"], 20.0)
    assert fired, base.output()
    assert {a["action"]: a["ok"] for a in fired[0]["actions"]} == {
        "log": True, "battery.set_drain": True}, fired[0]
    assert [r for r in trace_records(robot.trace) if r["event"] == "charged"] == []

    # kill -9 of robot's launcher: reported on base as host lost within 3 s
    robot.kill()
    _assert_lost_within(base, time.monotonic(), 3.0)
    assert wait_until(lambda: "on_host_lost ran" in base.output(), 5.0), base.output()
    lost = _components(_status(netns["base"]))
    assert lost.get("battery", {}).get("phase") == "lost", lost


@pytest.mark.parametrize("shares", ["processes"], indirect=True)
def test_component_recovered_locally_and_network_cut(netns: dict[str, str],
                                                     shares: dict[str, Share]) -> None:
    """kill -9 of a component process on robot is recovered by robot; cutting robot's link
    is a host loss on base within 3 s; restoring it, robot's components are seen again."""
    base, robot = shares["base"], shares["robot"]
    comps = _both_active(netns, shares)
    assert comps, f"not both active:\nbase:\n{base.output()}\nrobot:\n{robot.output()}"
    pid = comps["battery"]["pid"]
    assert pid, comps["battery"]
    os.kill(pid, signal.SIGKILL)  # a process this test started (robot's battery)

    def recovered() -> Any:
        c = _components(_status(netns["robot"])).get("battery", {})
        return c if c.get("restarts", 0) >= 1 and c.get("lifecycle_state") == "active" \
            and c.get("pid") != pid else None

    assert wait_until(recovered, 60.0, period=0.5), robot.output()

    _ip("-n", netns["robot"], "link", "set", netns["_veth_robot"], "down")
    _assert_lost_within(base, time.monotonic(), 3.0)
    _ip("-n", netns["robot"], "link", "set", netns["_veth_robot"], "up")
    assert wait_until(lambda: "host robot of system split_demo is back" in base.output(),
                      30.0, period=0.1), base.output()
