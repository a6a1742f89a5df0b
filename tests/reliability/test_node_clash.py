"""Another system (or a raw node) with the same node names on the same ROS domain.

Issue 11 item 7, the part the run lock does not cover: a second ``sugar run`` of *another*
system whose components have the same node names must refuse before touching anything
(exit 1, naming the nodes, a hint at namespaces and domains), and leave the first system
untouched: no lifecycle transition, same processes, still ACTIVE. The RemoteDriver and
the Monitor believe a ``ComponentStatus`` only from the process the launcher started, and
never send a request to a name two nodes share.
"""

from __future__ import annotations

import json
import os
import subprocess
import threading
import time
from typing import Any

import pytest

from sugarcoat.testing import wait_until
from tests.reliability.harness import REPO, SystemRun
from tests.reliability.procs import SUGAR, SYSTEMS

FIRST = ["battery", "driver"]


class _Watch:
    """A raw rclpy node (own context): counts transition events per node and can host a
    raw lifecycle node named ``battery``."""

    def __init__(self, lifecycle_battery: bool = False) -> None:
        import rclpy
        from lifecycle_msgs.msg import TransitionEvent
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor

        self.ctx = Context()
        rclpy.init(context=self.ctx)
        self.node = rclpy.create_node("clash_watch", context=self.ctx)
        self.transitions: dict[str, list[str]] = {n: [] for n in FIRST}
        for name in FIRST:
            self.node.create_subscription(
                TransitionEvent, f"/{name}/transition_event",
                lambda m, n=name: self.transitions[n].append(m.goal_state.label), 10)
        self.executor = SingleThreadedExecutor(context=self.ctx)
        self.executor.add_node(self.node)
        self.raw: Any = None
        if lifecycle_battery:
            from rclpy.lifecycle import Node as LifecycleNode
            from rclpy.lifecycle import TransitionCallbackReturn

            class Raw(LifecycleNode):
                calls: list[str] = []

                def on_configure(self, state: Any) -> TransitionCallbackReturn:
                    self.calls.append("configure")
                    return TransitionCallbackReturn.SUCCESS

                def on_shutdown(self, state: Any) -> TransitionCallbackReturn:
                    self.calls.append("shutdown")
                    return TransitionCallbackReturn.SUCCESS

            self.raw = Raw("battery", context=self.ctx)
            self.executor.add_node(self.raw)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        while not self._stop.is_set():
            self.executor.spin_once(timeout_sec=0.05)

    def sees(self, names: set[tuple[str, str]]) -> bool:
        return names <= set(self.node.get_node_names_and_namespaces())

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=5)
        self.executor.shutdown()
        if self.raw is not None:
            self.raw.destroy_node()
        self.node.destroy_node()
        self.ctx.try_shutdown()


def _second(mode: str, timeout: float = 60.0) -> tuple[subprocess.CompletedProcess[str], float]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(REPO), env.get("PYTHONPATH")]))
    # an explicit wait is waited out (no quiet-domain shortcut): long enough for discovery
    # on a loaded machine; the clash ends it as soon as every clashing node is seen
    env["SUGARCOAT_DISCOVERY_WAIT"] = "20"
    t0 = time.monotonic()
    done = subprocess.run([SUGAR, "run", str(SYSTEMS / "clash_second.yaml"), "--no-live",
                           "--mode", mode, "--duration", "30"],
                          capture_output=True, text=True, timeout=timeout, env=env)
    return done, time.monotonic() - t0


def _status(system: str) -> dict[str, dict[str, Any]]:
    done = subprocess.run([SUGAR, "status", system, "--format", "json", "--timeout", "30"],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stdout + done.stderr
    data = json.loads(done.stdout)
    return {c["name"]: c for h in data["hosts"].values() for c in h["components"]}


def _assert_refused(done: subprocess.CompletedProcess[str], names: list[str],
                    every: bool = True) -> None:
    """Refused with exit 1 naming the clashing nodes (``every=False``: the other system's
    nodes live in several processes, and a loaded machine may discover some of them only
    after the refusal: at least one is named, and only clashing ones)."""
    out = done.stdout + done.stderr
    assert done.returncode == 1, out[-3000:]
    assert "already run on ROS domain" in out, out[-3000:]
    error = next(line for line in out.splitlines() if line.startswith("error:"))
    named = [n for n in names if n in error]
    assert named if not every else named == names, out[-3000:]
    assert "namespace" in out and "ROS_DOMAIN_ID" in out  # the hint
    assert "Traceback" not in out
    assert "failed to configure" not in out


@pytest.mark.timeout(240)
@pytest.mark.parametrize(("first_mode", "second_mode"),
                         [("processes", "threads"), ("threads", "processes")])
def test_another_system_with_the_same_node_names_is_refused(first_mode: str,
                                                            second_mode: str) -> None:
    first = SystemRun("clash_first.yaml", first_mode, FIRST)
    watch = _Watch()
    try:
        assert wait_until(lambda: watch.sees({("battery", "/"), ("driver", "/")}), 60.0)
        before = _status("clash_first")
        mark = len(first.output())
        done, took = _second(second_mode)
        _assert_refused(done, ["/battery", "/driver"], every=first_mode == "threads")
        # the first is untouched: no transition, same processes, still active and healthy
        after = _status("clash_first")
        assert watch.transitions == {"battery": [], "driver": []}, watch.transitions
        assert {n: (r["lifecycle_state"], r["health"], r["pid"], r["restarts"])
                for n, r in after.items()} == {
            n: ("active", "healthy", r["pid"], 0) for n, r in before.items()}
        assert first.proc.poll() is None
        assert all(first.pid_of(n) == before[n]["pid"] for n in FIRST)
        late = first.output()[mark:]
        assert "warn" not in late.lower() and "[status]" not in late, late  # no change at all
    finally:
        watch.close()
        first.close()
    assert first.proc.returncode == 0, first.final_output()[-3000:]
    assert took < 45.0


@pytest.mark.timeout(180)
@pytest.mark.parametrize("mode", ["threads", "processes"])
def test_a_raw_lifecycle_node_of_the_same_name_is_never_transitioned(mode: str) -> None:
    watch = _Watch(lifecycle_battery=True)
    try:
        done, _took = _second(mode)
        _assert_refused(done, ["/battery"])
        assert watch.raw.calls == []  # neither configured nor shut down by the launcher
        assert watch.transitions["battery"] == []
        error = next(line for line in (done.stdout + done.stderr).splitlines()
                     if line.startswith("error:"))
        assert "/battery" in error and "/driver" not in error  # only the clashing node
    finally:
        watch.close()


def _spinning(ctx: Any, *nodes: Any) -> tuple[Any, threading.Event, threading.Thread]:
    from rclpy.executors import SingleThreadedExecutor

    ex = SingleThreadedExecutor(context=ctx)
    for n in nodes:
        ex.add_node(n)
    stop = threading.Event()

    def spin() -> None:
        while not stop.is_set():
            ex.spin_once(timeout_sec=0.05)
    thread = threading.Thread(target=spin, daemon=True)
    thread.start()
    return ex, stop, thread


@pytest.mark.timeout(60)
def test_the_remote_driver_believes_only_the_process_it_started(ros_context: Any) -> None:
    import rclpy
    from rclpy.context import Context
    from rclpy.lifecycle import Node as LifecycleNode
    from rclpy.lifecycle import TransitionCallbackReturn
    from rclpy.qos import QoSProfile
    from sugarcoat_interfaces.msg import ComponentStatus

    from sugarcoat.launch.lifecycle_driver import RemoteDriver

    node = rclpy.create_node("clash_driver_host", context=ros_context)
    other = Context()
    rclpy.init(context=other)
    calls: list[str] = []

    class Raw(LifecycleNode):
        def on_configure(self, state: Any) -> TransitionCallbackReturn:
            calls.append("configure")
            return TransitionCallbackReturn.SUCCESS

    peer = rclpy.create_node("clash_peer", context=other)
    raws = [Raw("clash_dup", context=ros_context), Raw("clash_dup", context=other)]
    ex1, stop1, t1 = _spinning(ros_context, node, raws[0])
    ex2, stop2, t2 = _spinning(other, peer, raws[1])
    driver = RemoteDriver(node)
    try:
        driver.add("x", "/clash_x")
        driver.add("d", "/clash_dup")
        driver.owner_pid = lambda _name: 4242
        pub = peer.create_publisher(ComponentStatus, "/clash_x/status", QoSProfile(depth=10))

        def sent(pid: int, seen: Any) -> bool:
            pub.publish(ComponentStatus(status=0, pid=pid, lifecycle_state=3))
            return seen()
        # a status from another process is counted as foreign, never as a heartbeat
        assert wait_until(lambda: sent(os.getpid(), lambda: driver.foreign_status.get("x")),
                          20.0)
        assert driver.heartbeat("x").count == 0
        assert wait_until(lambda: sent(4242, lambda: driver.heartbeat("x").count), 20.0)
        assert driver.heartbeat("x").lifecycle_state == "active"
        # two nodes share the name: no request is sent, the clash is recorded
        assert wait_until(lambda: node.get_node_names_and_namespaces().count(
            ("clash_dup", "/")) == 2, 20.0)
        assert driver.transition_now("d", "configure", timeout=3.0) is False
        assert driver.get_state_now("d") is None
        assert driver.clashes == {"d": 2}
        assert calls == []
    finally:
        driver.close()
        for stop, thread, ex in ((stop1, t1, ex1), (stop2, t2, ex2)):
            stop.set()
            thread.join(timeout=5)
            ex.shutdown()
        for n in (*raws, node, peer):
            n.destroy_node()
        other.try_shutdown()


@pytest.mark.timeout(60)
def test_the_monitor_believes_only_the_process_running_the_component(ros_context: Any) -> None:
    import rclpy
    from rclpy.qos import QoSProfile
    from sugarcoat_interfaces.msg import ComponentStatus

    from sugarcoat.core.monitor import Monitor

    monitor = Monitor(node_name="clash_monitor", components_names=["x"],
                      addresses={"x": "/clash_ns/clash_mx"}, status_pid=lambda _n: 4242,
                      eager_clients=False, context=ros_context)
    peer = rclpy.create_node("clash_status_peer", context=ros_context)
    ex, stop, thread = _spinning(ros_context, monitor, peer)
    try:
        pub = peer.create_publisher(ComponentStatus, "/clash_ns/clash_mx/status",
                                    QoSProfile(depth=10))
        assert wait_until(lambda: pub.get_subscription_count() > 0, 20.0)
        state = monitor.component_status["x"]
        for _ in range(20):  # another process's status: never believed
            pub.publish(ComponentStatus(status=4, pid=os.getpid(), lifecycle_state=3))
            time.sleep(0.02)
        assert not wait_until(lambda: state.count > 0, 0.5)
        assert wait_until(lambda: (pub.publish(ComponentStatus(status=0, pid=4242)),
                                   state.count)[1], 20.0)
        assert state.health == 0
        seen = state.count
        for _ in range(20):  # delivered (the path works), still not believed
            pub.publish(ComponentStatus(status=4, pid=os.getpid(), lifecycle_state=3))
            time.sleep(0.02)
        pub.publish(ComponentStatus(status=0, pid=4242))
        assert wait_until(lambda: state.count > seen, 20.0)
        assert state.count <= seen + 2 and state.health == 0
    finally:
        stop.set()
        thread.join(timeout=5)
        ex.shutdown()
        peer.destroy_node()
        monitor.destroy_node()
