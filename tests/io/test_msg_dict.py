"""msg_from_dict / msg_to_dict: strict, typed, round-tripping."""

from __future__ import annotations

import array
import json
import math

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import Point, PoseStamped
from nav_msgs.msg import Path
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import Image, Imu
from std_msgs.msg import ByteMultiArray, Float32MultiArray, Header, String
from test_msgs.msg import Arrays, BasicTypes, BoundedSequences, Strings, UnboundedSequences

from sugarcoat.errors import TopicError
from sugarcoat.io.msg_dict import FLOAT32_MAX, MessageConversionError, msg_from_dict, msg_to_dict


def test_nested_dict_builds_message() -> None:
    msg = msg_from_dict(PoseStamped, {"header": {"frame_id": "map", "stamp": {"sec": 3}},
                                      "pose": {"position": {"x": 1, "y": 2.5}}})
    assert isinstance(msg, PoseStamped)
    assert msg.header.frame_id == "map" and msg.header.stamp.sec == 3
    assert msg.pose.position.x == 1.0 and isinstance(msg.pose.position.x, float)
    assert msg.pose.orientation.w == 1.0  # defaults kept


def test_ready_instances_pass_through() -> None:
    point = Point(x=1.0)
    assert msg_from_dict(Point, point) is point
    msg = msg_from_dict(PoseStamped, {"pose": {"position": point}})
    assert msg.pose.position.x == 1.0


def test_unknown_field_names_it_and_lists_valid() -> None:
    with pytest.raises(MessageConversionError) as err:
        msg_from_dict(PoseStamped, {"pose": {"positon": {"x": 1.0}}})
    exc = err.value
    assert isinstance(exc, TopicError)
    assert exc.path == "pose.positon"
    assert "'positon'" in exc.message
    assert "did you mean 'position'" in exc.hint and "orientation" in exc.hint


def test_path_prefix() -> None:
    with pytest.raises(MessageConversionError) as err:
        msg_from_dict(String, {"date": "x"}, path="events.e.do[0].msg")
    assert err.value.path == "events.e.do[0].msg.date"


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("bool_value", 1),
        ("bool_value", "true"),
        ("int32_value", 1.0),
        ("int32_value", True),
        ("int32_value", "3"),
        ("int8_value", 128),
        ("uint8_value", -1),
        ("uint64_value", 2**64),
        ("float32_value", 1e39),
        ("float32_value", "1.0"),
        ("float64_value", False),
        ("byte_value", 256),
        ("byte_value", b"ab"),
    ],
)
def test_scalar_type_and_range_errors(field: str, value: object) -> None:
    with pytest.raises(MessageConversionError) as err:
        msg_from_dict(BasicTypes, {field: value})
    assert err.value.path == field


def test_scalar_accepts() -> None:
    msg = msg_from_dict(BasicTypes, {"bool_value": np.bool_(True), "int8_value": -128,
                                     "uint64_value": 2**64 - 1, "float32_value": float("inf"),
                                     "float64_value": np.float32(0.5), "byte_value": 7,
                                     "char_value": 65, "int16_value": np.int16(-3)})
    assert msg.bool_value is True and msg.uint64_value == 2**64 - 1
    assert msg.byte_value == b"\x07" and msg.char_value == 65
    assert msg_from_dict(BasicTypes, {"byte_value": b"\xff"}).byte_value == b"\xff"


def test_strings() -> None:
    assert msg_from_dict(Strings, {"bounded_string_value": "x" * 22}).bounded_string_value
    with pytest.raises(MessageConversionError) as err:
        msg_from_dict(Strings, {"bounded_string_value": "x" * 23})
    assert err.value.path == "bounded_string_value"
    with pytest.raises(MessageConversionError):
        msg_from_dict(String, {"data": 5})
    with pytest.raises(MessageConversionError) as err:
        msg_from_dict(UnboundedSequences, {"string_values": ["ok", "a\x00b"]})
    assert err.value.path == "string_values[1]" and "NUL" in err.value.message
    with pytest.raises(MessageConversionError) as err:  # rclpy could not serialise it
        msg_from_dict(UnboundedSequences, {"string_values": ["\ud800"]})
    assert err.value.path == "string_values[0]" and "UTF-8" in err.value.message


def test_sequences() -> None:
    msg = msg_from_dict(UnboundedSequences, {
        "int32_values": [1, -2], "float64_values": np.array([0.5, 1.5]),
        "uint8_values": b"\x01\x02", "byte_values": [1, b"\x02"], "bool_values": [True],
        "string_values": ["a", "b"], "basic_types_values": [{"int8_value": 3}],
    })
    assert list(msg.int32_values) == [1, -2]
    assert list(msg.float64_values) == [0.5, 1.5]
    assert list(msg.uint8_values) == [1, 2]
    assert msg.byte_values == [b"\x01", b"\x02"]
    assert msg.basic_types_values[0].int8_value == 3
    # serialises (the real test that types are right)
    back = deserialize_message(serialize_message(msg), UnboundedSequences)
    assert back == msg


def test_uint8_from_list_and_numpy() -> None:
    a = msg_from_dict(Image, {"data": [1, 2, 255]})
    b = msg_from_dict(Image, {"data": np.array([1, 2, 255], dtype=np.uint8)})
    assert a.data == b.data == array.array("B", [1, 2, 255])
    with pytest.raises(MessageConversionError) as err:
        msg_from_dict(Image, {"data": [1, 256]})
    assert err.value.path == "data[1]"


def test_sequence_errors_name_index() -> None:
    with pytest.raises(MessageConversionError) as err:
        msg_from_dict(UnboundedSequences, {"int32_values": [1, 2.5]})
    assert err.value.path == "int32_values[1]"
    with pytest.raises(MessageConversionError) as err:
        msg_from_dict(UnboundedSequences, {"string_values": ["a", 3]})
    assert err.value.path == "string_values[1]"
    with pytest.raises(MessageConversionError) as err:
        msg_from_dict(Path, {"poses": [{"pose": {}}, {"pos": {}}]})
    assert err.value.path == "poses[1].pos"
    with pytest.raises(MessageConversionError):
        msg_from_dict(UnboundedSequences, {"int32_values": "123"})
    with pytest.raises(MessageConversionError):
        msg_from_dict(UnboundedSequences, {"int32_values": b"\x01"})
    with pytest.raises(MessageConversionError):
        msg_from_dict(UnboundedSequences, {"float32_values": [True]})
    with pytest.raises(MessageConversionError):
        msg_from_dict(UnboundedSequences, {"float32_values": 1.0})
    with pytest.raises(MessageConversionError):
        msg_from_dict(UnboundedSequences, {"float32_values": [[1.0, 2.0]]})
    with pytest.raises(MessageConversionError):
        msg_from_dict(UnboundedSequences, {"float32_values": [1.0, [2.0]]})


def test_fixed_and_bounded_lengths() -> None:
    imu = msg_from_dict(Imu, {"orientation_covariance": np.eye(3)})  # 3x3 → 9, C order
    assert imu.orientation_covariance[4] == 1.0 and imu.orientation_covariance.size == 9
    with pytest.raises(MessageConversionError) as err:
        msg_from_dict(Imu, {"orientation_covariance": [0.0] * 8})
    assert err.value.expected == 9
    msg_from_dict(BoundedSequences, {"int32_values": [1, 2, 3]})
    with pytest.raises(MessageConversionError):
        msg_from_dict(BoundedSequences, {"int32_values": [1, 2, 3, 4]})
    arrays = msg_from_dict(Arrays, {"byte_values": b"abc", "string_values": ["a", "b", "c"]})
    assert arrays.byte_values == [b"a", b"b", b"c"]


def test_not_a_dict_or_class() -> None:
    with pytest.raises(MessageConversionError):
        msg_from_dict(String, "hello")
    with pytest.raises(MessageConversionError):
        msg_from_dict(dict, {})  # type: ignore[arg-type]
    with pytest.raises(MessageConversionError):
        msg_from_dict(PoseStamped, {"pose": [1, 2, 3]})


def test_msg_to_dict_is_json_friendly_and_round_trips() -> None:
    msg = msg_from_dict(UnboundedSequences, {
        "int32_values": [1, -2], "float32_values": [0.5], "uint8_values": b"\x01\x02",
        "byte_values": b"\x03", "string_values": ["a"],
        "basic_types_values": [{"byte_value": 9, "float64_value": 2.0}],
    })
    data = msg_to_dict(msg)
    json.dumps(data)  # JSON-friendly
    assert data["uint8_values"] == [1, 2] and data["byte_values"] == [3]
    assert data["basic_types_values"][0]["byte_value"] == 9
    assert msg_from_dict(UnboundedSequences, data) == msg


def test_msg_to_dict_nested_and_fixed() -> None:
    imu = Imu()
    imu.header.frame_id = "imu"
    imu.orientation_covariance[0] = 2.0
    data = msg_to_dict(imu)
    json.dumps(data)
    assert data["header"] == {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": "imu"}
    assert data["orientation_covariance"][0] == 2.0
    assert msg_from_dict(Imu, data) == imu
    status = DiagnosticStatus(level=b"\x02", name="n")
    assert msg_to_dict(status)["level"] == 2
    assert msg_from_dict(DiagnosticStatus, msg_to_dict(status)) == status
    with pytest.raises(MessageConversionError):
        msg_to_dict({"data": 1})


def test_bytes_into_octet_sequence_serialises() -> None:
    msg = msg_from_dict(ByteMultiArray, {"data": b"\x00\x01\xff"})
    back = deserialize_message(serialize_message(msg), ByteMultiArray)
    assert b"".join(back.data) == b"\x00\x01\xff"
    fl = msg_from_dict(Float32MultiArray, {"layout": {"dim": [{"label": "a", "size": 2,
                                                               "stride": 2}]},
                                           "data": [1.0, 2.0]})
    assert deserialize_message(serialize_message(fl), Float32MultiArray) == fl
    assert msg_to_dict(Header())["frame_id"] == ""


def test_huge_numbers_are_errors_not_crashes() -> None:
    from std_msgs.msg import Float64

    with pytest.raises(MessageConversionError) as err:
        msg_from_dict(Float64, {"data": 10**400})
    assert err.value.path == "data"
    with pytest.raises(MessageConversionError) as err:
        msg_from_dict(UnboundedSequences, {"float64_values": [1, 10**400]})
    assert err.value.path == "float64_values[1]"
    with pytest.raises(MessageConversionError) as err:
        msg_from_dict(UnboundedSequences, {"int64_values": [-1, 2**63]})
    assert err.value.path == "int64_values[1]"
    assert list(msg_from_dict(UnboundedSequences, {"uint64_values": [0, 2**64 - 1]})
                .uint64_values) == [0, 2**64 - 1]


# -- property: dict → msg → dict is the identity for in-range values -------------------------

from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

_INT = {
    "int8_value": (-(2**7), 2**7 - 1), "uint8_value": (0, 255), "char_value": (0, 255),
    "int16_value": (-(2**15), 2**15 - 1), "uint16_value": (0, 2**16 - 1),
    "int32_value": (-(2**31), 2**31 - 1), "uint32_value": (0, 2**32 - 1),
    "int64_value": (-(2**63), 2**63 - 1), "uint64_value": (0, 2**64 - 1),
}
#: the largest float32 within rosidl's float32 bound (FLOAT32_MAX)
_F32_TOP = float(np.nextafter(np.float32(np.finfo(np.float32).max), np.float32(0)))
assert _F32_TOP <= FLOAT32_MAX < float(np.finfo(np.float32).max)


def test_float32_bound_is_rosidls() -> None:
    """rosidl's setters refuse |x| > 3.402823466e38, a hair under the largest float32: a
    value between the two is refused here, with the bound, not by an assertion later."""
    assert msg_from_dict(BasicTypes, {"float32_value": _F32_TOP}).float32_value == _F32_TOP
    with pytest.raises(MessageConversionError, match="out of range for float32"):
        msg_from_dict(BasicTypes, {"float32_value": float(np.finfo(np.float32).max)})


_basic = st.fixed_dictionaries(
    {name: st.integers(lo, hi) for name, (lo, hi) in _INT.items()},
    optional={
        "bool_value": st.booleans(),
        "byte_value": st.integers(0, 255),
        # every float32 up to rosidl's bound (the largest float32 itself is over it)
        "float32_value": st.one_of(
            st.floats(width=32, min_value=-_F32_TOP, max_value=_F32_TOP),
            st.sampled_from([math.inf, -math.inf])),
        "float64_value": st.floats(allow_nan=False),
    },
)


@settings(max_examples=60, deadline=None)
@given(basic=_basic, seq=st.lists(st.integers(-(2**31), 2**31 - 1), max_size=20),
       # NUL and lone surrogates are refused (tested above): not in the generated strings
       names=st.lists(st.text(st.characters(exclude_characters="\x00",
                                            exclude_categories=("Cs",)), max_size=8),
                      max_size=4))
def test_dict_msg_dict_identity(basic: dict, seq: list[int], names: list[str]) -> None:
    data = {"int32_values": seq, "string_values": names, "basic_types_values": [basic]}
    msg = msg_from_dict(UnboundedSequences, data)
    back = msg_to_dict(msg)
    assert back["int32_values"] == seq and back["string_values"] == names
    got = back["basic_types_values"][0]
    for key, value in basic.items():
        assert got[key] == value, key
    assert deserialize_message(serialize_message(msg), UnboundedSequences) == msg
