"""Upstream helpers: got_all_inputs, add_execute_once/in_loop, safe_restart, log levels."""

from __future__ import annotations

import threading

import pytest

from sugarcoat.config import BaseComponentConfig
from sugarcoat.errors import ComponentError, LaunchError
from sugarcoat.io import Topic
from sugarcoat.launch import Launcher
from tests.core.component_harness import wait_for
from tests.upstream.comps import MarkConfig, Talker


class Counter(Talker):
    pass


def test_got_all_inputs_before_any_message_and_unknown_names() -> None:
    a, b = Topic(name="/h_a", msg_type="String"), Topic(name="/h_b", msg_type="String")
    comp = Counter("helpers_inputs", inputs=[a, b], outputs=[a])
    assert not comp.got_all_inputs()
    assert comp.get_missing_inputs() == ["/h_a", "/h_b"]
    assert comp.got_all_inputs(inputs_to_exclude=["/h_a", "/h_b"])
    with pytest.raises(ComponentError, match="no input named"):
        comp.got_all_inputs(inputs_to_check=["/nope"])


def test_ros_log_level_per_package() -> None:
    comp = Counter("helpers_log", outputs=[Topic(name="/h_log", msg_type="String")])
    la = Launcher()
    la.add_pkg(components=[comp], ros_log_level="debug")
    assert comp.config.log_level == "debug"
    with pytest.raises(LaunchError, match="ros_log_level"):
        Launcher().add_pkg(components=[comp], ros_log_level="loud")


@pytest.mark.ros
def test_execute_once_in_loop_got_all_inputs_and_safe_restart() -> None:
    topic = Topic(name="/h_loop", msg_type="String")
    comp = Counter("helpers_loop", inputs=[topic], outputs=[topic],
                   config=MarkConfig(loop_rate=20.0, mark="x"))
    once: list[int] = []
    loops: list[int] = []
    failing_ran = threading.Event()

    def failing() -> None:
        failing_ran.set()
        raise RuntimeError("helper failed")

    comp.add_execute_once(lambda: once.append(1))
    comp.add_execute_in_loop(lambda: loops.append(1))
    comp.add_execute_once(failing)
    la = Launcher(activation_timeout=20.0)
    la.add_pkg(components=[comp], events_actions={})
    try:
        la.start()
        assert wait_for(lambda: len(loops) >= 5, timeout=10.0)
        assert once == [1] and failing_ran.is_set()
        assert "helper failed" in comp.health_status.message  # reported, loop goes on
        assert wait_for(comp.got_all_inputs, timeout=10.0)
        with comp.safe_restart():
            assert comp.lifecycle_state == "inactive"
            count = len(loops)
        assert comp.lifecycle_state == "active"
        assert wait_for(lambda: len(loops) > count, timeout=10.0)
    finally:
        la.stop()
    assert isinstance(comp.config, BaseComponentConfig)
