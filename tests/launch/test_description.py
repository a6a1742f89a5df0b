"""Component descriptions: JSON only, class resolution, strictness (pure units)."""

from __future__ import annotations

import json

import pytest

from sugarcoat.errors import LaunchError
from sugarcoat.launch.description import ComponentSpec, resolve_class


def test_json_round_trip_is_plain_data():
    spec = ComponentSpec("driver", "tests.launch.components:TestNode", config={"x": 1.5},
                         inputs=[{"name": "/battery", "msg_type": "Float32"}],
                         namespace="robot", kwargs={"k": [1, 2]})
    text = spec.to_json()
    assert json.loads(text)["config"] == {"x": 1.5}
    again = ComponentSpec.from_json(text)
    assert again == spec
    assert again.fqn == "/robot/driver"
    assert ComponentSpec("a", "m:C").fqn == "/a"


def test_not_json_able_is_a_launch_error():
    with pytest.raises(LaunchError, match="cannot be described as JSON") as info:
        ComponentSpec("a", "m:C", config={"f": object()}).to_json()
    assert info.value.path == "components.a"


def test_bad_descriptions():
    with pytest.raises(LaunchError, match="unknown keys"):
        ComponentSpec.from_dict({"name": "a", "component_type": "m:C", "evil": 1})
    with pytest.raises(LaunchError, match="needs 'name'"):
        ComponentSpec.from_dict({"component_type": "m:C"})
    with pytest.raises(LaunchError, match="not valid JSON"):
        ComponentSpec.from_json("{nope")
    with pytest.raises(LaunchError, match="JSON object"):
        ComponentSpec.from_dict([1])  # type: ignore[arg-type]


def test_resolve_class_by_path_and_errors():
    from tests.launch.components import TestNode

    assert resolve_class("tests.launch.components:TestNode") is TestNode
    with pytest.raises(LaunchError, match="cannot import"):
        resolve_class("tests.launch.nope:X")
    with pytest.raises(LaunchError, match="not a class"):
        resolve_class("os.path:join")
    with pytest.raises(LaunchError, match="unknown component type"):
        resolve_class("no.such.entry_point")


def test_resolve_class_refuses_an_entry_point_offered_twice(monkeypatch) -> None:
    """One rule with the validator: a name two distributions offer is refused (the
    launcher used to take whichever came first)."""
    from types import SimpleNamespace

    from sugarcoat.protocol import component_types as ct

    fake = [SimpleNamespace(name="Twice", value=v, dist=SimpleNamespace(name=d))
            for v, d in (("tests.launch.components:TestNode", "one"), ("x:Y", "two"))]
    monkeypatch.setattr(ct.md, "entry_points",
                        lambda group: fake if group == ct.COMPONENT_GROUP else [])
    ct.entry_points_of.cache_clear()
    try:
        with pytest.raises(LaunchError, match="several distributions: one, two") as info:
            resolve_class("Twice", path="components.a.type")
        assert info.value.path == "components.a.type" and "package.module:Class" in info.value.hint
    finally:
        ct.entry_points_of.cache_clear()
