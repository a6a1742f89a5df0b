"""Publisher / GenericCallback logic as pure units (the DDS path is in test_roundtrip_dds)."""

from __future__ import annotations

import time
from typing import Any

import numpy as np
import pytest
from builtin_interfaces.msg import Time
from geometry_msgs.msg import PoseStamped

from sugarcoat.errors import TopicError
from sugarcoat.io import GenericCallback, Publisher, SupportedType, Topic
from sugarcoat.io.callbacks import make_callback
from sugarcoat.io.msg_dict import MessageConversionError
from sugarcoat.io.publisher import to_time_msg


class _Sink:
    """Stands in for an rclpy publisher: records what is published."""

    def __init__(self) -> None:
        self.sent: list[Any] = []

    def publish(self, msg: Any) -> None:
        self.sent.append(msg)


def _publisher(type_name: str) -> tuple[Publisher, _Sink]:
    pub = Publisher(Topic("/unit", type_name))
    sink = _Sink()
    pub.set_publisher(sink)
    return pub, sink


def test_publish_without_publisher_is_an_error() -> None:
    with pytest.raises(TopicError) as err:
        Publisher(Topic("/unit", "Float32")).publish(1.0)
    assert "attach" in err.value.hint


def test_publish_none_publishes_nothing() -> None:
    pub, sink = _publisher("Float32")
    assert pub.publish(None) is None
    assert sink.sent == []


def test_publish_stamps_with_system_time_and_keeps_frame() -> None:
    pub, sink = _publisher("PoseStamped")
    before = time.time()
    msg = pub.publish([1.0, 2.0, 0.0, 0.0], frame_id="map")
    after = time.time()
    assert sink.sent == [msg]
    stamp = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
    assert before - 1e-3 <= stamp <= after + 1e-3
    assert msg.header.frame_id == "map"


def test_publish_ready_message_keeps_stamp_unless_given() -> None:
    pub, _ = _publisher("PoseStamped")
    ready = PoseStamped()
    ready.header.stamp = Time(sec=7, nanosec=1)
    ready.header.frame_id = "keep"
    out = pub.publish(ready)
    assert out is ready and (out.header.stamp.sec, out.header.frame_id) == (7, "keep")
    out = pub.publish(ready, time_stamp=Time(sec=9), frame_id="other")
    assert (out.header.stamp.sec, out.header.frame_id) == (9, "other")


def test_publish_unstamped_and_kwargs() -> None:
    pub, sink = _publisher("Image")
    img = np.zeros((2, 2, 3), np.uint8)
    msg = pub.publish(img, encoding="bgr8")
    assert msg.encoding == "bgr8" and msg.header.stamp.sec > 0
    pub2, sink2 = _publisher("Float32")
    assert pub2.publish(2.5).data == 2.5
    with pytest.raises(MessageConversionError):
        pub2.publish("x")
    assert sink2.sent and len(sink2.sent) == 1


def test_publish_checks_convert_result_type() -> None:
    class Broken(SupportedType):
        _ros_type = PoseStamped

        @classmethod
        def _convert(cls, output: Any, **_: Any) -> Any:
            return output  # upstream's bug: returns its argument

    pub = Publisher(Topic("/unit", Broken))
    pub.set_publisher(_Sink())
    with pytest.raises(MessageConversionError):
        pub.publish((1, 2))


def test_clock_is_used_when_given() -> None:
    class Clock:
        def now(self) -> Any:
            class _T:
                def to_msg(self) -> Time:
                    return Time(sec=42, nanosec=0)

            return _T()

    pub = Publisher(Topic("/unit", "PointStamped"))
    pub.set_publisher(_Sink(), clock=Clock())
    assert pub.publish([0, 0, 0]).header.stamp.sec == 42


@pytest.mark.parametrize(
    ("given", "expected"),
    [(Time(sec=1, nanosec=2), (1, 2)), (1.5, (1, 500_000_000)),
     (3_000_000_001, (3, 1)), (0, (0, 0))],
)
def test_to_time_msg(given: Any, expected: tuple[int, int]) -> None:
    t = to_time_msg(given)
    assert (t.sec, t.nanosec) == expected


@pytest.mark.parametrize("bad", [-1, "now", True, None])
def test_to_time_msg_rejects(bad: Any) -> None:
    with pytest.raises(MessageConversionError):
        to_time_msg(bad)


def test_generic_callback_unit() -> None:
    topic = Topic("/unit", "Float32", data_timeout=0.0)
    cb = GenericCallback(topic, node_name="n")
    assert cb.get_output() is None and not cb.got_msg and cb.is_stale()
    cb.callback(topic.msg_type.convert(1.5))
    assert cb.got_msg and cb.get_output() == 1.5 and cb.msg_count == 1
    assert not cb.is_stale(now=time.monotonic() + 1e6)  # timeout 0: never stale
    cb.clear_last_msg()
    assert cb.get_output() is None and cb.frame_id is None
    stale = GenericCallback(Topic("/unit", "Float32", data_timeout=0.5))
    stale.callback(stale.input_topic.msg_type.convert(1.0))
    assert not stale.is_stale()
    assert stale.is_stale(now=time.monotonic() + 0.6)
    with pytest.raises(TypeError):
        cb.on_callback_execute("not callable")  # type: ignore[arg-type]
    assert "Float32" in repr(cb)


def test_make_callback_uses_type_callback_class() -> None:
    class Doubling(GenericCallback):
        def _get_output(self, msg: Any, **kwargs: Any) -> Any:
            return 2 * msg.data

    class Custom(SupportedType):
        _ros_type = Topic("/a", "Float32").ros_msg_type
        callback = Doubling

    topic = Topic("/unit", Custom)
    cb = make_callback(topic)
    assert isinstance(cb, Doubling)
    cb.callback(topic.ros_msg_type(data=2.0))
    assert cb.get_output() == 4.0
    assert type(make_callback(Topic("/unit", "Float32"))) is GenericCallback

    class Wrong(SupportedType):
        _ros_type = Topic("/a", "Float32").ros_msg_type
        callback = int

    with pytest.raises(TypeError):
        make_callback(Topic("/unit", Wrong))


def test_upstream_style_type_overriding_convert_keeps_frame_id() -> None:
    class UpstreamStyle(SupportedType):
        _ros_type = PoseStamped

        @classmethod
        def convert(cls, output: Any, **_: Any) -> Any:  # ignores frame_id
            msg = PoseStamped()
            msg.pose.position.x = float(output)
            return msg

    pub = Publisher(Topic("/unit", UpstreamStyle))
    pub.set_publisher(_Sink())
    msg = pub.publish(3.0, frame_id="odom")
    assert msg.header.frame_id == "odom" and msg.pose.position.x == 3.0
    assert msg.header.stamp.sec > 0
