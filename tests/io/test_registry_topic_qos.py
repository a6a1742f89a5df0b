"""The type registry, Topic and QoSConfig (pure: no rclpy needed except to_ros)."""

from __future__ import annotations

import subprocess
import sys
from typing import Any

import attrs
import pytest
from geometry_msgs.msg import Vector3
from std_msgs.msg import Float32 as RosFloat32
from std_msgs.msg import Header

from sugarcoat.errors import TopicError, TypeRegistryError
from sugarcoat.io import QoSConfig, SupportedType, Topic, get_type, list_types, register_type
from sugarcoat.io.supported_types import unregister_type
from sugarcoat.io.types.std import Float32

REQUIRED = {
    "String", "Bool", "Int32", "Int64", "Float32", "Float64", "Float32MultiArray",
    "Float64MultiArray", "Image", "CompressedImage", "Audio", "MapMetaData", "Odometry",
    "LaserScan", "PointCloud2", "JointState", "Imu", "NavSatFix", "Path", "OccupancyGrid",
    "Point", "PointStamped", "Pose", "PoseStamped", "PoseArray", "Twist", "TwistStamped",
    "ComponentStatus",
}


def test_pure_modules_do_not_import_rclpy() -> None:
    code = (
        "import sys\n"
        "import sugarcoat.io.types.std\n"  # a type module first: registry bootstraps itself
        "import sugarcoat.io, sugarcoat.io.supported_types, sugarcoat.io.topic\n"
        "import sugarcoat.io.qos, sugarcoat.io.types, sugarcoat.io.introspection\n"
        "import sugarcoat.io.msg_dict\n"
        "import sugarcoat.io.types.geometry, sugarcoat.io.types.sensor\n"
        "import sugarcoat.io.types.nav, sugarcoat.io.types.sugarcoat_types\n"
        "import sugarcoat.io.callbacks, sugarcoat.io.publisher\n"  # rclpy only lazily
        "from sugarcoat.io import Publisher, GenericCallback\n"
        "from sugarcoat.io import Topic, list_types, field_type\n"
        "t = Topic('/a', 'Odometry', qos_profile={'depth': 5})\n"
        "assert len(list_types()) >= 28\n"
        "field_type(t.ros_msg_type, ('pose', 'pose', 'position', 'x'))\n"
        "t.msg_type.convert([1.0, 2.0, 0.0, 0.5])\n"
        "assert 'rclpy' not in sys.modules, sorted(m for m in sys.modules if 'rclpy' in m)\n"
        "print('ok')\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=60, check=False)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "ok"


# -- registry --------------------------------------------------------------------------


def test_required_types_registered() -> None:
    types = list_types()
    assert REQUIRED <= set(types)
    for name in REQUIRED:
        cls = types[name]
        assert cls.type_name() == name
        assert cls.ros_name().count("/") == 2


def test_get_type_forms() -> None:
    assert get_type("Float32") is Float32
    assert get_type(Float32) is Float32
    assert get_type("std_msgs/msg/Float32") is Float32
    assert get_type("std_msgs/Float32") is Float32
    assert get_type(RosFloat32) is Float32
    assert get_type("sugarcoat_interfaces/msg/ComponentStatus").type_name() == "ComponentStatus"


def test_get_type_unregistered_ros_name_gives_generic_type() -> None:
    generic = get_type("std_msgs/msg/Header")
    assert issubclass(generic, SupportedType)
    assert generic.get_ros_type() is Header
    assert get_type(Header) is generic  # cached
    assert generic.type_name() == "std_msgs/msg/Header"
    msg = generic.convert({"frame_id": "x"})
    assert isinstance(msg, Header) and msg.frame_id == "x"
    assert generic.decode(msg) is msg
    with pytest.raises(TopicError):
        generic.convert(3.0)


def test_get_type_unknown_has_did_you_mean() -> None:
    with pytest.raises(TypeRegistryError) as err:
        get_type("Flaot32")
    assert "Float32" in err.value.hint
    with pytest.raises(TypeRegistryError) as err:
        get_type("odometry")
    assert "'Odometry'" in err.value.hint
    with pytest.raises(TypeRegistryError) as err:
        get_type("Zzzzqqq")
    assert "std_msgs/msg/Float32" in err.value.hint
    with pytest.raises(TypeRegistryError):
        get_type(3.0)  # type: ignore[arg-type]
    with pytest.raises(TypeRegistryError):
        get_type(dict)


class _Vec(SupportedType):
    _ros_type = Vector3


def test_register_clash_and_replace() -> None:
    class Float32Again(SupportedType):
        _ros_type = RosFloat32

    with pytest.raises(TypeRegistryError) as err:
        register_type(Float32Again, name="Float32")
    assert "replace=True" in err.value.hint
    assert get_type("Float32") is Float32
    register_type(Float32, name="Float32")  # same class again: fine

    register_type(_Vec, name="TestVec")
    try:
        assert get_type("TestVec") is _Vec
        assert get_type(Vector3) is _Vec
        assert get_type("geometry_msgs/msg/Vector3") is _Vec

        @register_type(name="TestVec", replace=True)
        class _Vec2(SupportedType):
            _ros_type = Vector3

        assert get_type("TestVec") is _Vec2
        assert get_type(Vector3) is _Vec2
    finally:
        unregister_type("TestVec")
    assert "TestVec" not in list_types()
    assert get_type(Vector3).type_name() == "geometry_msgs/msg/Vector3"  # generic again
    with pytest.raises(TypeRegistryError):
        unregister_type("TestVec")


def test_register_rejects_bad_types() -> None:
    with pytest.raises(TypeRegistryError):
        register_type(int)  # type: ignore[arg-type]

    class NoRos(SupportedType):
        pass

    with pytest.raises(TypeRegistryError):
        register_type(NoRos)
    with pytest.raises(TypeRegistryError):
        register_type(_Vec, name="bad name")


def test_register_decorator_bare() -> None:
    @register_type
    class TestBareDecorated(SupportedType):
        _ros_type = Vector3

    try:
        assert list_types()["TestBareDecorated"] is TestBareDecorated
    finally:
        unregister_type("TestBareDecorated")


# -- QoS --------------------------------------------------------------------------------


def test_qos_defaults_and_normalisation() -> None:
    q = QoSConfig()
    assert q.to_dict() == {"depth": 10, "history": "keep_last", "reliability": "reliable",
                           "durability": "volatile"}
    q2 = QoSConfig(depth=0, history="KEEP-ALL", reliability="Best_Effort",
                   durability="transient-local")
    assert (q2.history, q2.reliability, q2.durability) == ("keep_all", "best_effort",
                                                           "transient_local")
    assert QoSConfig.from_dict(q2.to_dict()) == q2
    assert hash(q2) == hash(QoSConfig.from_dict(q2.to_dict()))
    assert QoSConfig(depth=1000).depth == 1000


@pytest.mark.parametrize(
    ("kwargs", "path"),
    [
        ({"depth": -1}, "qos.depth"),
        ({"depth": 1001}, "qos.depth"),
        ({"depth": 5.0}, "qos.depth"),
        ({"depth": True}, "qos.depth"),
        ({"history": "keep_some"}, "qos.history"),
        ({"reliability": "sometimes"}, "qos.reliability"),
        ({"durability": 3}, "qos.durability"),
    ],
)
def test_qos_validation_errors(kwargs: dict[str, Any], path: str) -> None:
    with pytest.raises(TopicError) as err:
        QoSConfig(**kwargs)
    assert err.value.path == path
    with pytest.raises(TopicError) as err:
        QoSConfig.from_dict(kwargs, path="topics.cmd.qos")
    assert err.value.path == "topics.cmd." + path


def test_qos_from_dict_unknown_key() -> None:
    with pytest.raises(TopicError) as err:
        QoSConfig.from_dict({"dept": 3}, path="topics.a.qos")
    assert err.value.path == "topics.a.qos.dept"
    with pytest.raises(TopicError):
        QoSConfig.from_dict([1, 2])  # type: ignore[arg-type]


def test_qos_to_ros() -> None:
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, ReliabilityPolicy

    p = QoSConfig(depth=3, history="keep_all", reliability="best_effort",
                  durability="transient_local").to_ros()
    assert p.history == HistoryPolicy.KEEP_ALL
    assert p.reliability == ReliabilityPolicy.BEST_EFFORT
    assert p.durability == DurabilityPolicy.TRANSIENT_LOCAL
    d = QoSConfig(depth=7).to_ros()
    assert (d.depth, d.history, d.reliability, d.durability) == (
        7, HistoryPolicy.KEEP_LAST, ReliabilityPolicy.RELIABLE, DurabilityPolicy.VOLATILE)


# -- Topic ------------------------------------------------------------------------------


VALID_NAMES = ["/battery", "battery", "/a/b_c/d1", "~", "~/status", "_private",
               "/{node}/status", "ns/{node}_x", "a__b", "/" + "x" * 246]
INVALID_NAMES = ["/battery/", "/a//b", "/1abc", "/a/2b", "a b", "/a-b", "/{foo}/x", "/{}/x",
                 "~//a", "/" + "x" * 300]


@pytest.mark.parametrize("name", VALID_NAMES)
def test_topic_valid_names(name: str) -> None:
    assert Topic(name, "Float32").name == name


@pytest.mark.parametrize(
    ("name", "why"),
    [
        ("", "empty"),
        ("/battery/", "ends with '/'"),
        ("/a//b", "'//'"),
        ("/1abc", "digit"),
        ("/a/2b", "digit"),
        ("a b", "' '"),
        ("/a-b", "'-'"),
        ("a~b", "'~'"),
        ("~a", "'~' not followed"),
        ("/{node", "substitution"),
        ("/{foo}/x", "substitution"),
        ("/{}/x", "substitution"),
        ("/", "ends with '/'"),
        ("/" + "x" * 247, "longer than 247"),
    ],
)
def test_topic_invalid_names(name: str, why: str) -> None:
    with pytest.raises(TopicError) as err:
        Topic(name, "Float32")
    assert why in err.value.message
    assert err.value.path == "name"
    assert err.value.hint


def test_topic_fields_and_defaults() -> None:
    t = Topic("/odom", "Odometry")
    assert t.msg_type.type_name() == "Odometry"
    assert t.ros_msg_type.__name__ == "Odometry"
    assert t.qos_profile == QoSConfig()
    assert t.data_timeout == 1.0
    t2 = Topic("/x", "std_msgs/msg/Float32", qos_profile={"depth": 1}, data_timeout=0)
    assert t2.msg_type is Float32 and t2.qos_profile.depth == 1 and t2.data_timeout == 0.0
    assert Topic("/x", RosFloat32).msg_type is Float32
    assert attrs.evolve(t, name="/odom2").name == "/odom2"
    with pytest.raises(attrs.exceptions.FrozenInstanceError):
        t.name = "/y"  # type: ignore[misc]
    assert len({t, Topic("/odom", "Odometry")}) == 1


def test_topic_errors() -> None:
    with pytest.raises(TypeRegistryError) as err:
        Topic("/a", "Flaot32")
    assert err.value.path == "msg_type" and "Float32" in err.value.hint
    with pytest.raises(TopicError):
        Topic("/a", "Float32", data_timeout="1")  # type: ignore[arg-type]
    with pytest.raises(TopicError):
        Topic("/a", "Float32", qos_profile={"depth": -3})
    with pytest.raises(TopicError):
        Topic(5, "Float32")  # type: ignore[arg-type]


def test_topic_dict_round_trip() -> None:
    t = Topic("/scan", "LaserScan", qos_profile=QoSConfig(depth=5, reliability="best_effort"),
              data_timeout=0.5)
    d = t.to_dict()
    assert d == {"name": "/scan", "msg_type": "LaserScan",
                 "qos_profile": {"depth": 5, "history": "keep_last",
                                 "reliability": "best_effort", "durability": "volatile"},
                 "data_timeout": 0.5}
    assert Topic.from_dict(d) == t
    g = Topic("/h", "std_msgs/msg/Header")
    assert g.to_dict()["msg_type"] == "std_msgs/msg/Header"
    assert Topic.from_dict(g.to_dict()) == g
    # system-file spellings
    assert Topic.from_dict({"name": "/scan", "type": "LaserScan",
                            "qos": {"depth": 5, "reliability": "best_effort"},
                            "data_timeout": 0.5}) == t


def test_topic_from_dict_errors_carry_paths() -> None:
    with pytest.raises(TopicError) as err:
        Topic.from_dict({"name": "/a", "type": "Float32", "qos": {"depth": -1}},
                        path="topics.battery")
    assert err.value.path == "topics.battery.qos.depth"
    with pytest.raises(TypeRegistryError) as err:
        Topic.from_dict({"name": "/a", "type": "Flot32"}, path="topics.battery")
    assert err.value.path == "topics.battery.type"
    with pytest.raises(TopicError) as err:
        Topic.from_dict({"name": "/a/", "type": "Float32"}, path="topics.battery")
    assert err.value.path == "topics.battery.name"
    with pytest.raises(TopicError) as err:
        Topic.from_dict({"name": "/a", "type": "Float32", "qos_depth": 1}, path="t")
    assert err.value.path == "t.qos_depth"
    with pytest.raises(TopicError):
        Topic.from_dict({"name": "/a"})
    with pytest.raises(TopicError):
        Topic.from_dict({"name": "/a", "type": "Float32", "msg_type": "Float32"})
    with pytest.raises(TopicError):
        Topic.from_dict(["/a"])  # type: ignore[arg-type]


def test_services_are_not_topic_types() -> None:
    with pytest.raises(TypeRegistryError) as err:
        get_type("std_srvs/srv/Trigger")
    assert "service" in err.value.message
    with pytest.raises(TypeRegistryError):
        Topic("/a", "std_srvs/srv/Trigger")


def test_one_class_under_two_names() -> None:
    register_type(_Vec, name="TestVecA")
    register_type(_Vec, name="TestVecB")
    try:
        assert _Vec.type_name() == "TestVecA"
        unregister_type("TestVecA")
        assert _Vec.type_name() == "TestVecB"
        assert get_type("TestVecB") is _Vec
        assert get_type(Vector3) is _Vec
        register_type(_Vec, name="TestVecC")
        unregister_type("TestVecC")  # not the primary name: mappings stay
        assert _Vec.type_name() == "TestVecB" and get_type(Vector3) is _Vec
    finally:
        unregister_type("TestVecB")
    assert get_type(Vector3) is not _Vec


def test_replacing_a_builtin_keeps_ros_name_resolution_consistent() -> None:
    from sugarcoat.io.types.std import String

    class LoudString(SupportedType):
        _ros_type = String.get_ros_type()

        @classmethod
        def _convert(cls, output: Any, **_: Any) -> Any:
            return String.convert(str(output).upper())

    register_type(LoudString, name="String", replace=True)
    try:
        assert get_type("std_msgs/msg/String") is LoudString
        assert get_type("String").convert("hi").data == "HI"
    finally:
        register_type(String, name="String", replace=True)
    assert get_type("std_msgs/msg/String") is String
    assert String.type_name() == "String"


@pytest.mark.ros
def test_topic_name_rules_agree_with_rcl(ros_context: Any) -> None:
    """Names we accept, rcl accepts when creating a publisher; names we reject, it rejects
    (we are stricter only on '~a', which rcl expands to '/<node>a')."""
    import rclpy
    from std_msgs.msg import Float32 as F32

    node = rclpy.create_node("io_name_probe", context=ros_context)
    try:
        for name in VALID_NAMES:
            node.destroy_publisher(node.create_publisher(F32, name, 1))
        for name in INVALID_NAMES:
            with pytest.raises(Exception):  # noqa: B017 - rclpy raises several types
                node.create_publisher(F32, name, 1)
    finally:
        node.destroy_node()


def test_python_form_descriptions() -> None:
    for name in REQUIRED:
        form = list_types()[name].python_form()
        assert form and "``" not in form, name
    assert list_types()["Imu"].python_form().startswith("[qx")
    assert "std_msgs/msg/Header" in get_type("std_msgs/msg/Header").python_form()
