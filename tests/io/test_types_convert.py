"""Converters and decoders of the built-in types, without DDS (pure units)."""

from __future__ import annotations

import base64
import math
import sys
from typing import Any

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import Image as RosImage
from sensor_msgs.msg import PointCloud2 as RosCloud
from sensor_msgs.msg import PointField

from sugarcoat.errors import TopicError
from sugarcoat.io import get_type, list_types
from sugarcoat.io.msg_dict import MessageConversionError

BUILTINS = sorted(n for n, c in list_types().items()
                  if c.__module__.startswith("sugarcoat.io.types"))


def T(name: str) -> Any:  # noqa: N802
    return get_type(name)


def wire(msg: Any) -> Any:
    """Serialise and deserialise: proves the message is well-typed for DDS."""
    return deserialize_message(serialize_message(msg), type(msg))


# -- behaviour common to every type --------------------------------------------------------


@pytest.mark.parametrize("name", BUILTINS)
def test_ready_message_passes_through(name: str) -> None:
    cls = T(name)
    msg = cls.get_ros_type()()
    assert cls.convert(msg) is msg


@pytest.mark.parametrize("name", BUILTINS)
def test_dict_of_fields_is_accepted(name: str) -> None:
    cls = T(name)
    msg = cls.convert({})
    assert isinstance(msg, cls.get_ros_type())
    with pytest.raises(MessageConversionError):
        cls.convert({"no_such_field": 1})


@pytest.mark.parametrize("name", BUILTINS)
def test_unconvertible_input_is_a_sugarcoat_error(name: str) -> None:
    with pytest.raises(TopicError):
        T(name).convert(object())


@pytest.mark.parametrize("name", BUILTINS)
def test_decode_of_default_message_does_not_crash(name: str) -> None:
    cls = T(name)
    if name == "Image":  # a default Image has no encoding: a clear error, not a crash
        with pytest.raises(MessageConversionError):
            cls.decode(cls.get_ros_type()())
        return
    cls.decode(cls.get_ros_type()())


def test_frame_id_on_convert_for_stamped_types() -> None:
    stamped = [n for n in BUILTINS if "header" in T(n).get_ros_type().get_fields_and_field_types()]
    assert {"PoseStamped", "Odometry", "Image", "LaserScan", "Path"} <= set(stamped)
    for name in stamped:
        msg = T(name).convert({}, frame_id="base")
        assert msg.header.frame_id == "base", name
    with pytest.raises(MessageConversionError):
        T("PoseStamped").convert({}, frame_id=5)


# -- std ------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("name", "bad"),
    [("String", 5), ("String", "nul\x00inside"), ("Bool", 1),
     ("Bool", "true"), ("Int32", 2**31), ("Int32", True),
     ("Int32", 1.0), ("Int64", 2**63), ("Float32", 1e39), ("Float32", "1.0"),
     ("Float64", True), ("Float32MultiArray", ["a"]), ("Audio", 5), ("Audio", "not base64!")],
)
def test_std_rejects(name: str, bad: Any) -> None:
    with pytest.raises(MessageConversionError):
        T(name).convert(bad)


def test_std_values() -> None:
    assert T("Int64").convert(np.int64(-(2**63))).data == -(2**63)
    assert T("Float64").convert(np.float32(0.25)).data == 0.25
    assert T("Float32").convert(float("nan")).data != T("Float32").convert(float("nan")).data
    assert T("Bool").convert(np.bool_(False)).data is False


def test_multiarray_layout() -> None:
    arr = np.arange(24, dtype=np.float64).reshape(2, 3, 4)
    msg = T("Float64MultiArray").convert(arr)
    assert [(d.size, d.stride) for d in msg.layout.dim] == [(2, 24), (3, 12), (4, 4)]
    back = T("Float64MultiArray").decode(wire(msg))
    np.testing.assert_array_equal(back, arr)
    one_d = T("Float32MultiArray").convert([1, 2, 3])
    assert T("Float32MultiArray").decode(one_d).dtype == np.float32
    # layout without dims → flat; bad layout → clear error
    flat = T("Float32MultiArray").convert({"data": [1.0, 2.0]})
    np.testing.assert_array_equal(T("Float32MultiArray").decode(flat), [1.0, 2.0])
    bad = T("Float32MultiArray").convert({"data": [1.0], "layout": {"dim": [{"size": 4}]}})
    with pytest.raises(MessageConversionError):
        T("Float32MultiArray").decode(bad)


def test_audio_forms() -> None:
    raw = bytes(range(256))
    for form in (raw, bytearray(raw), np.frombuffer(raw, np.uint8),
                 base64.b64encode(raw).decode()):
        assert T("Audio").decode(wire(T("Audio").convert(form))) == raw
    pcm = np.array([1, -1], dtype=np.int16)
    assert T("Audio").decode(T("Audio").convert(pcm)) == pcm.tobytes()


# -- geometry -------------------------------------------------------------------------------


def test_pose_forms() -> None:
    pose = T("Pose")
    assert pose.convert([1, 2]).position.z == 0.0
    assert pose.convert([1, 2, 3]).orientation.w == 1.0
    q = pose.convert([0, 0, 0, math.pi / 2]).orientation
    assert math.isclose(q.z, math.sin(math.pi / 4)) and math.isclose(q.w, math.cos(math.pi / 4))
    seven = [1.0, 2.0, 3.0, 0.0, 0.0, 0.0, 1.0]
    np.testing.assert_allclose(pose.decode(pose.convert(seven), full=True), seven)
    np.testing.assert_allclose(pose.decode(pose.convert([0, 0, 0, 3.0])), [0, 0, 0, 3.0])
    for bad in ([1], [1, 2, 3, 4, 5], [[1, 2, 3]], "abc", [True, False, True]):
        with pytest.raises(MessageConversionError):
            pose.convert(bad)


def test_twist_and_point_forms() -> None:
    six = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]
    twist = T("Twist")
    np.testing.assert_allclose(twist.decode(twist.convert(six), full=True), six)
    np.testing.assert_allclose(twist.decode(twist.convert(six)), [1.0, 2.0, 6.0])
    np.testing.assert_allclose(T("TwistStamped").decode(T("TwistStamped").convert(six),
                                                        full=True), six)
    assert T("Point").convert([1, 2]).z == 0.0
    with pytest.raises(MessageConversionError):
        twist.convert([1, 2])
    empty = T("PoseArray").convert(np.empty((0, 4)))
    assert T("PoseArray").decode(empty).shape == (0, 4)
    with pytest.raises(MessageConversionError):
        T("PoseArray").convert([1, 2, 3])


# -- sensor ---------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("shape", "dtype", "encoding"),
    [((4, 5), np.uint8, "mono8"), ((4, 5, 3), np.uint8, "rgb8"), ((4, 5, 4), np.uint8, "rgba8"),
     ((4, 5), np.uint16, "mono16"), ((4, 5, 3), np.uint16, "rgb16"),
     ((4, 5), np.float32, "32FC1"), ((4, 5, 2), np.float64, "64FC2"), ((4, 5), np.int16, "16SC1"),
     ((4, 5, 1), np.uint8, "mono8")],
)
def test_image_default_encodings(shape: tuple[int, ...], dtype: Any, encoding: str) -> None:
    img = (np.arange(np.prod(shape)) % 200).astype(dtype).reshape(shape)
    msg = T("Image").convert(img)
    assert msg.encoding == encoding
    assert msg.step == shape[1] * (shape[2] if len(shape) == 3 else 1) * img.itemsize
    back = T("Image").decode(wire(msg))
    np.testing.assert_array_equal(back, img.reshape(back.shape))
    assert back.dtype == img.dtype


def test_image_explicit_encoding_and_mismatch() -> None:
    img = np.zeros((2, 2, 3), np.uint8)
    assert T("Image").convert(img, encoding="bgr8").encoding == "bgr8"
    for enc in ("mono8", "rgba8", "rgb16", "nonsense", "8FC1"):
        with pytest.raises(MessageConversionError):
            T("Image").convert(img, encoding=enc)
    for bad in (np.zeros((2, 2), bool), np.zeros((2, 2), np.complex64), np.zeros(4, np.uint8),
                np.zeros((0, 3), np.uint8), [[1, 2]]):
        with pytest.raises(MessageConversionError):
            T("Image").convert(bad)


def test_image_decode_padding_and_big_endian() -> None:
    img = np.arange(12, dtype=np.uint16).reshape(3, 4) * 1000
    raw = img.astype(">u2").tobytes()
    padded = b"".join(raw[r * 8:(r + 1) * 8] + b"\xee\xee" for r in range(3))
    msg = RosImage(height=3, width=4, encoding="mono16", is_bigendian=1, step=10)
    msg.data = padded
    back = T("Image").decode(wire(msg))
    np.testing.assert_array_equal(back, img)
    assert back.dtype == np.dtype("=u2")
    bgr = RosImage(height=1, width=2, encoding="bgr8", step=6)
    bgr.data = bytes(range(6))
    assert T("Image").decode(bgr).shape == (1, 2, 3)
    short = RosImage(height=2, width=2, encoding="mono8", step=2)
    short.data = b"\x00\x01\x02"
    with pytest.raises(MessageConversionError):
        T("Image").decode(short)


def test_compressed_image_forms() -> None:
    png = b"\x89PNG\r\n\x1a\n" + b"\x00" * 10
    c = T("CompressedImage")
    assert c.convert(png).format == "png"
    assert c.convert(b"\xff\xd8\xff\x00").format == "jpeg"
    assert c.convert(b"xyz", format="raw").format == "raw"
    assert c.convert((b"xyz", "webp")).format == "webp"
    out = c.decode(wire(c.convert(np.frombuffer(png, np.uint8))))
    assert out.format == "png" and out.data.dtype == np.uint8 and out.data.tobytes() == png
    data, fmt = out
    assert fmt == "png" and data.tobytes() == png
    with pytest.raises(MessageConversionError) as err:
        c.convert(b"unknown bytes")
    assert "format=" in err.value.hint
    for bad in (np.zeros((2, 2), np.uint8), np.zeros(3, np.int16), "text"):
        with pytest.raises(MessageConversionError):
            c.convert(bad, format="png")


def test_laserscan_angles_and_options() -> None:
    scan = T("LaserScan")
    msg = scan.convert(np.ones(4), angle_min=-1.0, angle_max=1.0, range_min=0.1, range_max=5.0,
                       intensities=[1, 2, 3, 4], scan_time=0.1)
    assert math.isclose(msg.angle_increment, 2.0 / 3.0, rel_tol=1e-6)
    ranges, angles = scan.decode(wire(msg), with_angles=True)
    np.testing.assert_allclose(angles, [-1.0, -1 / 3, 1 / 3, 1.0], rtol=1e-5)
    assert list(msg.intensities) == [1.0, 2.0, 3.0, 4.0]
    full = scan.convert(np.ones(360))
    assert math.isclose(full.angle_increment, 2 * math.pi / 360, rel_tol=1e-6)
    assert math.isclose(full.angle_min, -math.pi, rel_tol=1e-6)
    assert full.range_max == 1.0
    inc = scan.convert(np.ones(3), angle_min=0.0, angle_increment=0.5)
    assert math.isclose(inc.angle_max, 1.0)
    with pytest.raises(MessageConversionError):
        scan.convert(np.ones(3), intensities=[1, 2])
    with pytest.raises(MessageConversionError):
        scan.convert(np.ones((2, 2)))
    with pytest.raises(MessageConversionError):
        scan.convert("1,2,3")


def test_pointcloud_layout() -> None:
    pts = np.arange(12, dtype=np.float64).reshape(4, 3)
    msg = T("PointCloud2").convert(pts)
    assert [(f.name, f.offset, f.datatype, f.count) for f in msg.fields] == [
        ("x", 0, PointField.FLOAT32, 1), ("y", 4, PointField.FLOAT32, 1),
        ("z", 8, PointField.FLOAT32, 1)]
    assert (msg.point_step, msg.row_step, msg.height, msg.width, msg.is_dense) == (
        12, 48, 1, 4, True)
    assert msg.is_bigendian == (sys.byteorder == "big")
    back = T("PointCloud2").decode(wire(msg))
    assert back.dtype == np.float32
    np.testing.assert_array_equal(back, pts.astype(np.float32))
    four = T("PointCloud2").convert(np.ones((2, 4), np.float32))
    assert [f.name for f in four.fields] == ["x", "y", "z", "intensity"]
    named = T("PointCloud2").convert(np.ones((2, 2)), fields=["x", "y"], dtype=np.float64)
    assert [f.datatype for f in named.fields] == [PointField.FLOAT64] * 2
    np.testing.assert_array_equal(T("PointCloud2").decode(named, fields=("y", "x")),
                                  np.ones((2, 2)))
    with pytest.raises(MessageConversionError):
        T("PointCloud2").decode(named)  # no z
    with pytest.raises(MessageConversionError):
        T("PointCloud2").convert(np.ones((2, 3)), fields=["x", "x", "y"])
    with pytest.raises(MessageConversionError):
        T("PointCloud2").convert(np.ones(3))
    nan = T("PointCloud2").convert(np.array([[np.nan, 0, 0], [1, 1, 1]]))
    assert nan.is_dense is False
    assert T("PointCloud2").decode(nan).shape == (1, 3)
    assert T("PointCloud2").decode(nan, skip_nans=False).shape == (2, 3)


def test_pointcloud_organised_structured_and_padded() -> None:
    grid = np.random.default_rng(1).random((2, 3, 3)).astype(np.float32)
    msg = T("PointCloud2").convert(grid)
    assert (msg.height, msg.width) == (2, 3)
    np.testing.assert_array_equal(T("PointCloud2").decode(msg), grid.reshape(-1, 3))
    structured = T("PointCloud2").decode(msg, structured=True)
    assert structured.shape == (2, 3) and structured.dtype.names == ("x", "y", "z")
    # padded point_step (16), count>1 field and big-endian, written by hand
    dt = np.dtype({"names": ["x", "y", "z", "rgb"], "formats": [">f4", ">f4", ">f4", (">u1", 3)],
                   "offsets": [0, 4, 8, 12], "itemsize": 16})
    arr = np.zeros(2, dtype=dt)
    arr["x"], arr["y"], arr["z"] = [1, 2], [3, 4], [5, 6]
    arr["rgb"] = [[1, 2, 3], [4, 5, 6]]
    hand = RosCloud(height=1, width=2, point_step=16, row_step=40, is_bigendian=True,
                    fields=[PointField(name="x", offset=0, datatype=7, count=1),
                            PointField(name="y", offset=4, datatype=7, count=1),
                            PointField(name="z", offset=8, datatype=7, count=1),
                            PointField(name="rgb", offset=12, datatype=2, count=3)])
    hand.data = arr.tobytes() + b"\x00" * 8  # row padding
    np.testing.assert_array_equal(T("PointCloud2").decode(wire(hand)),
                                  [[1, 3, 5], [2, 4, 6]])
    full = T("PointCloud2").decode(hand, structured=True)
    np.testing.assert_array_equal(full["rgb"], [[1, 2, 3], [4, 5, 6]])
    with pytest.raises(MessageConversionError):
        T("PointCloud2").decode(hand, fields=("rgb",))
    again = T("PointCloud2").convert(full)  # structured with a count-3 field, re-encoded
    assert [(f.name, f.count, f.datatype) for f in again.fields][-1] == ("rgb", 3, 2)
    np.testing.assert_array_equal(T("PointCloud2").decode(again, structured=True)["rgb"],
                                  full["rgb"])


def test_joint_imu_navsat() -> None:
    js = T("JointState").convert([1.0, 2.0], names=["a", "b"], velocities=[0.1, 0.2],
                                 efforts=[3, 4])
    out = T("JointState").decode(wire(js))
    assert out["name"] == ["a", "b"]
    np.testing.assert_array_equal(out["effort"], [3.0, 4.0])
    again = T("JointState").convert(out)  # the decoded dict converts back
    assert again == js
    with pytest.raises(MessageConversionError):
        T("JointState").convert(["x"])
    with pytest.raises(MessageConversionError):
        T("Imu").convert(np.zeros(9))
    assert T("NavSatFix").convert([1.0, 2.0]).altitude == 0.0
    with pytest.raises(MessageConversionError):
        T("NavSatFix").convert([91.0, 0.0])


# -- nav ------------------------------------------------------------------------------------


def test_occupancy_grid() -> None:
    grid = np.array([[-1, 0, 100], [50, 0, 0]])
    msg = T("OccupancyGrid").convert(grid, resolution=0.05, origin=[1.0, 2.0, 0.0, 0.5])
    assert (msg.info.width, msg.info.height) == (3, 2)
    assert list(msg.data) == [-1, 0, 100, 50, 0, 0]
    back = T("OccupancyGrid").decode(wire(msg))
    np.testing.assert_array_equal(back, grid)
    meta = T("OccupancyGrid").decode(msg, get_metadata=True)
    assert meta["width"] == 3 and math.isclose(meta["resolution"], 0.05, rel_tol=1e-6)
    np.testing.assert_allclose(meta["origin"], [1.0, 2.0, 0.0, 0.5])
    for bad in (np.array([[101]]), np.array([[-2]]), np.array([0.5, 1.0]), np.array([[0.5]])):
        with pytest.raises(MessageConversionError):
            T("OccupancyGrid").convert(bad)
    with pytest.raises(MessageConversionError):
        T("OccupancyGrid").convert(grid, resolution=0)
    assert T("OccupancyGrid").convert(np.array([[1.0, 2.0]])).data.tolist() == [1, 2]


def test_map_metadata_origin_forms() -> None:
    md = T("MapMetaData")
    assert md.convert({"origin": [1, 2]}).origin.position.y == 2.0
    assert md.convert({"origin": {"position": {"x": 3.0}}}).origin.position.x == 3.0
    assert md.convert({"origin": md.convert({}).origin}).origin.orientation.w == 1.0
    assert md.convert({"map_load_time": {"sec": 4}}).map_load_time.sec == 4
    with pytest.raises(MessageConversionError):
        md.convert({"origin": [1]})
    with pytest.raises(MessageConversionError):
        md.convert({"width": -1})


def test_odometry_and_path() -> None:
    odom = T("Odometry").convert([1, 2, 3, 0.5])
    assert odom.twist.twist.linear.x == 0.0
    odom.twist.twist.linear.y = 4.0
    odom.twist.twist.linear.x = 3.0
    assert math.isclose(T("Odometry").decode(odom)[4], 5.0)
    with pytest.raises(MessageConversionError):
        T("Odometry").convert([1, 2, 3])
    with pytest.raises(MessageConversionError):
        T("Odometry").convert([1, 2, 3, 4], child_frame_id=3)
    path = T("Path").convert([[0, 0], [1, 1]], frame_id="map")
    assert path.header.frame_id == "map"
    assert [p.header.frame_id for p in path.poses] == ["map", "map"]
    np.testing.assert_allclose(T("Path").decode(path), [[0, 0, 0, 0], [1, 1, 0, 0]])
    assert T("Path").decode(T("Path").convert(np.empty((0, 4)))).shape == (0, 4)


def test_component_status() -> None:
    cs = T("ComponentStatus")
    assert cs.convert(3).status == 3
    with pytest.raises(MessageConversionError):
        cs.convert(5)
    with pytest.raises(MessageConversionError):
        cs.convert(True)

    class FakeStatus:
        def to_msg(self) -> Any:
            return cs.convert({"status": 1, "src_algorithms": ["planner"]})

    msg = cs.convert(FakeStatus())
    assert cs.decode(msg)["src_algorithms"] == ["planner"]


def test_values_satisfy_rosidl_field_checks() -> None:
    """With ROS_PYTHON_CHECK_FIELDS=1 the generated classes assert every assignment: our
    converters and msg_from_dict must produce exactly the types rosidl expects."""
    import os
    import subprocess
    from pathlib import Path

    here = Path(__file__).resolve().parent
    env = dict(os.environ, ROS_PYTHON_CHECK_FIELDS="1")
    out = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-x", "-p", "no:cacheprovider",
         str(here / "test_types_convert.py"), str(here / "test_msg_dict.py"),
         "-k", "not rosidl_field_checks"],
        capture_output=True, text=True, timeout=120, env=env, cwd=here.parents[1], check=False,
    )
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-2000:]


# -- properties: decode(convert(x)) == x ---------------------------------------------------

from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from hypothesis.extra import numpy as hnp  # noqa: E402

_IMAGE_DTYPES = st.sampled_from([np.uint8, np.uint16, np.int16, np.int32, np.float32,
                                 np.float64])


@settings(max_examples=40, deadline=None)
@given(data=st.data())
def test_image_round_trip_property(data: st.DataObject) -> None:
    dtype = data.draw(_IMAGE_DTYPES)
    channels = data.draw(st.sampled_from([0, 1, 2, 3, 4]))
    h, w = data.draw(st.integers(1, 9)), data.draw(st.integers(1, 9))
    shape = (h, w) if channels == 0 else (h, w, channels)
    img = data.draw(hnp.arrays(dtype, shape, elements={"allow_nan": False}
                               if np.dtype(dtype).kind == "f" else None))
    back = T("Image").decode(wire(T("Image").convert(img)))
    np.testing.assert_array_equal(back, img.reshape(back.shape))
    assert back.dtype == img.dtype


@settings(max_examples=40, deadline=None)
@given(data=st.data())
def test_pointcloud_structured_round_trip_property(data: st.DataObject) -> None:
    kinds = [np.int8, np.uint8, np.int16, np.uint16, np.int32, np.uint32, np.float32,
             np.float64]
    names = data.draw(st.lists(st.sampled_from(["x", "y", "z", "i", "ring", "t"]),
                               min_size=1, max_size=6, unique=True))
    dt = np.dtype([(n, data.draw(st.sampled_from(kinds))) for n in names])
    n = data.draw(st.integers(0, 20))
    arr = data.draw(hnp.arrays(dt, n))
    back = T("PointCloud2").decode(wire(T("PointCloud2").convert(arr)), structured=True)
    assert back.dtype.names == dt.names and back.shape == (n,)
    for name in names:
        np.testing.assert_array_equal(back[name], arr[name])


@settings(max_examples=40, deadline=None)
@given(arr=hnp.arrays(np.float64, hnp.array_shapes(min_dims=1, max_dims=4, min_side=0,
                                                  max_side=4),
                      elements=st.floats(allow_nan=False, allow_infinity=False)))
def test_multiarray_round_trip_property(arr: np.ndarray) -> None:
    back = T("Float64MultiArray").decode(wire(T("Float64MultiArray").convert(arr)))
    assert back.shape == arr.shape
    np.testing.assert_array_equal(back, arr)
