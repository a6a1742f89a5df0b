"""The one field-path grammar (pure: no ROS)."""

from __future__ import annotations

import pytest

from sugarcoat.errors import ConditionError
from sugarcoat.protocol.field_path import format_path, join_ref, parse_path, split_ref

# text -> path (None: refused)
PATHS = [
    ("data", ("data",)),
    ("pose.position.x", ("pose", "position", "x")),
    ("poses[3].pose", ("poses", 3, "pose")),
    ("data[0]", ("data", 0)),
    ("data[-1]", ("data", -1)),
    ("m[0][1]", ("m", 0, 1)),
    ("  data.x  ", ("data", "x")),
    ("", ()),
    ("[0]", (0,)),
    ("a..b", None),
    (".a", None),
    ("a.", None),
    ("a[x]", None),
    ("a b", None),
    ("a[ 0 ]", None),
    ("1a", None),
    ("a.1", None),
    ("a[0", None),
]


@pytest.mark.parametrize(("text", "path"), PATHS)
def test_parse_table(text: str, path: tuple | None) -> None:
    if path is None:
        with pytest.raises(ConditionError, match="malformed field path"):
            parse_path(text)
    else:
        assert parse_path(text) == path


@pytest.mark.parametrize(("text", "path"), [p for p in PATHS if p[1] is not None])
def test_format_parses_back(text: str, path: tuple) -> None:
    assert parse_path(format_path(path)) == path


# path -> text, topic reference
FORMATS = [
    ((), "", "t"),
    (("data",), "data", "t.data"),
    (("data", 0, "x"), "data[0].x", "t.data[0].x"),
    ((0,), "[0]", "t[0]"),
]


@pytest.mark.parametrize(("path", "text", "ref"), FORMATS)
def test_format_table(path: tuple, text: str, ref: str) -> None:
    assert format_path(path) == text
    assert join_ref("t", path) == ref


# reference -> (topic, path) (None: refused)
REFS = [
    ("battery.data", ("battery", ("data",))),
    ("/robot/odom.pose.pose.x", ("/robot/odom", ("pose", "pose", "x"))),
    ("arr[2]", ("arr", (2,))),
    ("battery", ("battery", ())),
    (" battery.data ", ("battery", ("data",))),
    ("battery.", None),
    ("", None),
    (".data", None),
    ("battery..x", None),
]


@pytest.mark.parametrize(("ref", "split"), REFS)
def test_split_ref_table(ref: str, split: tuple | None) -> None:
    if split is None:
        with pytest.raises(ConditionError):
            split_ref(ref)
    else:
        assert split_ref(ref) == split
        assert split_ref(join_ref(*split)) == split
