"""Action: live values, naming, ownership, binding (pure, no ROS)."""

from __future__ import annotations

import pytest
from geometry_msgs.msg import Twist
from std_msgs.msg import Float32, Float32MultiArray, String

from sugarcoat import actions
from sugarcoat.core.action import Action, import_interface, is_system_action
from sugarcoat.errors import ActionError
from sugarcoat.io.topic import Topic

battery = Topic("/battery", "Float32")
cmd = Topic("/robot/cmd_vel", Twist)
arr = Topic("/arr", "Float32MultiArray")


def echo(*args, **kwargs):
    return args, kwargs


def msgs():
    t = Twist()
    t.linear.x = 0.25
    a = Float32MultiArray()
    a.data = [4.0, 5.0]
    return {"/battery": Float32(data=12.5), "/robot/cmd_vel": t, "/arr": a}


def test_no_live_values_passes_arguments_through():
    a = Action(echo, args=(1, "plain"), kwargs={"k": [1, 2]})
    assert not a.has_live_values
    assert a() == ((1, "plain"), {"k": [1, 2]})
    assert a(msgs()) == ((1, "plain"), {"k": [1, 2]})


def test_msgfield_live_values_keep_their_type():
    a = Action(echo, args=(battery.msg.data, arr.msg.data[1]),
               kwargs={"x": cmd.msg.linear.x, "deep": {"l": [battery.msg.data]}})
    assert a.has_live_values and [f.path for f in a.live_fields()][:2] == [("data",),
                                                                          ("data", 1)]
    args, kwargs = a(msgs())
    assert args == (12.5, 5.0) and isinstance(args[0], float)
    assert kwargs == {"x": 0.25, "deep": {"l": [12.5]}}


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("${/battery.data}", 12.5),
        ("${battery.data}", 12.5),
        ("${ battery.data }", 12.5),
        ("${cmd_vel.linear.x}", 0.25),       # last segment of /robot/cmd_vel
        ("${/robot/cmd_vel.linear.x}", 0.25),
        ("${arr.data[0]}", 4.0),
        ("battery ${battery.data}%", "battery 12.5%"),
        ("${battery.data} and ${cmd_vel.linear.x}", "12.5 and 0.25"),
        ("no live value here", "no live value here"),
    ],
)
def test_string_live_values(text, expected):
    assert Action(echo, kwargs={"v": text})(msgs())[1]["v"] == expected


def test_aliases_map_system_file_keys_to_topic_names():
    a = Action(echo, kwargs={"v": "${bat.data}"}, topic_aliases={"bat": "/battery"})
    assert a(msgs())[1]["v"] == 12.5


def test_missing_live_values():
    exact = Action(echo, kwargs={"v": "${battery.data}"}, name="needs_data")
    with pytest.raises(ActionError) as info:
        exact()  # a fallback calls with no message
    assert info.value.path == "needs_data"
    with pytest.raises(ActionError):
        Action(echo, args=(battery.msg.data,))({"/other": String(data="x")})
    with pytest.raises(ActionError):
        Action(echo, kwargs={"v": "${battery.nope}"})(msgs())
    # inside a longer string an unavailable value is left as written
    assert Action(echo, kwargs={"v": "at ${battery.data}"})()[1]["v"] == "at ${battery.data}"


def test_names_and_ownership():
    class Comp:
        def get_name(self) -> str:
            return "driver"

        def halt(self) -> bool:
            return True

    c = Comp()
    a = Action(c.halt)
    assert a.component is c and a.component_name == "driver" and a.name == "driver.halt"
    assert a() is True
    assert Action(echo).component_name is None and Action(echo).name == "echo"
    assert Action(echo, name="custom").name == "custom"
    assert Action(echo, args=5)() == ((5,), {})
    with pytest.raises(ActionError):
        Action("not callable")


def test_system_actions_are_marked_and_need_binding():
    log = actions.log("hi")
    assert log.is_system_action and log.system_name == "log"
    assert is_system_action(actions.log) and not is_system_action(echo)
    with pytest.raises(ActionError, match="not bound"):
        log()

    class Ctx:
        class _L:
            def info(self, text):
                self.text = text

        logger = _L()

    assert log.bind(Ctx())() == "hi" and Ctx.logger.text == "hi"


def test_import_interface():
    from std_srvs.srv import Trigger

    assert import_interface("std_srvs/srv/Trigger") is Trigger
    assert import_interface("std_srvs/Trigger") is Trigger
    assert import_interface(Trigger) is Trigger
    with pytest.raises(ActionError):
        import_interface("std_srvs/srv/Nope")
    with pytest.raises(ActionError):
        import_interface("os; rm -rf")
