"""Publish Python data → real DDS → GenericCallback decode, for every supported type.

One rclpy context, two nodes and one SingleThreadedExecutor (spun in a background
thread) are shared by the whole module; each case gets its own topic.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pytest
from geometry_msgs.msg import Vector3

from sugarcoat.io import GenericCallback, Publisher, SupportedType, Topic, list_types
from sugarcoat.io.supported_types import register_type, unregister_type
from sugarcoat.io.types.sensor import CompressedData
from tests.io._helpers import assert_same, wait_for

pytestmark = pytest.mark.ros

RNG = np.random.default_rng(7)


@dataclass
class Case:
    id: str
    type_name: str
    data: Any
    expected: Any = None  # None: the decoded value equals ``data``
    publish_kwargs: dict[str, Any] = field(default_factory=dict)
    decode_kwargs: dict[str, Any] = field(default_factory=dict)


def _structured_cloud() -> np.ndarray:
    dt = np.dtype([("x", np.float32), ("y", np.float32), ("z", np.float32),
                   ("intensity", np.float32), ("ring", np.uint16)])
    arr = np.zeros(5, dtype=dt)
    for name in ("x", "y", "z", "intensity"):
        arr[name] = RNG.random(5, dtype=np.float32)
    arr["ring"] = np.arange(5, dtype=np.uint16)
    return arr


_SCAN = RNG.uniform(0.1, 9.0, 90).astype(np.float32)
_SCAN_WITH_GAPS = _SCAN.copy()
_SCAN_WITH_GAPS[[3, 10]] = [np.nan, np.inf]
_SCAN_FILLED = _SCAN_WITH_GAPS.copy()
_SCAN_FILLED[[3, 10]] = 10.0
_CLOUD = RNG.random((50, 3), dtype=np.float32)
_CLOUD_NAN = _CLOUD.copy()
_CLOUD_NAN[7, 1] = np.nan
_JPEG = b"\xff\xd8\xff\xe0" + RNG.integers(0, 256, 200, dtype=np.uint8).tobytes()
_PATH = np.array([[0.0, 0.0, 0.0, 0.0], [1.0, 0.5, 0.0, 0.4], [2.0, 1.5, 0.1, -1.2]])

CASES: list[Case] = [
    Case("String", "String", "hello sugar ✓"),
    Case("Bool-true", "Bool", True),
    Case("Bool-false", "Bool", False),
    Case("Int32", "Int32", -123_456),
    Case("Int64", "Int64", 2**40 + 5),
    Case("Float32", "Float32", 1.5),
    Case("Float64", "Float64", math.pi),
    Case("Float32MultiArray", "Float32MultiArray",
         np.arange(6, dtype=np.float32).reshape(2, 3)),
    Case("Float64MultiArray", "Float64MultiArray", RNG.random((3, 2, 2))),
    Case("Image-rgb8", "Image", RNG.integers(0, 256, (4, 5, 3), dtype=np.uint8),
         publish_kwargs={"frame_id": "camera"}),
    Case("Image-vga-bgr8", "Image", RNG.integers(0, 256, (480, 640, 3), dtype=np.uint8),
         publish_kwargs={"encoding": "bgr8"}),
    Case("Image-rgba8", "Image", RNG.integers(0, 256, (3, 2, 4), dtype=np.uint8)),
    Case("Image-mono8", "Image", RNG.integers(0, 256, (6, 7), dtype=np.uint8)),
    Case("Image-mono16", "Image", RNG.integers(0, 65536, (6, 7), dtype=np.uint16)),
    Case("Image-32FC1", "Image", RNG.random((5, 4), dtype=np.float32)),
    Case("CompressedImage", "CompressedImage", _JPEG,
         expected=CompressedData(np.frombuffer(_JPEG, np.uint8), "jpeg")),
    Case("Audio", "Audio", RNG.integers(0, 256, 999, dtype=np.uint8).tobytes()),
    Case("MapMetaData", "MapMetaData",
         {"resolution": 0.5, "width": 10, "height": 20, "origin": np.array([1.0, 2.0, 0.0, 0.5])}),
    Case("Odometry", "Odometry", np.array([1.0, 2.0, 0.5, 0.3, 1.25]),
         publish_kwargs={"frame_id": "odom", "child_frame_id": "base_link"}),
    Case("LaserScan", "LaserScan", _SCAN, publish_kwargs={"range_max": 10.0}),
    Case("LaserScan-gaps", "LaserScan", _SCAN_WITH_GAPS, expected=_SCAN_FILLED,
         publish_kwargs={"range_max": 10.0, "frame_id": "laser"}),
    Case("PointCloud2", "PointCloud2", _CLOUD),
    Case("PointCloud2-nan-dropped", "PointCloud2", _CLOUD_NAN,
         expected=np.delete(_CLOUD_NAN, 7, axis=0)),
    Case("PointCloud2-structured", "PointCloud2", _structured_cloud(),
         decode_kwargs={"structured": True}),
    Case("JointState", "JointState", [0.1, -0.2],
         expected={"name": ["a", "b"], "position": np.array([0.1, -0.2])},
         publish_kwargs={"names": ["a", "b"]}),
    Case("Imu", "Imu", np.array([0.0, 0.0, 0.38268343, 0.92387953, 0.1, 0.2, 0.3, 9.8, 0.1, 0.0])),
    Case("NavSatFix", "NavSatFix", np.array([48.8566, 2.3522, 35.0])),
    Case("Path", "Path", _PATH, publish_kwargs={"frame_id": "map"}),
    Case("OccupancyGrid", "OccupancyGrid",
         RNG.integers(-1, 101, (3, 4)).astype(np.int8), publish_kwargs={"resolution": 0.25}),
    Case("Point", "Point", np.array([1.0, -2.0, 3.5])),
    Case("PointStamped", "PointStamped", np.array([1.0, -2.0, 3.5]),
         publish_kwargs={"frame_id": "map"}),
    Case("Pose", "Pose", np.array([1.0, 2.0, 3.0, -2.5])),
    Case("PoseStamped", "PoseStamped", np.array([1.0, 2.0, 3.0, 1.0]),
         publish_kwargs={"frame_id": "map"}),
    Case("PoseArray", "PoseArray", _PATH),
    Case("Twist", "Twist", np.array([0.5, 0.0, 0.2])),
    Case("TwistStamped", "TwistStamped", np.array([0.5, 0.1, -0.2]),
         publish_kwargs={"frame_id": "base_link"}),
    Case("ComponentStatus", "ComponentStatus",
         {"status": 2, "msg": "driver failed", "src_components": ["driver"],
          "src_topics": [], "src_algorithms": [], "lifecycle_state": 3}),
    Case("dict-to-Twist", "Twist", {"linear": {"x": 0.25}, "angular": {"z": -1.0}},
         expected=np.array([0.25, 0.0, -1.0])),
    Case("full-ros-name", "std_msgs/msg/Float32", 2.5),
]


@pytest.fixture(scope="module")
def ros_nodes() -> Iterator[tuple[Any, Any]]:
    """Two nodes (publisher side, subscriber side) in one context, spun in a thread."""
    import rclpy
    from rclpy.context import Context
    from rclpy.executors import SingleThreadedExecutor

    ctx = Context()
    rclpy.init(context=ctx)
    pub_node = rclpy.create_node("io_rt_pub", context=ctx)
    sub_node = rclpy.create_node("io_rt_sub", context=ctx)
    executor = SingleThreadedExecutor(context=ctx)
    executor.add_node(pub_node)
    executor.add_node(sub_node)
    stop = threading.Event()

    def spin() -> None:
        while not stop.is_set() and ctx.ok():
            executor.spin_once(timeout_sec=0.05)

    thread = threading.Thread(target=spin, name="io-roundtrip-executor", daemon=True)
    thread.start()
    try:
        yield pub_node, sub_node
    finally:
        stop.set()
        thread.join(timeout=5)
        executor.shutdown()
        pub_node.destroy_node()
        sub_node.destroy_node()
        ctx.try_shutdown()


_counter = iter(range(10_000))


def _round_trip(nodes: tuple[Any, Any], topic_type: Any, data: Any,
                publish_kwargs: dict[str, Any]) -> tuple[GenericCallback, Publisher]:
    pub_node, sub_node = nodes
    topic = Topic(f"/io_rt/t{next(_counter)}", topic_type)
    cb = GenericCallback(topic)
    cb.subscribe(sub_node)
    pub = Publisher(topic)
    rclpy_pub = pub.attach(pub_node)
    assert wait_for(lambda: rclpy_pub.get_subscription_count() >= 1, timeout=5.0)
    pub.publish(data, **publish_kwargs)
    received = wait_for(lambda: cb.got_msg, timeout=5.0,
                        on_retry=lambda: pub.publish(data, **publish_kwargs))
    assert received, f"no message on {topic.name}"
    return cb, pub


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_round_trip(ros_nodes: tuple[Any, Any], case: Case) -> None:
    cb, _ = _round_trip(ros_nodes, case.type_name, case.data, case.publish_kwargs)
    decoded = cb.get_output(**case.decode_kwargs)
    assert_same(decoded, case.data if case.expected is None else case.expected)
    header = getattr(cb.msg, "header", None)
    if header is not None:
        stamp = header.stamp
        assert stamp.sec > 0, "a stamped message must get a stamp"
        assert header.frame_id == case.publish_kwargs.get("frame_id", "")
        assert cb.frame_id == header.frame_id
    if case.type_name == "Odometry":
        assert cb.msg.child_frame_id == "base_link"
    if case.type_name == "Path":
        assert all(p.header.frame_id == "map" for p in cb.msg.poses)


def test_every_builtin_type_has_a_round_trip_case() -> None:
    covered = {c.type_name for c in CASES}
    missing = [name for name, cls in list_types().items()
               if cls.__module__.startswith("sugarcoat.io.types") and name not in covered]
    assert not missing, f"no round-trip case for {missing}"


class Accel(SupportedType):
    """A user-defined type: geometry_msgs/Vector3 ⇄ [x, y, z] (scaled ×2 on the wire)."""

    _ros_type = Vector3

    @classmethod
    def _convert(cls, output: Any, **_: Any) -> Any:
        x, y, z = (float(v) * 2.0 for v in output)
        return Vector3(x=x, y=y, z=z)

    @classmethod
    def decode(cls, msg: Any, **_: Any) -> np.ndarray:
        return np.array([msg.x, msg.y, msg.z]) / 2.0


def test_user_defined_type_round_trip(ros_nodes: tuple[Any, Any]) -> None:
    register_type(Accel, name="TestAccel")
    try:
        cb, _ = _round_trip(ros_nodes, "TestAccel", [0.5, -1.0, 4.0], {})
        assert cb.msg.x == 1.0  # the user's convert ran
        assert_same(cb.get_output(), np.array([0.5, -1.0, 4.0]))
        assert Topic("/x", "TestAccel").to_dict()["msg_type"] == "TestAccel"
    finally:
        unregister_type("TestAccel")


def test_ready_message_keeps_its_stamp_and_frame(ros_nodes: tuple[Any, Any]) -> None:
    from builtin_interfaces.msg import Time
    from geometry_msgs.msg import PoseStamped

    msg = PoseStamped()
    msg.header.frame_id = "given"
    msg.header.stamp = Time(sec=12, nanosec=34)
    cb, _ = _round_trip(ros_nodes, "PoseStamped", msg, {})
    assert cb.msg.header.frame_id == "given"
    assert (cb.msg.header.stamp.sec, cb.msg.header.stamp.nanosec) == (12, 34)


def test_explicit_time_stamp(ros_nodes: tuple[Any, Any]) -> None:
    cb, _ = _round_trip(ros_nodes, "PointStamped", [1.0, 2.0, 3.0],
                        {"time_stamp": 5.25, "frame_id": "f"})
    assert (cb.msg.header.stamp.sec, cb.msg.header.stamp.nanosec) == (5, 250_000_000)
    assert cb.msg.header.frame_id == "f"


def test_callback_hooks_and_clear(ros_nodes: tuple[Any, Any]) -> None:
    seen: list[Any] = []
    pub_node, sub_node = ros_nodes
    topic = Topic("/io_rt/hooks", "Float64", data_timeout=30.0)
    cb = GenericCallback(topic)
    cb.on_callback_execute(lambda m: 1 / 0)  # a failing hook must not stop the next
    cb.on_callback_execute(seen.append)
    cb.subscribe(sub_node)
    pub = Publisher(topic)
    pub.attach(pub_node)
    assert cb.is_stale() and not cb.got_msg and cb.get_output() is None
    assert wait_for(lambda: cb.got_msg, on_retry=lambda: pub.publish(2.0))
    assert wait_for(lambda: len(seen) >= 1)
    assert seen[0].data == 2.0
    assert not cb.is_stale()
    assert cb.last_msg_time is not None
    assert cb.get_output(clear_last=True) == 2.0
    assert not cb.got_msg and cb.get_output() is None and cb.msg_count >= 1
