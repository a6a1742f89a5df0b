"""Component-type resolution and config-class lookup (pure: no ROS)."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import attrs
import pytest

from sugarcoat.errors import ComponentError
from sugarcoat.protocol import component_types as ct


class _Dist:
    def __init__(self, name: str) -> None:
        self.name = name


class _EP:
    def __init__(self, name: str, value: str, dist: str) -> None:
        self.name, self.value, self.dist = name, value, _Dist(dist)


@pytest.fixture
def eps(monkeypatch: pytest.MonkeyPatch) -> Iterator[list[_EP]]:
    """Fake installed entry points of the component group."""
    fake: list[_EP] = []

    def entry_points(group: str) -> list[_EP]:
        return fake if group == ct.COMPONENT_GROUP else []

    monkeypatch.setattr(ct.md, "entry_points", entry_points)
    ct.entry_points_of.cache_clear()
    yield fake
    ct.entry_points_of.cache_clear()


# installed (name, value, dist), written type -> the import target, or the refusal
FINDS = [
    ([], "pkg.mod:Cls", "pkg.mod:Cls"),
    ([("Battery", "demo.battery:Battery", "sugarcoat")], "Battery", "demo.battery:Battery"),
    ([("Battery", "a:B", "one"), ("Battery", "a:B", "one")], "Battery", "a:B"),  # deduplicated
    ([("Battery", "a:B", "one"), ("Battery", "b:B", "two")], "Battery",
     ComponentError("several distributions: one, two")),
    ([("Battery", "a:B", "one")], "Batery", None),
]


@pytest.mark.parametrize(("installed", "written", "expected"), FINDS)
def test_find_type_table(eps: list[_EP], installed: list[tuple[str, str, str]], written: str,
                         expected: Any) -> None:
    eps.extend(_EP(*i) for i in installed)
    if isinstance(expected, Exception):
        with pytest.raises(ComponentError, match=str(expected)) as info:
            ct.find_type(written)
        assert "package.module:Class" in (info.value.hint or "")
    else:
        assert ct.find_type(written) == expected


def test_find_type_without_entry_points(eps: list[_EP]) -> None:
    eps.append(_EP("Battery", "a:B", "one"))
    assert ct.find_type("Battery", entry_points=False) is None


# target -> the class name, or the refusal
LOADS = [
    ("collections:OrderedDict", "OrderedDict"),
    ("collections.abc:Mapping", "Mapping"),
    ("no_such_module_xyz:C", ComponentError("cannot import module 'no_such_module_xyz'")),
    ("collections:NoSuch", ComponentError("has no attribute 'NoSuch'")),
    ("os.path:join", ComponentError("is not a class")),
]


@pytest.mark.parametrize(("target", "expected"), LOADS)
def test_load_type_table(target: str, expected: Any) -> None:
    if isinstance(expected, Exception):
        with pytest.raises(ComponentError, match=str(expected)):
            ct.load_type(target, "T")
    else:
        assert ct.load_type(target, "T").__name__ == expected


@attrs.define
class Conf:
    x: int = 1


@attrs.define
class SubConf(Conf):
    y: int = 2


class Plain:
    def __init__(self, config: Conf | None = None) -> None:
        self.config = config


class Child(Plain):
    def __init__(self, config: SubConf | None = None) -> None:
        super().__init__(config)


class NoAnnotation(Child):
    def __init__(self, config=None) -> None:  # type: ignore[no-untyped-def]
        super().__init__(config)


class Unrelated:
    def __init__(self, config: int = 0) -> None:
        self.config = config


@pytest.mark.parametrize(("cls", "expected"), [
    (Plain, Conf), (Child, SubConf), (NoAnnotation, SubConf), (Unrelated, None),
])
def test_annotated_config_table(cls: type, expected: type | None) -> None:
    assert ct.annotated_config(cls, attrs.has) is expected


def test_optional_args() -> None:
    assert ct.optional_args(Conf | None) == (Conf,)
    assert ct.optional_args(Conf) == (Conf,)

