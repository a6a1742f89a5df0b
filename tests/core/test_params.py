"""Config ⇄ ROS parameters through the standard SetParameters/GetParameters services."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import pytest
from attrs import define, field

from sugarcoat.config import BaseAttrs, BaseComponentConfig, validators
from sugarcoat.core.component import BaseComponent
from tests.core.component_harness import Spinner, call_service, wait_for

pytestmark = pytest.mark.ros


@define(kw_only=True)
class Limits(BaseAttrs):
    max_speed: float = field(default=1.0, validator=validators.in_range(0.0, 5.0))


@define(kw_only=True)
class ParamConfig(BaseComponentConfig):
    speed: float = field(default=0.5, validator=validators.in_range(0.0, 2.0))
    enabled: bool = True
    mode: str = field(default="a", validator=validators.in_(["a", "b"]))
    ids: list[int] = field(factory=lambda: [1, 2])
    names: list[str] = field(factory=list)
    limits: Limits = field(factory=Limits)


class ParamComponent(BaseComponent):
    def __init__(self, component_name: str, config: ParamConfig | None = None, **kw: Any):
        super().__init__(component_name, config=config, **kw)


def pv(value: Any) -> Any:
    from rclpy.parameter import Parameter

    return Parameter("x", value=value).to_parameter_msg().value


@pytest.fixture
def setup(ros_context) -> Iterator[tuple[ParamComponent, Any]]:
    import rclpy

    comp = ParamComponent("param_comp", context=ros_context)
    caller = rclpy.create_node("param_caller", context=ros_context)
    with Spinner(ros_context, comp, caller):
        comp.trigger_configure()
        yield comp, caller


def set_params(caller: Any, **values: Any) -> list[Any]:
    from rcl_interfaces.msg import Parameter as ParameterMsg
    from rcl_interfaces.srv import SetParameters

    cli = caller.create_client(SetParameters, "/param_comp/set_parameters")
    req = SetParameters.Request(parameters=[ParameterMsg(name=k.replace("__", "."), value=pv(v))
                                            for k, v in values.items()])
    res = call_service(cli, req).results
    caller.destroy_client(cli)
    return list(res)


def test_every_field_declared_with_nested_dotted_names(setup) -> None:
    comp, _ = setup
    names = set(comp._params.names)
    assert {"speed", "enabled", "mode", "ids", "names", "limits.max_speed", "loop_rate",
            "heartbeat_rate", "fallback_rate", "log_level"} <= names
    assert comp.get_parameter("limits.max_speed").value == 1.0
    assert list(comp.get_parameter("ids").value) == [1, 2]


def test_valid_change_applies(setup) -> None:
    comp, caller = setup
    (r,) = set_params(caller, speed=1.5)
    assert r.successful
    assert comp.config.speed == 1.5
    (r,) = set_params(caller, speed=1)  # an int for a float field
    assert r.successful and comp.config.speed == 1.0 and isinstance(comp.config.speed, float)
    (r,) = set_params(caller, limits__max_speed=4.0)
    assert r.successful and comp.config.limits.max_speed == 4.0
    (r,) = set_params(caller, ids=[3, 4, 5])
    assert r.successful and comp.config.ids == [3, 4, 5]
    (r,) = set_params(caller, names=["x"])
    assert r.successful and comp.config.names == ["x"]


def test_invalid_change_refused_with_reason(setup) -> None:
    comp, caller = setup
    (r,) = set_params(caller, speed=3.0)
    assert not r.successful and "speed" in r.reason and "in_range" in r.reason
    assert comp.config.speed == 0.5 and comp.get_parameter("speed").value == 0.5
    (r,) = set_params(caller, speed="fast")
    assert not r.successful and comp.config.speed == 0.5
    (r,) = set_params(caller, enabled=1)
    assert not r.successful and comp.config.enabled is True
    (r,) = set_params(caller, mode="c")
    assert not r.successful and comp.config.mode == "a"
    (r,) = set_params(caller, limits__max_speed=9.0)
    assert not r.successful and comp.config.limits.max_speed == 1.0
    (r,) = set_params(caller, ids=["a"])
    assert not r.successful and comp.config.ids == [1, 2]


def test_strings_for_a_bool_field_are_refused_and_the_parameter_keeps_its_type(setup) -> None:
    from rclpy.parameter import Parameter

    comp, caller = setup
    for text in ("false", "False", "true", "maybe"):
        (r,) = set_params(caller, enabled=text)
        assert not r.successful, text
        assert "enabled: expected bool, got string" in r.reason, r.reason
    assert comp.config.enabled is True
    assert comp.get_parameter("enabled").type_ == Parameter.Type.BOOL
    (r,) = set_params(caller, enabled=False)
    assert r.successful and comp.config.enabled is False
    assert not comp.set_param("enabled", "true") and comp.config.enabled is False


def test_an_int_for_a_float_field_is_stored_as_a_double(setup) -> None:
    from rclpy.parameter import Parameter

    comp, caller = setup
    (r,) = set_params(caller, speed=1)
    assert r.successful and comp.config.speed == 1.0
    assert comp.get_parameter("speed").type_ == Parameter.Type.DOUBLE
    (r,) = set_params(caller, speed="1.0")
    assert not r.successful and "speed: expected float, got string" in r.reason


def test_empty_and_undeclared_names_are_refused_with_a_hint(setup) -> None:
    from rcl_interfaces.msg import Parameter as ParameterMsg
    from rcl_interfaces.srv import SetParameters, SetParametersAtomically

    comp, caller = setup
    cli = caller.create_client(SetParameters, "/param_comp/set_parameters")
    req = SetParameters.Request(parameters=[
        ParameterMsg(name="", value=pv(1.0)), ParameterMsg(name="sped", value=pv(1.0)),
        ParameterMsg(name="speed", value=pv(1.25))])
    empty, typo, good = call_service(cli, req).results
    assert not empty.successful and empty.reason == "empty parameter name"
    assert not typo.successful and "'sped'" in typo.reason and "did you mean 'speed'" in (
        typo.reason)
    assert good.successful and comp.config.speed == 1.25
    assert not comp.has_parameter("") and not comp.has_parameter("sped")
    cli2 = caller.create_client(SetParametersAtomically,
                                "/param_comp/set_parameters_atomically")
    res = call_service(cli2, SetParametersAtomically.Request(parameters=[
        ParameterMsg(name="speed", value=pv(0.5)), ParameterMsg(name="", value=pv(1))])).result
    assert not res.successful and "empty parameter name" in res.reason
    assert comp.config.speed == 1.25


def test_loop_rate_change_retimes_running_component(setup) -> None:
    comp, caller = setup
    steps: list[int] = []
    comp._execution_step = lambda: steps.append(1)  # type: ignore[method-assign]
    comp.trigger_activate()
    (r,) = set_params(caller, loop_rate=100.0)
    assert r.successful
    steps.clear()
    assert wait_for(lambda: len(steps) >= 30, 2.0)  # 20 Hz would take 1.5 s
    assert comp._runner._timer.timer_period_ns == 10_000_000


def test_set_param_action_goes_through_validation(setup) -> None:
    comp, _ = setup
    assert comp.set_param("speed", 0.25) and comp.config.speed == 0.25
    assert comp.get_parameter("speed").value == 0.25
    assert not comp.set_param("speed", 7.0) and comp.config.speed == 0.25
    assert not comp.set_param("unknown_field", 1.0)
    assert comp.set_params(["speed", "mode"], [0.75, "b"])
    assert (comp.config.speed, comp.config.mode) == (0.75, "b")
    assert not comp.set_params(["speed", "mode"], [0.1, "zzz"])  # all or nothing
    assert (comp.config.speed, comp.config.mode) == (0.75, "b")


def test_reconfigure_keeps_ros_parameters_in_step(setup) -> None:
    comp, caller = setup
    assert comp.reconfigure({"speed": 1.25, "ids": [], "limits": {"max_speed": 2.0}},
                            keep_alive=True)
    assert comp.get_parameter("speed").value == 1.25
    assert list(comp.get_parameter("ids").value) == []
    assert comp.get_parameter("limits.max_speed").value == 2.0
    (r,) = set_params(caller, ids=[7])
    assert r.successful and comp.config.ids == [7]
    assert comp.set_param("ids", []) and comp.config.ids == []
