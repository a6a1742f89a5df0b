"""A component in its own process, driven from this one over the standard lifecycle services."""

from __future__ import annotations

import json
import threading
from collections.abc import Iterator
from typing import Any

import pytest

from tests.core.component_harness import (
    Spinner,
    call_service,
    read_stderr,
    spawn_component,
    wait_for,
)

pytestmark = pytest.mark.ros


class Remote:
    """Clients/subscriptions for one remote component, from a local node."""

    def __init__(self, node: Any, name: str) -> None:
        from lifecycle_msgs.msg import TransitionEvent
        from lifecycle_msgs.srv import ChangeState, GetAvailableTransitions, GetState
        from rcl_interfaces.srv import GetParameters
        from sugarcoat_interfaces.msg import ComponentStatus

        self.name = name
        self.change = node.create_client(ChangeState, f"/{name}/change_state")
        self.get = node.create_client(GetState, f"/{name}/get_state")
        self.avail = node.create_client(GetAvailableTransitions,
                                        f"/{name}/get_available_transitions")
        self.params = node.create_client(GetParameters, f"/{name}/get_parameters")
        self.events: list[Any] = []
        self.statuses: list[Any] = []
        self._lock = threading.Lock()
        node.create_subscription(TransitionEvent, f"/{name}/transition_event",
                                 self._on_event, 10)
        node.create_subscription(ComponentStatus, f"/{name}/status", self._on_status, 10)

    def _on_event(self, msg: Any) -> None:
        with self._lock:
            self.events.append(msg)

    def _on_status(self, msg: Any) -> None:
        with self._lock:
            self.statuses.append(msg)

    def transition(self, tid: int) -> bool:
        from lifecycle_msgs.srv import ChangeState

        req = ChangeState.Request()
        req.transition.id = tid
        return call_service(self.change, req).success

    def state(self) -> str:
        from lifecycle_msgs.srv import GetState

        return call_service(self.get, GetState.Request()).current_state.label

    def param(self, name: str) -> Any:
        from rcl_interfaces.srv import GetParameters
        from rclpy.parameter import parameter_value_to_python

        res = call_service(self.params, GetParameters.Request(names=[name]))
        return parameter_value_to_python(res.values[0])


@pytest.fixture
def client(ros_context) -> Iterator[tuple[Any, Spinner]]:
    import rclpy

    node = rclpy.create_node("lifecycle_tester", context=ros_context)
    with Spinner(ros_context, node) as sp:
        yield node, sp


def start(args: list[str]) -> Any:
    proc = spawn_component(args)
    line = proc.stdout.readline()
    assert line.strip() == "READY", read_stderr(proc)
    return proc


def stop(proc: Any) -> int:
    proc.stdin.close()
    try:
        return proc.wait(timeout=10)
    except Exception:
        proc.kill()
        raise


def test_full_lifecycle_from_another_process(client) -> None:
    from lifecycle_msgs.msg import State, Transition

    node, _ = client
    outputs = json.dumps([{"name": "/lc_counter", "type": "Float32"}])
    proc = start(["--type", "demo.flaky", "--name", "lc_flaky", "--outputs", outputs,
                  "--config", json.dumps({"fail_after": 0.0, "heartbeat_rate": 20.0})])
    try:
        r = Remote(node, "lc_flaky")
        assert r.state() == "unconfigured"
        # gotcha 2: an invalid request is answered (success False), the process lives on
        assert r.transition(Transition.TRANSITION_ACTIVATE) is False
        assert proc.poll() is None and r.state() == "unconfigured"

        assert r.transition(Transition.TRANSITION_CONFIGURE)
        assert r.state() == "inactive"
        from lifecycle_msgs.srv import GetAvailableTransitions

        labels = {t.transition.label for t in
                  call_service(r.avail, GetAvailableTransitions.Request()).available_transitions}
        assert "activate" in labels and "cleanup" in labels
        assert wait_for(lambda: any(e.goal_state.id == State.PRIMARY_STATE_INACTIVE
                                    for e in r.events), 5)

        assert r.transition(Transition.TRANSITION_ACTIVATE)
        assert r.state() == "active"
        assert wait_for(lambda: any(s.lifecycle_state == State.PRIMARY_STATE_ACTIVE
                                    for s in r.statuses), 5)
        assert r.transition(Transition.TRANSITION_ACTIVATE) is False  # already active
        assert r.transition(Transition.TRANSITION_DEACTIVATE)
        assert r.state() == "inactive"
        assert r.transition(Transition.TRANSITION_CLEANUP)
        assert r.state() == "unconfigured"
        assert r.transition(Transition.TRANSITION_UNCONFIGURED_SHUTDOWN)
        assert r.state() == "finalized"
        def primary() -> list[str]:
            return [e.goal_state.label for e in list(r.events) if e.goal_state.id <= 4]

        assert wait_for(lambda: len(primary()) >= 5, 3)
        goals = primary()
        assert goals == ["inactive", "active", "inactive", "unconfigured", "finalized"]
        assert proc.poll() is None
    finally:
        assert stop(proc) == 0


TOML_CONF = """
["/**"]
fallback_rate = 5.0
loop_rate = 7.0

[cfg_battery]
loop_rate = 25.0
drain_per_second = 3.0
"""


def test_config_file_toml_loaded_on_configure(client, tmp_path) -> None:
    from lifecycle_msgs.msg import Transition

    node, _ = client
    conf = tmp_path / "battery.toml"
    conf.write_text(TOML_CONF)
    outputs = json.dumps([{"name": "/cfg_level", "type": "Float32"}])
    proc = start(["--type", "demo.battery", "--name", "cfg_battery", "--outputs", outputs,
                  "--config-file", str(conf), "--config", json.dumps({"drain_per_second": 0.5})])
    try:
        r = Remote(node, "cfg_battery")
        assert r.transition(Transition.TRANSITION_CONFIGURE)
        assert r.param("loop_rate") == 25.0          # section wins over /**
        assert r.param("fallback_rate") == 5.0       # shared default
        assert r.param("drain_per_second") == 0.5    # explicit config wins over the file
    finally:
        assert stop(proc) == 0


def test_config_file_yaml_unknown_key_rejected(client, tmp_path) -> None:
    from lifecycle_msgs.msg import Transition

    node, _ = client
    conf = tmp_path / "battery.yaml"
    conf.write_text("bad_battery:\n  loop_rate: 5.0\n  drain_per_secnd: 2.0\n")
    outputs = json.dumps([{"name": "/bad_level", "type": "Float32"}])
    proc = start(["--type", "demo.battery", "--name", "bad_battery", "--outputs", outputs,
                  "--config-file", str(conf)])
    try:
        r = Remote(node, "bad_battery")
        assert r.transition(Transition.TRANSITION_CONFIGURE) is False
        assert r.state() == "unconfigured" and proc.poll() is None
    finally:
        stop(proc)
    assert "drain_per_secnd" in read_stderr(proc)


def test_exception_in_step_sets_failure_fallback_heals_process_survives(client) -> None:
    from lifecycle_msgs.msg import Transition
    from std_msgs.msg import Float32
    from sugarcoat_interfaces.msg import ComponentStatus

    node, _ = client
    counts: list[float] = []
    node.create_subscription(Float32, "/exc_counter", lambda m: counts.append(m.data), 10)
    outputs = json.dumps([{"name": "/exc_counter", "type": "Float32"}])
    proc = start(["--type", "demo.flaky", "--name", "exc_flaky", "--outputs", outputs,
                  "--config", json.dumps({"fail_after": 0.3, "raise_in_step": True,
                                          "fallback_rate": 20.0}),
                  "--fallback-component", "fix"])
    try:
        r = Remote(node, "exc_flaky")
        assert r.transition(Transition.TRANSITION_CONFIGURE)
        assert r.transition(Transition.TRANSITION_ACTIVATE)
        fail = ComponentStatus.FAILURE_COMPONENT_LEVEL
        assert wait_for(lambda: any(s.status == fail for s in r.statuses), 8)
        failed_msg = next(s for s in r.statuses if s.status == fail)
        assert "RuntimeError" in failed_msg.msg and list(failed_msg.src_components) == [
            "exc_flaky"]
        idx = r.statuses.index(failed_msg)
        assert wait_for(lambda: any(s.status == ComponentStatus.HEALTHY
                                    for s in r.statuses[idx:]), 5)
        n = len(counts)
        assert wait_for(lambda: len(counts) > n + 3, 5)  # still stepping after the fault
        assert proc.poll() is None
    finally:
        assert stop(proc) == 0
    assert "flaky: fixed (1)" in read_stderr(proc)


def test_flaky_crash_after_exits_with_3(client) -> None:
    from lifecycle_msgs.msg import Transition

    node, _ = client
    proc = start(["--type", "demo.flaky", "--name", "crash_flaky",
                  "--config", json.dumps({"fail_after": 0.0, "crash_after": 0.3})])
    try:
        r = Remote(node, "crash_flaky")
        assert r.transition(Transition.TRANSITION_CONFIGURE)
        assert r.transition(Transition.TRANSITION_ACTIVATE)
        assert proc.wait(timeout=10) == 3
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


def test_flaky_hang_after_stops_the_heartbeat(client) -> None:
    import signal
    import time

    from lifecycle_msgs.msg import Transition

    node, _ = client
    proc = start(["--type", "demo.flaky", "--name", "hang_flaky",
                  "--config", json.dumps({"fail_after": 0.0, "hang_after": 0.5,
                                          "heartbeat_rate": 20.0})])
    try:
        r = Remote(node, "hang_flaky")
        assert r.transition(Transition.TRANSITION_CONFIGURE)
        assert r.transition(Transition.TRANSITION_ACTIVATE)
        assert wait_for(lambda: len(r.statuses) >= 5, 5)  # heartbeats while alive

        def silent_for(seconds: float) -> bool:
            n = len(r.statuses)
            time.sleep(seconds)
            return len(r.statuses) == n

        assert wait_for(lambda: silent_for(0.3), 5)  # hung: the heartbeat stopped
        assert proc.poll() is None
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(timeout=10) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
