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
        ((event, actions),) = node._event_actions
        assert event.name == "go"
        assert [a.name for a in actions] == ["hosted_sink.ping"]
        assert actions[0]() is True
    finally:
        node.destroy_node()


@pytest.mark.ros
def test_unknown_hosted_action_is_a_launch_error(ros_context) -> None:
    with pytest.raises(LaunchError, match="no action 'destroy_node'"):
        _spec("destroy_node").build(context=ros_context)
