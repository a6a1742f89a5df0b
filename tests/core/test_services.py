"""ExecuteMethod, ConfigureFromFile and ReplaceTopic called from another node."""

from __future__ import annotations

import json
from collections.abc import Iterator
from typing import Any

import pytest
from attrs import define, field

from sugarcoat.config import BaseComponentConfig, validators
from sugarcoat.core.component import BaseComponent
from sugarcoat.utils import component_action, component_fallback
from tests.core.component_harness import Spinner, call_service, wait_for

pytestmark = pytest.mark.ros


@define(kw_only=True)
class SvcConfig(BaseComponentConfig):
    gain: float = field(default=1.0, validator=validators.in_range(0.0, 10.0))


class SvcComponent(BaseComponent):
    def __init__(self, component_name: str, config: SvcConfig | None = None, **kw: Any) -> None:
        super().__init__(component_name, config=config, **kw)
        self.calls: list[Any] = []

    @component_action
    def ok(self) -> bool:
        return True

    @component_action
    def nope(self) -> bool:
        return False

    @component_action
    def nothing(self) -> None:
        self.calls.append("nothing")

    @component_action
    def value(self, x: int, y: int = 2) -> bool:  # returns a non-bool on purpose
        return {"sum": x + y}  # type: ignore[return-value]

    @component_action
    def unserialisable(self) -> bool:
        return object()  # type: ignore[return-value]

    @component_action
    def boom(self) -> bool:
        raise RuntimeError("kaput")

    @component_action(active=True)
    def only_active(self) -> bool:
        return True

    @component_fallback
    def heal(self) -> bool:
        return True

    def not_an_action(self) -> bool:
        self.calls.append("not_an_action")
        return True


@pytest.fixture
def setup(ros_context) -> Iterator[tuple[SvcComponent, Any]]:
    import rclpy

    comp = SvcComponent("svc_comp", context=ros_context)
    caller = rclpy.create_node("svc_caller", context=ros_context)
    with Spinner(ros_context, comp, caller):
        assert comp.trigger_configure().name == "SUCCESS"
        yield comp, caller


def execute(caller: Any, name: str, kwargs: Any = None, raw: str | None = None) -> Any:
    from sugarcoat_interfaces.srv import ExecuteMethod

    if not hasattr(caller, "_exec_client"):
        caller._exec_client = caller.create_client(ExecuteMethod, "/svc_comp/execute_method")
    req = ExecuteMethod.Request(name=name,
                                kwargs_json=raw if raw is not None else json.dumps(kwargs or {}))
    return call_service(caller._exec_client, req)


def test_execute_method_reply_cases(setup) -> None:
    comp, caller = setup
    r = execute(caller, "ok")
    assert (r.success, r.response_json, r.error_msg) == (True, "true", "")
    r = execute(caller, "nope")
    assert not r.success and r.error_msg.startswith("action returned False")
    r = execute(caller, "nothing")
    assert (r.success, r.response_json) == (True, "") and comp.calls == ["nothing"]
    r = execute(caller, "value", {"x": 1})
    assert r.success and json.loads(r.response_json) == {"sum": 3}
    r = execute(caller, "unserialisable")
    assert not r.success and r.error_msg.startswith("result not serialisable")
    r = execute(caller, "boom")
    assert not r.success and "RuntimeError: kaput" in r.error_msg
    assert r.error_msg.startswith("action raised")


def test_execute_method_refuses_unknown_and_bad_arguments(setup) -> None:
    comp, caller = setup
    r = execute(caller, "not_an_action")
    assert not r.success and "does not have an action named 'not_an_action'" in r.error_msg
    assert "ok" in r.error_msg and "restart" in r.error_msg  # lists what is available
    assert comp.calls == []  # never called
    r = execute(caller, "destroy_node")
    assert not r.success and r.error_msg.startswith("unknown action")
    r = execute(caller, "value", {"z": 1})
    assert not r.success and r.error_msg.startswith("bad arguments")
    r = execute(caller, "value", raw="[1, 2]")
    assert not r.success and r.error_msg.startswith("invalid kwargs")
    r = execute(caller, "value", raw="{not json")
    assert not r.success and r.error_msg.startswith("invalid kwargs")


def test_execute_method_lifecycle_rules_and_builtins(setup) -> None:
    comp, caller = setup
    r = execute(caller, "only_active")  # component is inactive
    assert not r.success and "LifecycleError" in r.error_msg
    assert execute(caller, "heal").success  # a fallback works when inactive
    assert execute(caller, "start").success and comp.lifecycle_state == "active"
    assert execute(caller, "only_active").success
    r = execute(caller, "set_param", {"name": "gain", "value": 2.5})
    assert r.success and comp.config.gain == 2.5
    r = execute(caller, "set_param", {"name": "gain", "value": 50.0})
    assert not r.success and comp.config.gain == 2.5
    r = execute(caller, "reconfigure", {"new_config": {"gain": 3.0}, "keep_alive": True})
    assert r.success and comp.config.gain == 3.0 and comp.lifecycle_state == "active"
    r = execute(caller, "reconfigure", {"new_config": {"gain": "x"}})
    assert not r.success and "ConfigError" in r.error_msg and comp.config.gain == 3.0
    r = execute(caller, "restart", {"wait_time": 0.01})
    assert r.success and comp.lifecycle_state == "active"
    assert execute(caller, "stop").success and comp.lifecycle_state == "inactive"


def test_configure_from_file(setup, tmp_path) -> None:
    from sugarcoat_interfaces.srv import ConfigureFromFile

    comp, caller = setup
    cli = caller.create_client(ConfigureFromFile, "/svc_comp/configure_from_file")
    good = tmp_path / "c.yaml"
    good.write_text("/**:\n  fallback_rate: 3.0\nsvc_comp:\n  gain: 4.0\n")
    r = call_service(cli, ConfigureFromFile.Request(path=str(good), keep_alive=True))
    assert r.success, r.error_msg
    assert (comp.config.gain, comp.config.fallback_rate) == (4.0, 3.0)
    assert comp.get_parameter("gain").value == 4.0  # parameters follow the config
    bad = tmp_path / "bad.toml"
    bad.write_text("[svc_comp]\ngain = 11.0\n")
    r = call_service(cli, ConfigureFromFile.Request(path=str(bad), keep_alive=True))
    assert not r.success and "gain" in r.error_msg and comp.config.gain == 4.0
    r = call_service(cli, ConfigureFromFile.Request(path=str(tmp_path / "none.yaml")))
    assert not r.success and "cannot read" in r.error_msg


def test_replace_topic(ros_context) -> None:
    import rclpy
    from std_msgs.msg import Float32
    from sugarcoat_interfaces.srv import ReplaceTopic

    from sugarcoat.io.topic import Topic

    comp = SvcComponent("svc_comp", context=ros_context)
    comp._wiring.inputs.append(Topic(name="/rt_in_old", msg_type="Float32"))
    caller = rclpy.create_node("svc_caller", context=ros_context)
    pub = caller.create_publisher(Float32, "/rt_in_new", 10)
    with Spinner(ros_context, comp, caller):
        comp.trigger_configure()
        cli = caller.create_client(ReplaceTopic, "/svc_comp/replace_topic")
        r = call_service(cli, ReplaceTopic.Request(direction="input", old_name="/rt_in_old",
                                                   new_name="/rt_in_new", keep_alive=True))
        assert r.success, r.error_msg
        assert list(comp.callbacks) == ["/rt_in_new"]
        assert wait_for(lambda: pub.get_subscription_count() > 0, 5)
        pub.publish(Float32(data=7.0))
        assert wait_for(lambda: comp.callbacks["/rt_in_new"].got_msg, 5)
        r = call_service(cli, ReplaceTopic.Request(direction="input", old_name="/nope",
                                                   new_name="/x"))
        assert not r.success and "no input topic named '/nope'" in r.error_msg
        r = call_service(cli, ReplaceTopic.Request(direction="sideways", old_name="/rt_in_new",
                                                   new_name="/x"))
        assert not r.success


def test_namespace_does_not_block_anything(ros_context) -> None:
    import rclpy
    from sugarcoat_interfaces.msg import ComponentStatus
    from sugarcoat_interfaces.srv import ExecuteMethod

    comp = SvcComponent("ns_comp", namespace="/robot1", context=ros_context)
    caller = rclpy.create_node("ns_caller", context=ros_context)
    seen: list[Any] = []
    caller.create_subscription(ComponentStatus, "/robot1/ns_comp/status", seen.append, 10)
    with Spinner(ros_context, comp, caller):
        cli = caller.create_client(ExecuteMethod, "/robot1/ns_comp/execute_method")
        comp.trigger_configure()
        r = call_service(cli, ExecuteMethod.Request(name="start", kwargs_json="{}"))
        assert r.success and comp.lifecycle_state == "active"
        assert wait_for(lambda: bool(seen), 5)
        assert comp.get_fully_qualified_name() == "/robot1/ns_comp"
