"""BaseComponent construction and transition errors: clear errors, never a crash."""

from __future__ import annotations

from typing import Any

import pytest
from attrs import define, field

from sugarcoat.config import BaseComponentConfig, validators
from sugarcoat.core.component import BaseComponent
from sugarcoat.errors import ComponentError, ConfigError
from tests.core.component_harness import Spinner, wait_for


@define(kw_only=True)
class SpeedConfig(BaseComponentConfig):
    speed: float = field(default=1.0, validator=validators.in_range(0.0, 2.0))


class Hooked(BaseComponent):
    def __init__(self, component_name: str, config: SpeedConfig | None = None, **kw: Any):
        super().__init__(component_name, config=config, **kw)
        self.fail_in: str | None = None
        self.calls: list[str] = []

    def _hook(self, name: str) -> None:
        self.calls.append(name)
        if self.fail_in == name:
            raise RuntimeError(f"{name} failed on purpose")

    def custom_on_configure(self) -> None:
        self._hook("configure")

    def custom_on_activate(self) -> None:
        self._hook("activate")

    def custom_on_deactivate(self) -> None:
        self._hook("deactivate")

    def custom_on_cleanup(self) -> None:
        self._hook("cleanup")

    def custom_on_shutdown(self) -> None:
        self._hook("shutdown")


def test_built_before_rclpy_init_needs_it_for_ros_use() -> None:
    """Construction is ROS-free (upstream recipes build components before rclpy.init());
    a ROS use before ROS is up says what to do, and getattr(..., default) keeps working."""
    from rclpy.lifecycle import LifecycleNode

    comp = Hooked("no_init_comp", config={"speed": 1.5})
    assert isinstance(comp, LifecycleNode) and not comp.has_ros_node
    assert comp.get_name() == "no_init_comp" and comp.lifecycle_state == "unconfigured"
    assert comp.config.speed == 1.5 and comp.get_fully_qualified_name() == "/no_init_comp"
    with pytest.raises(ComponentError, match="rclpy.init"):
        comp.start()
    with pytest.raises(ComponentError, match="rclpy.init"):
        comp.rclpy_init_node()
    assert getattr(comp, "executor", "none") == "none"
    with pytest.raises(ComponentError, match="ROS node name"):
        BaseComponent("bad-name")
    comp.destroy_node()
    assert comp.lifecycle_state == "finalized"


@pytest.mark.ros
def test_built_before_rclpy_init_gets_its_node_later(ros_context) -> None:
    comp = Hooked("late_node_comp")
    comp.rclpy_init_node(context=ros_context)
    assert comp.has_ros_node and comp.context is ros_context
    with Spinner(ros_context, comp):
        assert comp.start() and comp.lifecycle_state == "active"
        assert comp.calls == ["configure", "activate"]


@pytest.mark.ros
def test_bad_name_and_bad_config(ros_context) -> None:
    with pytest.raises(ComponentError, match="ROS node name"):
        BaseComponent("bad-name", context=ros_context)
    with pytest.raises(ConfigError) as ei:
        Hooked("cfg_comp", config={"speed": 9.0}, context=ros_context)
    assert ei.value.issues[0].path == "config.speed"
    with pytest.raises(ConfigError):
        Hooked("cfg_comp2", config=BaseComponentConfig(), context=ros_context)  # wrong class


@pytest.mark.ros
@pytest.mark.parametrize("where", ["configure", "activate"])
def test_failing_hook_fails_the_transition_only(ros_context, where: str) -> None:
    comp = Hooked("hook_comp", context=ros_context)
    comp.fail_in = where
    with Spinner(ros_context, comp):
        ok = comp.start()
        assert ok is False
        expected = "unconfigured" if where == "configure" else "inactive"
        assert comp.lifecycle_state == expected
        comp.fail_in = None
        assert comp.start() and comp.lifecycle_state == "active"


@pytest.mark.ros
def test_hooks_order_and_shutdown_from_active(ros_context) -> None:
    comp = Hooked("order_comp", context=ros_context)
    with Spinner(ros_context, comp):
        assert comp.start()
        assert comp.restart()
        assert comp.stop()
        comp.trigger_cleanup()
        assert comp.start()
        comp.trigger_shutdown()
        assert comp.lifecycle_state == "finalized"
        assert wait_for(lambda: comp.calls[-1] == "shutdown", 1)
    assert comp.calls == ["configure", "activate", "deactivate", "activate", "deactivate",
                          "cleanup", "configure", "activate", "shutdown"]


@pytest.mark.ros
def test_invalid_transitions_from_actions_return_false(ros_context) -> None:
    comp = Hooked("inv_comp", context=ros_context)
    with Spinner(ros_context, comp):
        assert comp._trigger(3) is False  # activate while unconfigured
        assert comp.lifecycle_state == "unconfigured"
        assert comp.stop() is True  # nothing to stop
        comp.trigger_shutdown()
        assert comp.start() is False  # finalized
