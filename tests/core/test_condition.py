"""Conditions: building, type checking, evaluation, serialisation (pure, no ROS)."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from std_msgs.msg import Bool, Float32, Float32MultiArray, Int32, String
from test_msgs.msg import Arrays

from sugarcoat.core.blackboard import EventBlackboardEntry
from sugarcoat.core.condition import (
    Condition,
    ConditionLogicOp,
    FieldCondition,
    LogicCondition,
    Operator,
    parse_path,
)
from sugarcoat.core.msg_field import MsgField
from sugarcoat.errors import ConditionError
from sugarcoat.io.topic import Topic

battery = Topic("/battery", "Float32")
count = Topic("/count", "Int32")
flag = Topic("/flag", "Bool")
text = Topic("/text", "String")
arr = Topic("/arr", "Float32MultiArray")
odom = Topic("/odom", "Odometry")
arrays = Topic("/arrays", Arrays)


def bb(**msgs):
    """Blackboard from keyword topics: bb(battery=Float32(...))."""
    return {f"/{k}": EventBlackboardEntry(m, timestamp=0.0) for k, m in msgs.items()}


def f32(v: float) -> Float32:
    return Float32(data=float(v))


def farr(*vals: float) -> Float32MultiArray:
    m = Float32MultiArray()
    m.data = [float(v) for v in vals]
    return m


def test_pure_modules_do_not_import_rclpy():
    code = ("import sys; import sugarcoat.core.condition, sugarcoat.core.event, "
            "sugarcoat.core.blackboard, sugarcoat.core.trace, sugarcoat.protocol.events,"
            "sugarcoat.core.action, sugarcoat.actions, sugarcoat.core.event_watcher;"
            "from sugarcoat.io.topic import Topic; t = Topic('/a', 'Float32'); c = t.msg.data < 1;"
            "sugarcoat.actions.build_action('log', {'msg': 'x ${a.data}'});"
            "print('rclpy' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=60, check=True)
    assert out.stdout.strip() == "False", out.stderr


def test_topic_msg_is_msgfield_root():
    root = battery.msg
    assert isinstance(root, MsgField) and root.path == () and root.topic is battery
    assert odom.msg.pose.pose.position.x.path == ("pose", "pose", "position", "x")
    assert arr.msg.data[0].path == ("data", 0)


@pytest.mark.parametrize(
    ("build", "value", "expected"),
    [
        (lambda: battery.msg.data == 5.0, 5.0, True),
        (lambda: battery.msg.data == 5, 5.0, True),  # int literal fine for a float field
        (lambda: battery.msg.data != 5.0, 5.0, False),
        (lambda: battery.msg.data < 20, 19.5, True),
        (lambda: battery.msg.data < 20, 20.0, False),
        (lambda: battery.msg.data <= 20, 20.0, True),
        (lambda: battery.msg.data > 20, 20.0, False),
        (lambda: battery.msg.data >= 20, 20.0, True),
        (lambda: battery.msg.data.is_in([1, 2.5]), 2.5, True),
        (lambda: battery.msg.data.is_in([1, 2.5]), 3.0, False),
        (lambda: battery.msg.data.not_in([1, 2.5]), 3.0, True),
    ],
)
def test_scalar_operators(build, value, expected):
    assert build().evaluate(bb(battery=f32(value))) is expected


@pytest.mark.parametrize(
    ("build", "data", "expected"),
    [
        (lambda: arr.msg.data.contains(3), (1, 3), True),
        (lambda: arr.msg.data.contains(4), (1, 3), False),
        (lambda: arr.msg.data.not_contains(4), (1, 3), True),
        (lambda: arr.msg.data.contains_any([4, 3]), (1, 3), True),
        (lambda: arr.msg.data.contains_any([4, 5]), (1, 3), False),
        (lambda: arr.msg.data.contains_all([1, 3]), (1, 3), True),
        (lambda: arr.msg.data.contains_all([1, 4]), (1, 3), False),
        (lambda: arr.msg.data.not_contains_any([4, 5]), (1, 3), True),
        (lambda: arr.msg.data.not_contains_any([1, 5]), (1, 3), False),
        (lambda: arr.msg.data.not_contains_all([1, 4]), (1, 3), True),
        (lambda: arr.msg.data.not_contains_all([1, 3]), (1, 3), False),
        (lambda: arr.msg.data == [1, 3], (1, 3), True),
        (lambda: arr.msg.data == [1, 3], (1, 3, 4), False),
        (lambda: arr.msg.data[0] > 0.5, (1, 3), True),
        (lambda: arr.msg.data[1] < 2, (1, 3), False),
        (lambda: arr.msg.data[-1] == 3, (1, 3), True),
        (lambda: arr.msg.data[5] > 0, (1, 3), False),  # missing element: False
    ],
)
def test_sequence_operators(build, data, expected):
    assert build().evaluate(bb(arr=farr(*data))) is expected


def test_string_contains_and_bool_truth():
    assert text.msg.data.contains("low").evaluate(bb(text=String(data="battery low")))
    assert not text.msg.data.contains("high").evaluate(bb(text=String(data="battery low")))
    assert flag.msg.data.is_true().evaluate(bb(flag=Bool(data=True)))
    assert not flag.msg.data.is_true().evaluate(bb(flag=Bool(data=False)))
    assert flag.msg.data.is_false().evaluate(bb(flag=Bool(data=False)))
    assert (~flag.msg.data).evaluate(bb(flag=Bool(data=False)))
    assert Event_bool_leaf().evaluate(bb(flag=Bool(data=True)))


def Event_bool_leaf():  # noqa: N802 - a field alone in & / | is "the field is true"
    return flag.msg.data & Condition.topic(flag)


def test_nested_field_and_fixed_array():
    o = Odometry()
    o.pose.pose.position.x = 2.0
    assert (odom.msg.pose.pose.position.x > 1.5).evaluate(bb(odom=o))
    a = Arrays()
    a.int32_values = [1, 2, 3]
    a.bool_values = [False, True, False]
    assert (arrays.msg.int32_values[2] == 3).evaluate(bb(arrays=a))
    assert arrays.msg.bool_values[1].is_true().evaluate(bb(arrays=a))
    assert arrays.msg.int32_values.contains(2).evaluate(bb(arrays=a))


@pytest.mark.parametrize(
    ("build", "path_part"),
    [
        (lambda: battery.msg.dta < 20, "/battery.dta"),
        (lambda: odom.msg.pose.pose.position.w > 1, "position.w"),
        (lambda: battery.msg.data < "20", "/battery.data"),
        (lambda: battery.msg.data == True, "/battery.data"),  # noqa: E712 - bool is not a number
        (lambda: count.msg.data == 2.5, "/count.data"),
        (lambda: count.msg.data == True, "/count.data"),  # noqa: E712
        (lambda: text.msg.data == 3, "/text.data"),
        (lambda: battery.msg.data.is_true(), "/battery.data"),
        (lambda: battery.msg.data.contains(1), "/battery.data"),
        (lambda: arr.msg.data.contains("x"), "/arr.data"),
        (lambda: arr.msg.data[0] == "x", "/arr.data[0]"),
        (lambda: battery.msg.data[0] > 1, "/battery.data"),
        (lambda: odom.msg.pose > 1, "/odom.pose"),
        (lambda: arrays.msg.int32_values[7] > 1, "/arrays.int32_values"),
        (lambda: battery.msg.data.is_in([1, "a"]), "/battery.data"),
        (lambda: battery.msg < 1, "/battery"),
    ],
)
def test_bad_paths_and_values_raise_naming_the_path(build, path_part):
    with pytest.raises(ConditionError) as info:
        build()
    assert path_part in (info.value.path or ""), info.value


def test_int_field_accepts_int_only_and_float_accepts_int():
    assert (count.msg.data == 3).evaluate(bb(count=Int32(data=3)))
    assert (battery.msg.data > 3).evaluate(bb(battery=f32(3.5)))


def test_logic_combinations_and_flattening():
    low = battery.msg.data < 20
    pos = count.msg.data > 0
    both = low & pos
    assert isinstance(both, LogicCondition) and both.logic_op is ConditionLogicOp.AND
    three = both & (text.msg.data == "x")
    assert len(three.children) == 3  # (a & b) & c is all(a, b, c)
    board = bb(battery=f32(10), count=Int32(data=1))
    assert both.evaluate(board)
    assert not (low & ~pos).evaluate(board)
    assert (~low | pos).evaluate(board)
    assert not (~low | ~pos).evaluate(board)
    assert Condition.negate(Condition.all([low, pos])).evaluate(board) is False
    assert Condition.any([~low, pos]).evaluate(board) is True


def test_multi_topic_condition_needs_a_message_on_each():
    c = (battery.msg.data < 20) | (count.msg.data > 0)
    assert not c.evaluate(bb(battery=f32(10)))  # /count never seen
    assert c.evaluate(bb(battery=f32(10), count=Int32(data=0)))
    assert [t.name for t in c.topics()] == ["/battery", "/count"]


def test_stale_data_counts_as_absent():
    t = Topic("/b2", "Float32", data_timeout=0.5)
    c = t.msg.data < 20
    board = {"/b2": EventBlackboardEntry(f32(1), timestamp=10.0)}
    assert c.evaluate(board, now=10.4)
    assert not c.evaluate(board, now=10.6)
    never = Topic("/b3", "Float32", data_timeout=0)
    board = {"/b3": EventBlackboardEntry(f32(1), timestamp=0.0)}
    assert (never.msg.data < 20).evaluate(board, now=1e6)


def test_topic_leaf_and_fresh_filter():
    c = (battery.msg.data >= 80) & ~Condition.topic(text)
    board = bb(battery=f32(90))
    assert c.evaluate(board)  # no alert message: "not alerts" holds
    board.update(bb(text=String(data="x")))
    assert not c.evaluate(board)
    assert c.evaluate(board, fresh=set())  # the alert was used already: not fresh
    assert (Condition.topic(battery) | Condition.topic(text)).evaluate(board)
    assert (Condition.topic(battery) | text).evaluate(board)  # a Topic is a leaf of | and &
    assert (text | (battery.msg.data < 1)).evaluate(board)
    assert not ((battery.msg.data < 1) & text).evaluate(board)


def test_constructors_match_operators():
    a = Condition.field(battery, "data", "<", 20)
    b = battery.msg.data < 20
    assert a.to_dict() == b.to_dict()
    c = Condition.field(arr, "data[0]", "is_in", [1, 2])
    assert c.path == ("data", 0) and c.op is Operator.IN
    assert Condition.field(arr, ("data",), "not contains", 1).op is Operator.NOT_CONTAINS
    with pytest.raises(ConditionError):
        Condition.field(battery, "data", "~=", 1)
    with pytest.raises(ConditionError):
        parse_path("pose..x")


def test_to_dict_from_dict_round_trip():
    c = ((battery.msg.data < 20) & arr.msg.data.contains_any([1, 2])) | ~Condition.topic(text)
    d = c.to_dict()
    json.dumps(d)
    again = Condition.from_dict(json.loads(json.dumps(d)))
    assert again.to_dict() == d
    board = bb(battery=f32(10), arr=farr(2))
    assert again.evaluate(board) == c.evaluate(board) is True
    by_name = Condition.from_dict({"kind": "field", "topic": "/battery", "path": ["data"],
                                   "op": "<", "value": 3}, topics={"/battery": battery})
    assert by_name.evaluate(bb(battery=f32(1)))


def test_truthiness_is_refused():
    with pytest.raises(ConditionError):
        bool(battery.msg.data < 20)
    with pytest.raises(ConditionError):
        bool(battery.msg.data)


def test_values_for_traces_and_str():
    c = (battery.msg.data < 20) & (count.msg.data > 0)
    assert c.values(bb(battery=f32(10), count=Int32(data=4))) == {"/battery.data": 10.0,
                                                                   "/count.data": 4}
    assert str(c) == "/battery.data < 20 and /count.data > 0"


def test_twist_nested_int_literal():
    c = Topic("/cmd", Twist).msg.linear.x >= 0
    t = Twist()
    t.linear.x = 0.0
    assert c.evaluate({"/cmd": EventBlackboardEntry(t)})


def test_msg_field_does_not_import_condition() -> None:
    """The condition <-> msg_field cycle is gone: condition imports msg_field and gives
    MsgField the classes its operators build (every import counted, lazy and
    TYPE_CHECKING ones too)."""
    import ast
    from pathlib import Path

    import sugarcoat.core.msg_field as mf

    tree = ast.parse(Path(mf.__file__).read_text())
    imported = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
    imported |= {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    assert not any((m or "").endswith("condition") for m in imported), imported
    assert isinstance(battery.msg.data < 1, FieldCondition)
