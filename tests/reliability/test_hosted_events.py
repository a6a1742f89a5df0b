"""Regression (found by test_faults): events whose actions are all one component's own
were dropped — ``build_launcher`` put them on ``ComponentSpec.events``, which the
description neither serialised nor attached, so they never fired in either mode."""

from __future__ import annotations

import pytest

from sugarcoat.core.event import Event
from sugarcoat.errors import LaunchError
from sugarcoat.io.topic import Topic
from sugarcoat.launch.description import ComponentSpec

SINK = "tests.reliability.faulty:Sink"


def _spec(method: str = "ping") -> ComponentSpec:
    topic = Topic("/hosted/cmd", "String")
    event = Event(topic.msg.data == "go", name="go")
    return ComponentSpec("hosted_sink", SINK, inputs=[topic.to_dict()], events=[
        {"event": event.to_dict(), "actions": [{"method": method, "kwargs": {}}]}])


def test_events_survive_the_json_description() -> None:
    spec = _spec()
    back = ComponentSpec.from_json(spec.to_json())
    assert back.events == spec.events
    assert "events" not in ComponentSpec("x", SINK).to_dict()  # unchanged when none


@pytest.mark.ros
def test_build_attaches_the_hosted_events(ros_context) -> None:
    node = _spec().build(context=ros_context)
    try:
        ((event, actions),) = node.hosted_events
        assert event.name == "go"
        assert [a.name for a in actions] == ["hosted_sink.ping"]
        assert actions[0]() is True
    finally:
        node.destroy_node()


@pytest.mark.ros
def test_unknown_hosted_action_is_a_launch_error(ros_context) -> None:
    with pytest.raises(LaunchError, match="no action 'destroy_node'"):
        _spec("destroy_node").build(context=ros_context)


HOSTED_LIVE = """version: 1
name: hosted_live
topics:
  level: {name: /hosted_battery_level, type: Float32}
components:
  battery:
    type: demo.battery
    outputs: [level]
events:
  refill:
    when: level.data < 50.0
    do: {action: battery.recharge, args: {level: "${level.data}"}}
"""


@pytest.mark.ros
def test_hosted_live_value_by_topic_key(ros_context, tmp_path) -> None:
    """``${level.data}`` names the topic *key* (``level``), not the topic's last name
    segment (``hosted_battery_level``): a hosted action must resolve it like the Monitor's."""
    from std_msgs.msg import Float32

    from sugarcoat.system.build import build_launcher
    from sugarcoat.system.validate import validate_file

    path = tmp_path / "hosted_live.yaml"
    path.write_text(HOSTED_LIVE)
    result = validate_file(path)
    assert result.ok(), [d.to_text() for d in result.diagnostics]
    built = build_launcher(result.model, mode="threads")
    (spec,) = built.launcher.components
    assert spec.events, "refill is hosted by battery"
    node = ComponentSpec.from_json(spec.to_json()).build(context=ros_context)
    try:
        ((event, actions),) = node.hosted_events
        assert actions[0]({"/hosted_battery_level": Float32(data=42.0)}) is True
        assert node.level == pytest.approx(42.0)
    finally:
        node.destroy_node()
