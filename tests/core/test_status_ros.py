"""Status on <node>/status: immediate on change, heartbeat at heartbeat_rate while configured."""

from __future__ import annotations

import threading
import time
from typing import Any

import pytest

from sugarcoat.core.component import BaseComponent
from tests.core.component_harness import Spinner, wait_for

pytestmark = pytest.mark.ros


def test_status_changes_and_heartbeat(ros_context) -> None:
    import rclpy
    from lifecycle_msgs.msg import State
    from sugarcoat_interfaces.msg import ComponentStatus

    comp = BaseComponent("status_comp", config={"heartbeat_rate": 10.0}, context=ros_context)
    other = rclpy.create_node("status_listener", context=ros_context)
    got: list[tuple[float, Any]] = []
    lock = threading.Lock()

    def on_status(msg: Any) -> None:
        with lock:
            got.append((time.monotonic(), msg))

    def snapshot() -> list[Any]:
        with lock:
            return [m for _, m in got]

    def beats_in(seconds: float) -> int:
        with lock:
            got.clear()
        time.sleep(seconds)
        with lock:
            return len(got)

    sub = other.create_subscription(ComponentStatus, "/status_comp/status", on_status, 10)
    with Spinner(ros_context, comp, other):
        time.sleep(0.3)
        assert snapshot() == []  # unconfigured: no status publisher at all
        comp.trigger_configure()
        assert wait_for(lambda: sub.get_publisher_count() > 0, 5)
        assert wait_for(lambda: any(m.lifecycle_state == State.PRIMARY_STATE_INACTIVE
                                    for m in snapshot()), 3)
        # a change is published at once (well before the next 100 ms beat)
        with lock:
            got.clear()
        t0 = time.monotonic()
        comp.health_status.set_fail_system(["/scan"], msg="scan silent")
        assert wait_for(lambda: any(m.status == ComponentStatus.FAILURE_SYSTEM_LEVEL
                                    for m in snapshot()), 2)
        with lock:
            t_first = next(t for t, m in got if m.status == ComponentStatus.FAILURE_SYSTEM_LEVEL)
        assert t_first - t0 < 0.09
        m = next(m for m in snapshot() if m.status == ComponentStatus.FAILURE_SYSTEM_LEVEL)
        assert list(m.src_topics) == ["/scan"] and m.msg == "scan silent"
        assert m.lifecycle_state == State.PRIMARY_STATE_INACTIVE
        comp.health_status.set_healthy()
        assert wait_for(lambda: snapshot()[-1].status == ComponentStatus.HEALTHY, 2)

        comp.trigger_activate()
        assert wait_for(lambda: snapshot()[-1].lifecycle_state == State.PRIMARY_STATE_ACTIVE, 2)
        n = beats_in(1.0)
        assert 7 <= n <= 13, n  # 10 Hz, not 100 Hz
        comp.trigger_deactivate()
        assert wait_for(lambda: snapshot()[-1].lifecycle_state == State.PRIMARY_STATE_INACTIVE,
                        2)
        n = beats_in(0.5)
        assert 3 <= n <= 7, n  # still beating while inactive
        comp.trigger_cleanup()
        time.sleep(0.15)
        assert beats_in(0.4) == 0  # unconfigured: silent


def test_default_heartbeat_is_4hz(ros_context) -> None:
    comp = BaseComponent("status_default", context=ros_context)
    try:
        assert comp.config.heartbeat_rate == 4.0
        comp.trigger_configure()
        assert comp._status_pub._timer.timer_period_ns == 250_000_000
    finally:
        comp.destroy_node()
