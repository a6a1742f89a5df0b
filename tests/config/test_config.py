"""sugarcoat.config: structuring through cattrs, every issue with its path, files, info."""

from __future__ import annotations

import enum
import json
from typing import Literal

import pytest
from attrs import define, field
from hypothesis import given
from hypothesis import strategies as st

from sugarcoat.config import (
    BaseAttrs,
    BaseComponentConfig,
    fields_info,
    load_config_file,
    structure,
    validators,
)
from sugarcoat.errors import ConfigError


class Mode(enum.Enum):
    FAST = "fast"
    SLOW = "slow"


@define(kw_only=True)
class Limits(BaseAttrs):
    max: float = field(default=1.0, validator=validators.lt(10.0))
    names: list[str] = field(factory=list)


@define(kw_only=True)
class RobotConfig(BaseComponentConfig):
    speed: float = field(default=0.3, validator=validators.in_range(0.0, 2.0),
                         metadata={"description": "forward speed"})
    count: int = 3
    flag: bool = False
    limits: Limits = field(factory=Limits)
    mode: Mode = Mode.SLOW
    side: Literal["left", "right"] = "left"
    maybe: int | None = None
    gains: dict[str, float] = field(factory=dict)


def issues(exc: ConfigError) -> dict[str, tuple[object, object]]:
    return {i.path: (i.expected, i.got) for i in exc.issues}


def test_defaults_and_base_fields() -> None:
    c = RobotConfig()
    assert (c.loop_rate, c.heartbeat_rate, c.fallback_rate, c.log_level) == (20.0, 4.0, 10.0,
                                                                              "info")


def test_int_accepted_for_float_and_nested_enum_literal() -> None:
    c = RobotConfig.from_dict({"speed": 1, "mode": "fast", "side": "right",
                               "limits": {"max": 2, "names": ["a"]}, "gains": {"p": 1}})
    assert c.speed == 1.0 and isinstance(c.speed, float)
    assert c.mode is Mode.FAST and c.side == "right"
    assert c.limits == Limits(max=2.0, names=["a"])
    assert c.gains == {"p": 1.0}


def test_every_issue_reported_with_its_full_path() -> None:
    with pytest.raises(ConfigError) as ei:
        RobotConfig.from_dict({
            "speed": "fast", "count": True, "flag": "yes", "spead": 1, "loop_rate": -1,
            "limits": {"max": 20, "names": ["a", 3], "x": 1}, "mode": "medium",
            "side": "up", "maybe": "1", "gains": {"p": "high"},
        })
    got = issues(ei.value)
    assert got["config.speed"] == ("float", "fast")
    assert got["config.count"] == ("int", True)
    assert got["config.flag"] == ("bool", "yes")
    assert got["config.limits.names[1]"] == ("str", 3)
    assert got["config.limits.max"] == ("lt(10.0)", 20.0)
    assert got["config.limits.x"][1] == "x"
    assert got["config.mode"][1] == "medium"
    assert got["config.side"][1] == "up"
    assert got["config.maybe"][1] == "1"
    assert got["config.gains.p"] == ("float", "high")
    assert got["config.loop_rate"] == ("rate_hz(0.001, 1000)", -1.0)
    assert "config.spead" in got
    spead = next(i for i in ei.value.issues if i.path == "config.spead")
    assert spead.hint == "did you mean 'speed'?"
    assert len(ei.value.issues) == 12


def test_bool_is_not_a_number_and_strings_are_not_coerced() -> None:
    for bad in ({"speed": True}, {"count": 1.5}, {"count": "3"}, {"speed": "0.5"},
                {"log_level": 3}):
        with pytest.raises(ConfigError):
            RobotConfig.from_dict(bad)


def test_path_prefix_is_configurable() -> None:
    with pytest.raises(ConfigError) as ei:
        structure(RobotConfig, {"speed": 5.0}, path="components.driver.config")
    assert [i.path for i in ei.value.issues] == ["components.driver.config.speed"]


def test_not_a_mapping() -> None:
    with pytest.raises(ConfigError) as ei:
        RobotConfig.from_dict([1, 2])  # type: ignore[arg-type]
    assert ei.value.issues[0].path == "config"


def test_assignment_validated_and_update_atomic() -> None:
    c = RobotConfig()
    with pytest.raises(ConfigError):
        c.speed = 5.0
    c.update(speed=1.5, limits={"max": 3.0})
    assert (c.speed, c.limits.max) == (1.5, 3.0)
    with pytest.raises(ConfigError):
        c.update(speed=0.5, count="x")
    assert c.speed == 1.5 and c.count == 3  # nothing changed


@pytest.mark.parametrize(("name", "value", "expected"), [
    ("speed", "fast", "float"), ("count", 2.5, "int"), ("flag", 1, "bool"),
    ("loop_rate", "x", "float"), ("mode", "medium", None), ("side", "up", None),
    ("limits", {"max": "big"}, "float"), ("gains", {"k": "v"}, "float"),
])
def test_assignment_is_type_checked_like_construction(name: str, value: object,
                                                      expected: str | None) -> None:
    c = RobotConfig()
    before = c.asdict()
    with pytest.raises(ConfigError) as on_assign:
        setattr(c, name, value)
    with pytest.raises(ConfigError) as on_build:
        RobotConfig.from_dict({name: value})
    assert str(on_assign.value) == str(on_build.value)
    assert [(i.path, i.expected) for i in on_assign.value.issues] == [
        (i.path, i.expected) for i in on_build.value.issues]
    if expected is not None:
        assert on_assign.value.issues[0].expected == expected, on_assign.value
    assert c.asdict() == before


def test_assignment_still_converts_and_validates() -> None:
    c = RobotConfig()
    c.speed = 1  # an int for a float field, as at construction
    assert c.speed == 1.0 and isinstance(c.speed, float)
    c.limits = Limits(max=2.0)
    c.limits.max = 3.0
    assert c.limits.max == 3.0
    with pytest.raises(ConfigError):
        c.limits.max = 11.0
    for bad in (1e-300, float("inf"), float("nan"), 1e9, 0.0, -1.0):
        with pytest.raises(ConfigError, match="rate_hz"):
            c.loop_rate = bad
    assert c.loop_rate == 20.0


def test_asdict_roundtrip() -> None:
    c = RobotConfig.from_dict({"mode": "fast", "limits": {"names": ["x"]}})
    d = c.asdict()
    assert d["mode"] == "fast" and d["limits"] == {"max": 1.0, "names": ["x"]}
    assert RobotConfig.from_dict(d) == c
    json.dumps(d)


def test_fields_info() -> None:
    info = {f.name: f for f in fields_info(RobotConfig)}
    assert info["speed"].type_repr == "float"
    assert info["speed"].default == 0.3
    assert info["speed"].doc == "forward speed"
    assert info["speed"].validators == "in_range(0.0, 2.0)"
    assert info["limits.max"].validators == "lt(10.0)"
    assert info["mode"].default == "slow"
    assert info["maybe"].type_repr == "int | None"
    assert info["loop_rate"].doc


def test_validators_units() -> None:
    v = validators.in_range_discretized(0.5, 0.0, 2.0)
    v(None, None, 1.5)
    with pytest.raises(ValueError):
        v(None, None, 1.25)
    validators.list_contained_in(["a", "b"])(None, None, ["a", "b", "a"])
    with pytest.raises(ValueError):
        validators.list_contained_in(["a", "b"])(None, None, ["c"])
    with pytest.raises(ValueError):
        validators.in_([1, 2])(None, None, True)  # True == 1 but is a bool
    validators.array_shape((2, None))(None, None, [[1, 2, 3], [4, 5, 6]])
    with pytest.raises(ValueError):
        validators.array_shape((3,))(None, None, [1, 2])
    with pytest.raises(ValueError):
        validators.array_shape((2,), dtype=float)(None, None, ["a", "b"])
    validators.ge(0)(None, None, 0)
    with pytest.raises(ValueError):
        validators.gt(0)(None, None, 0)


@given(st.floats(allow_nan=False, allow_infinity=False))
def test_in_range_property(x: float) -> None:
    inside = 0.0 <= x <= 2.0
    try:
        RobotConfig.from_dict({"speed": x})
        accepted = True
    except ConfigError:
        accepted = False
    assert accepted == inside


# --- files -------------------------------------------------------------------------------
YAML = """
/**:
  fallback_rate: 5.0
  loop_rate: 7.0
driver:
  loop_rate: 20.0
  limits: {max: 2.0}
other:
  speed: 1.0
"""

TOML = """
["/**"]
fallback_rate = 5.0
loop_rate = 7.0

[driver]
loop_rate = 20.0

[driver.limits]
max = 2.0
"""


@pytest.mark.parametrize("suffix,text", [(".yaml", YAML), (".toml", TOML)])
def test_load_sectioned(tmp_path, suffix: str, text: str) -> None:
    p = tmp_path / f"conf{suffix}"
    p.write_text(text)
    assert load_config_file(p, "driver") == {"fallback_rate": 5.0, "loop_rate": 20.0,
                                             "limits": {"max": 2.0}}
    assert load_config_file(p, "nobody") == {"fallback_rate": 5.0, "loop_rate": 7.0}
    c = RobotConfig.from_file(p, nested_root_name="driver")
    assert (c.loop_rate, c.fallback_rate, c.limits.max) == (20.0, 5.0, 2.0)


def test_load_json_flat_and_ros_parameters(tmp_path) -> None:
    flat = tmp_path / "flat.json"
    flat.write_text(json.dumps({"speed": 1.0}))
    assert load_config_file(flat, "driver") == {"speed": 1.0}
    ros = tmp_path / "ros.yaml"
    ros.write_text("driver:\n  ros__parameters:\n    speed: 0.5\n")
    assert load_config_file(ros, "driver") == {"speed": 0.5}


def test_file_errors(tmp_path) -> None:
    bad = tmp_path / "x.ini"
    bad.write_text("a=1")
    with pytest.raises(ConfigError, match="unsupported"):
        load_config_file(bad)
    broken = tmp_path / "b.toml"
    broken.write_text("a = [")
    with pytest.raises(ConfigError, match="cannot parse"):
        load_config_file(broken)
    with pytest.raises(ConfigError, match="cannot read"):
        load_config_file(tmp_path / "missing.yaml")
    unsafe = tmp_path / "u.yaml"
    unsafe.write_text("a: !!python/object/apply:os.system ['true']\n")
    with pytest.raises(ConfigError):
        load_config_file(unsafe)
    unknown = tmp_path / "k.yaml"
    unknown.write_text("driver:\n  sped: 1.0\n")
    with pytest.raises(ConfigError) as ei:
        RobotConfig.from_file(unknown, "driver")
    assert ei.value.issues[0].path.endswith("sped")


_json = st.recursive(
    st.none() | st.booleans() | st.integers(-5, 5) | st.floats(allow_nan=True)
    | st.text(max_size=5),
    lambda children: st.lists(children, max_size=3)
    | st.dictionaries(st.text(max_size=6), children, max_size=3),
    max_leaves=10,
)
_keys = st.sampled_from(["speed", "count", "flag", "limits", "mode", "side", "maybe", "gains",
                         "loop_rate", "log_level", "bogus"])


@given(st.dictionaries(_keys, _json, max_size=6))
def test_any_json_gives_a_config_or_a_config_error(data: dict) -> None:
    try:
        RobotConfig.from_dict(data)
    except ConfigError as exc:
        assert exc.issues
        for issue in exc.issues:
            assert issue.path and issue.path.startswith("config")
