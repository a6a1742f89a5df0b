"""A file included twice under two namespaces runs as namespaced nodes, in both modes.

``packs.yaml`` includes ``pack.yaml`` (a battery and a flaky component) under ``front``
and ``rear``: the components ``front_battery``... run as nodes ``battery`` and ``flaky``
in the namespaces ``/front`` and ``/rear`` (not as ``/front_battery``). An outside node
sees the four nodes in the graph; the Monitor's events recharge each battery over
``/front/battery/execute_method`` (the level comes back up), each flaky component heals
itself through its fallback (its ``fix`` logs from the ``front.flaky`` logger); ``sugar
status`` shows the nodes, all ACTIVE; ``sugar restart`` takes a fully qualified name.
"""

from __future__ import annotations

import json
import signal
import subprocess
from pathlib import Path

import pytest

from sugarcoat.testing import wait_until
from tests.examples.observe import SUGAR, Observer

SYSTEM = Path(__file__).resolve().parent / "systems" / "namespaced" / "packs.yaml"
NODES = {("battery", "/front"), ("battery", "/rear"), ("flaky", "/front"), ("flaky", "/rear")}


def _checks() -> list:
    out = []
    for ns in ("front", "rear"):
        out += [
            (f"/{ns}/battery_level", "std_msgs/msg/Float32", lambda m: m.data > 60.0,
             f"{ns} battery recharged by the Monitor (level back above 60)"),
            ("/rosout", "rcl_interfaces/msg/Log",
             lambda m, ns=ns: m.name == f"{ns}.flaky" and m.msg.startswith("flaky: fixed"),
             f"{ns} flaky healed by its fallback"),
            ("/rosout", "rcl_interfaces/msg/Log", lambda m, ns=ns: m.msg == f"{ns} recharged",
             f"{ns}_low fired"),
        ]
    return out


def _sugar(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([SUGAR, *args], capture_output=True, text=True, timeout=60)


@pytest.mark.timeout(180)
@pytest.mark.parametrize("mode", ["threads", "processes"])
def test_included_twice_runs_as_namespaced_nodes(mode: str) -> None:
    observer = Observer(_checks())
    proc = subprocess.Popen([SUGAR, "run", str(SYSTEM), "--mode", mode, "--no-live",
                             "--duration", "90"],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    status: dict = {}
    try:
        seen = observer.wait_all(60.0, proc)
        graph: set = set()

        def nodes_seen() -> bool:
            graph.update(observer.node.get_node_names_and_namespaces())
            return NODES <= graph
        in_graph = wait_until(nodes_seen, 20.0)
        done = _sugar("status", "packs", "--format", "json", "--timeout", "30")
        if done.returncode == 0:
            status = json.loads(done.stdout)
        restart = _sugar("restart", "packs", "/rear/battery", "--timeout", "30")
    finally:
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
        try:
            out, _ = proc.communicate(timeout=30)
        finally:
            if proc.poll() is None:
                proc.kill()
            observer.close()
    assert seen, f"not observed: {[w for w, s in observer.seen.items() if not s]}\n{out[-3000:]}"
    assert in_graph, sorted(graph)
    assert not {n for n, _ns in graph} & {"front_battery", "rear_battery"}, sorted(graph)
    rows = {c["name"]: c for host in status["hosts"].values() for c in host["components"]}
    assert {k: (r["node"], r["lifecycle_state"]) for k, r in rows.items()} == {
        "front_battery": ("/front/battery", "active"), "front_flaky": ("/front/flaky", "active"),
        "rear_battery": ("/rear/battery", "active"), "rear_flaky": ("/rear/flaky", "active")}
    assert restart.returncode == 0, restart.stdout + restart.stderr
    assert proc.returncode == 0, out[-3000:]
    assert "Traceback" not in out
