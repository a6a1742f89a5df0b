"""msg_class_from_name and field_type: pure introspection of message classes."""

from __future__ import annotations

import pytest
from geometry_msgs.msg import Point, PoseStamped
from nav_msgs.msg import Odometry, Path
from sensor_msgs.msg import Imu, LaserScan
from std_msgs.msg import Float32, Float32MultiArray, Header
from std_srvs.srv import Trigger
from sugarcoat_interfaces.msg import ComponentStatus
from test_msgs.msg import Arrays, BasicTypes, BoundedSequences, Strings, UnboundedSequences

from sugarcoat.errors import ConditionError, TypeRegistryError
from sugarcoat.io.introspection import (
    FieldInfo,
    field_type,
    format_path,
    msg_class_from_name,
    parse_path,
    ros_name_of,
)


@pytest.mark.parametrize("name", ["std_msgs/msg/Float32", "std_msgs/Float32",
                                  "std_msgs.msg.Float32", " std_msgs/msg/Float32 "])
def test_msg_class_from_name_forms(name: str) -> None:
    assert msg_class_from_name(name) is Float32


def test_msg_class_from_name_other_kinds() -> None:
    assert msg_class_from_name("std_srvs/srv/Trigger") is Trigger
    assert msg_class_from_name("sugarcoat_interfaces/msg/ComponentStatus") is ComponentStatus


def test_msg_class_from_name_unknown_interface_suggests() -> None:
    with pytest.raises(TypeRegistryError) as err:
        msg_class_from_name("std_msgs/msg/Flaot32")
    assert "Flaot32" in str(err.value)
    assert "std_msgs/msg/Float32" in err.value.hint


def test_msg_class_from_name_missing_package() -> None:
    with pytest.raises(TypeRegistryError) as err:
        msg_class_from_name("no_such_pkg/msg/Thing")
    assert "not installed" in err.value.message
    assert "ros-jazzy-no-such-pkg" in err.value.hint


@pytest.mark.parametrize("bad", ["Float32", "std_msgs//Float32", "std_msgs/msg/", "a/b/c/d",
                                 "os/system", "std_msgs/msg/Float32; rm", 42])
def test_msg_class_from_name_malformed(bad: object) -> None:
    with pytest.raises(TypeRegistryError):
        msg_class_from_name(bad)  # type: ignore[arg-type]


def test_msg_class_from_name_rejects_non_interface_module() -> None:
    # Only `<pkg>.msg|srv|action` subpackages of installed packages are ever imported.
    with pytest.raises(TypeRegistryError):
        msg_class_from_name("os/path")
    with pytest.raises(TypeRegistryError):
        msg_class_from_name("std_msgs/action/Float32")  # std_msgs has no actions


def test_msg_class_from_name_never_imports_a_non_interface_module() -> None:
    import subprocess
    import sys

    code = (
        "import sys\n"
        "from sugarcoat.io.introspection import msg_class_from_name\n"
        "for name in ('antigravity/msg/X', 'this/msg/X', 'json/msg/X'):\n"
        "    try:\n"
        "        msg_class_from_name(name)\n"
        "    except Exception:\n"
        "        pass\n"
        "print(sorted({'antigravity', 'this', 'json'} & set(sys.modules)))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=60, check=True)
    imported = out.stdout.strip().splitlines()[-1]
    assert "antigravity" not in imported and "this" not in imported


def test_ros_name_of() -> None:
    assert ros_name_of(Float32) == "std_msgs/msg/Float32"
    assert ros_name_of(Trigger.Request) == "std_srvs/srv/Trigger_Request"


def test_field_type_scalars() -> None:
    assert field_type(Float32, ("data",)) == FieldInfo("float", float, False, None, "float",
                                                       path=("data",))
    info = field_type(BasicTypes, ("int32_value",))
    assert (info.kind, info.py_type, info.ros_type) == ("int", int, "int32")
    assert field_type(BasicTypes, ("bool_value",)).kind == "bool"
    assert field_type(BasicTypes, ("byte_value",)).kind == "bytes"
    assert field_type(BasicTypes, ("char_value",)).kind == "int"
    assert field_type(BasicTypes, ("float64_value",)).ros_type == "double"


def test_field_type_nested_path() -> None:
    info = field_type(Odometry, ("pose", "pose", "position", "x"))
    assert (info.kind, info.py_type, info.ros_type) == ("float", float, "double")
    assert info.path == ("pose", "pose", "position", "x")
    msg_info = field_type(Odometry, ("pose", "pose", "position"))
    assert msg_info.kind == "msg" and msg_info.msg_class is Point
    stamp = field_type(PoseStamped, ("header", "stamp", "sec"))
    assert (stamp.kind, stamp.ros_type) == ("int", "int32")
    assert field_type(PoseStamped, ("header", "stamp")).ros_type == "builtin_interfaces/Time"


def test_field_type_string_path_and_root() -> None:
    assert field_type(Odometry, "pose.pose.position.x").kind == "float"
    assert field_type(Path, "poses[2].pose.position.y").kind == "float"
    root = field_type(Header, ())
    assert root.kind == "msg" and root.msg_class is Header


def test_field_type_strings() -> None:
    assert field_type(Header, ("frame_id",)).kind == "str"
    bounded = field_type(Strings, ("bounded_string_value",))
    assert (bounded.kind, bounded.max_size, bounded.ros_type) == ("str", 22, "string<=22")


def test_field_type_sequences() -> None:
    seq = field_type(Float32MultiArray, ("data",))
    assert (seq.kind, seq.is_sequence, seq.py_type, seq.ros_type) == (
        "sequence", True, float, "sequence<float>")
    assert seq.element is not None and seq.element.kind == "float"
    assert field_type(Float32MultiArray, ("data", 0)).kind == "float"
    assert field_type(Float32MultiArray, ("data", 10_000)).kind == "float"  # unbounded
    strings = field_type(UnboundedSequences, ("string_values", 3))
    assert strings.kind == "str"
    poses = field_type(Path, ("poses",))
    assert poses.is_sequence and poses.msg_class is PoseStamped
    assert field_type(Path, ("poses", 0, "pose", "orientation", "w")).kind == "float"
    assert field_type(LaserScan, ("ranges",)).ros_type == "sequence<float>"


def test_field_type_fixed_arrays() -> None:
    cov = field_type(Imu, ("orientation_covariance",))
    assert (cov.kind, cov.array_size, cov.ros_type) == ("sequence", 9, "double[9]")
    assert field_type(Imu, ("orientation_covariance", 8)).kind == "float"
    assert field_type(Arrays, ("basic_types_values", 2, "int8_value")).kind == "int"
    with pytest.raises(ConditionError) as err:
        field_type(Imu, ("orientation_covariance", 9))
    assert err.value.path == "orientation_covariance[9]"
    assert err.value.expected == "0..8"


def test_field_type_bounded_sequence_index() -> None:
    bounded = field_type(BoundedSequences, ("int32_values",))
    assert bounded.max_size == 3
    field_type(BoundedSequences, ("int32_values", 2))
    with pytest.raises(ConditionError):
        field_type(BoundedSequences, ("int32_values", 3))


def test_field_type_unknown_field_names_segment_and_lists_fields() -> None:
    with pytest.raises(ConditionError) as err:
        field_type(Odometry, ("pose", "pose", "positon", "x"))
    exc = err.value
    assert exc.path == "pose.pose.positon"
    assert "'positon'" in exc.message
    assert "position" in exc.hint and "orientation" in exc.hint
    assert "did you mean 'position'" in exc.hint


def test_field_type_index_into_non_sequence() -> None:
    with pytest.raises(ConditionError) as err:
        field_type(Float32, ("data", 0))
    assert err.value.path == "data[0]"
    assert "not a sequence" in err.value.message
    with pytest.raises(ConditionError):
        field_type(Header, ("frame_id", 0))  # strings are not sequences
    with pytest.raises(ConditionError):
        field_type(Header, (0,))


def test_field_type_name_on_sequence_or_scalar() -> None:
    with pytest.raises(ConditionError) as err:
        field_type(Path, ("poses", "pose"))
    assert "poses[0].pose" in err.value.hint
    with pytest.raises(ConditionError):
        field_type(Float32, ("data", "x"))


def test_field_type_bad_segments() -> None:
    with pytest.raises(ConditionError):
        field_type(Float32MultiArray, ("data", True))
    with pytest.raises(ConditionError):
        field_type(Float32MultiArray, ("data", 1.0))  # type: ignore[arg-type]
    with pytest.raises(ConditionError):
        field_type(int, ("x",))


def test_parse_and_format_path() -> None:
    assert parse_path("poses[3].pose.position.x") == ("poses", 3, "pose", "position", "x")
    assert format_path(("poses", 3, "pose")) == "poses[3].pose"
    assert parse_path("data[-1]") == ("data", -1)
    for bad in ("a..b", ".a", "a[x]", "a b"):
        with pytest.raises(ConditionError):
            parse_path(bad)
