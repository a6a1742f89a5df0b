"""The launcher with real BaseComponents (the demo ones), in both modes."""

from __future__ import annotations

import os
import time

import pytest

from sugarcoat.launch.description import ComponentSpec, describe_component
from sugarcoat.launch.launcher import Launcher
from sugarcoat.launch.policy import RestartPolicy
from tests.launch.helpers import REPO, pid_alive, wait_until

pytestmark = [pytest.mark.ros, pytest.mark.slow]
BATTERY_OUT = [{"name": "/demo_battery_level", "msg_type": "Float32"}]


@pytest.fixture(autouse=True)
def _children_import_tests(monkeypatch):
    monkeypatch.setenv("PYTHONPATH", str(REPO))


def test_threads_mode_live_components_and_exceptions(ros_context):
    from sugarcoat.demo.battery import BatterySimulator
    from sugarcoat.demo.flaky import FlakyComponent, FlakyConfig
    from sugarcoat.io.topic import Topic

    battery = BatterySimulator("t_battery", outputs=[Topic("/t_battery_level", "Float32")],
                               context=ros_context)
    flaky = FlakyComponent("t_flaky", config=FlakyConfig(fail_after=0.1, raise_in_step=True,
                                                         loop_rate=50.0),
                           context=ros_context)
    la = Launcher()
    la.add_pkg([battery, flaky], depends_on={"t_flaky": ["t_battery"]})
    try:
        la.start()
        assert {s.lifecycle_state for s in la.status().values()} == {"active"}
        # the step raises from now on: the component reports it, the process lives on
        assert wait_until(lambda: la.status()["t_flaky"].health == "component_fail", 5.0)
        assert la.backend.pool.threads and all(t.is_alive() for t in la.backend.pool.threads)
        assert la.status()["t_battery"].lifecycle_state == "active"
    finally:
        result = la.stop()
    assert result.exit_code == 0


def test_processes_mode_flaky_crash_restarts_then_gives_up(ros_context):
    """exit 3 → restarted once → exits again → gives up; on_giveup publishes (launcher)."""
    import threading

    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from std_msgs.msg import String

    from sugarcoat import actions
    from sugarcoat.core.fallbacks import ComponentFallbacks, Fallback
    from sugarcoat.io.topic import Topic

    alerts = Topic("/d_alerts", "String")
    got: list[str] = []
    obs = Node("d_alerts_observer", context=ros_context)
    obs.create_subscription(String, "/d_alerts", lambda m: got.append(m.data), 10)
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(obs)
    spinning = threading.Event()
    spinning.set()

    def spin() -> None:
        while spinning.is_set():
            ex.spin_once(timeout_sec=0.05)

    th = threading.Thread(target=spin)
    th.start()
    given_up: list[str] = []
    flaky = ComponentSpec("d_flaky", "demo.flaky", config={"crash_after": 0.3, "fail_after": 0.0})
    flaky.fallbacks_obj = ComponentFallbacks(on_giveup=Fallback(
        actions.publish_message(alerts, String(data="d_flaky gave up"))))
    la = Launcher(activation_timeout=15.0, restart_policy=RestartPolicy(
        "on-failure", max_restarts=1, backoff=0.1))
    la.add_pkg([ComponentSpec("d_battery", "demo.battery", outputs=BATTERY_OUT), flaky],
               multiprocessing=True, depends_on={"d_flaky": ["d_battery"]})
    la.on_giveup(given_up.append)
    try:
        la.start()
        first_pid = la.status()["d_flaky"].pid
        assert wait_until(lambda: la.status()["d_flaky"].phase == "gave_up", 30.0), la.status()
        child = la.backend.supervisor.children["d_flaky"]
        codes = [h["code"] for h in child.history if h["event"] == "exit"]
        assert codes == [3, 3]
        assert child.restarts == 1 and not pid_alive(first_pid)
        assert wait_until(lambda: given_up == ["d_flaky"], 5.0)
        assert wait_until(lambda: got == ["d_flaky gave up"], 5.0), got
        assert la.status()["d_battery"].lifecycle_state == "active"
    finally:
        la.stop()
        spinning.clear()
        th.join(5.0)
        obs.destroy_node()


def test_processes_mode_hung_step_is_detected():
    la = Launcher(activation_timeout=15.0, hang_timeout=1.0,
                  restart_policy=RestartPolicy("on-failure", max_restarts=3, backoff=0.0))
    la.add_pkg([ComponentSpec("d_hangs", "demo.flaky",
                              config={"hang_after": 0.5, "fail_after": 0.0})],
               multiprocessing=True)
    try:
        la.start()
        old = la.status()["d_hangs"].pid
        t_active = time.monotonic()
        assert wait_until(lambda: not pid_alive(old), 6.0), "a hung process was not killed"
        # the step hangs 0.5 s after activation; detected after hang_timeout + a 0.5 s probe
        assert time.monotonic() - t_active < 0.5 + 1.0 + 0.5 + 1.0  # + get_state probe
        child = la.backend.supervisor.children["d_hangs"]
        assert wait_until(lambda: any(h["event"] == "exit" and h["hung"]
                                      for h in child.history), 2.0), child.history
        assert wait_until(lambda: la.status()["d_hangs"].pid not in (None, old)
                          and la.status()["d_hangs"].lifecycle_state == "active", 15.0)
    finally:
        la.stop()


def test_live_component_runs_in_its_own_process(ros_context):
    from sugarcoat.demo.battery import BatterySimulator
    from sugarcoat.io.topic import Topic

    battery = BatterySimulator("l_battery", outputs=[Topic("/l_battery_level", "Float32")],
                               config={"drain_per_second": 3.0}, context=ros_context)
    spec = describe_component(battery)
    assert spec.component_type == "sugarcoat.demo.battery:BatterySimulator"
    assert spec.config["drain_per_second"] == 3.0
    assert spec.outputs[0]["name"] == "/l_battery_level"
    la = Launcher()
    la.add_pkg([battery], multiprocessing=True)
    try:
        la.start()
        info = la.status()["l_battery"]
        assert info.lifecycle_state == "active" and info.pid != os.getpid()
        assert wait_until(lambda: la.status()["l_battery"].health == "healthy", 5.0)
    finally:
        la.stop()
