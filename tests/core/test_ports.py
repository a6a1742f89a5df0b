"""Port declarations (upstream's AllowedTopics): checked by the constructor (no ROS)."""

from __future__ import annotations

import pytest

from sugarcoat.core.component import BaseComponent
from sugarcoat.core.ports import AllowedTopics, check_ports
from sugarcoat.demo.battery import BatterySimulator
from sugarcoat.errors import ComponentError
from sugarcoat.io import Topic

F32, STR = "std_msgs/msg/Float32", "std_msgs/msg/String"


class TwoPorts(BaseComponent):
    allowed_inputs = {"level": AllowedTopics("level", ["Float32"], number_required=1,
                                             number_optional=1),
                      "note": AllowedTopics("note", ["String"], number_required=0,
                                            number_optional=1)}


def test_check_ports_counts_and_types() -> None:
    ports = TwoPorts.allowed_inputs
    assert check_ports(ports, [F32], "input") == []
    assert check_ports(ports, [F32, STR, F32], "input") == []
    issues = check_ports(ports, [STR], "input")
    assert [i.index for i in issues] == [None] and "missing input" in issues[0].message
    issues = check_ports(ports, [F32, F32, F32], "input")
    assert issues[0].index == 2 and "too many" in issues[0].message
    issues = check_ports(ports, [F32, "sensor_msgs/msg/Imu"], "input")
    assert issues[0].index == 1 and "not accepted" in issues[0].message
    assert check_ports(None, [STR], "input") == []


def test_constructor_checks_the_ports() -> None:
    level = Topic(name="lvl", msg_type="Float32")
    TwoPorts("ports_ok", inputs=[level])
    with pytest.raises(ComponentError) as ei:
        TwoPorts("ports_bad", inputs=[Topic(name="t", msg_type="Imu")])
    assert ei.value.path == "ports_bad.inputs[0]" and "not accepted" in ei.value.message
    with pytest.raises(ComponentError, match="missing input"):
        TwoPorts("ports_missing")
    with pytest.raises(ComponentError, match="String is not accepted"):
        BatterySimulator("battery_port", outputs=[Topic(name="a", msg_type="String")])
