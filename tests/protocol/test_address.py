"""The component-address vocabulary: node name + namespace, fqn, qualified names, parsing."""

from __future__ import annotations

import subprocess
import sys

import pytest

from sugarcoat.errors import SugarcoatError
from sugarcoat.protocol.address import (
    MAX_FQN,
    AddressError,
    ComponentAddress,
    address_of,
    check_namespace,
    check_node_name,
    join_namespace,
    parse_address,
)


def test_make_and_fqn() -> None:
    a = ComponentAddress.make("battery", "front")
    assert (a.namespace, a.name, a.fqn) == ("/front", "battery", "/front/battery")
    assert ComponentAddress.make("battery").fqn == "/battery"
    assert ComponentAddress.make("battery", "front", base="/robot1").fqn == \
        "/robot1/front/battery"
    assert ComponentAddress.make("battery", "/abs", base="/robot1").fqn == "/abs/battery"
    assert str(a) == "/front/battery"


def test_services_and_status_topic() -> None:
    a = ComponentAddress.make("battery", "front/x")
    assert a.service("change_state") == "/front/x/battery/change_state"
    assert a.status_topic == "/front/x/battery/status"
    assert ComponentAddress.make("b").status_topic == "/b/status"


@pytest.mark.parametrize(("ns", "base", "qualified"), [
    ("front", None, "front.battery"),
    ("front/x", None, "front.x.battery"),
    ("", None, "battery"),
    ("front", "/robot1", "front.battery"),
    ("", "/robot1", "battery"),
])
def test_qualified_roundtrip(ns: str, base: str | None, qualified: str) -> None:
    a = ComponentAddress.make("battery", ns, base=base)
    assert a.qualified(base) == qualified
    assert parse_address(qualified, base=base) == a
    assert parse_address(a.fqn) == a


def test_qualified_outside_base() -> None:
    with pytest.raises(AddressError, match="not under"):
        ComponentAddress.make("battery", "/other").qualified("/robot1")
    # /robot10 is not under /robot1
    with pytest.raises(AddressError):
        ComponentAddress.make("battery", "/robot10").qualified("/robot1")


@pytest.mark.parametrize(("text", "fqn"), [
    ("/front/battery", "/front/battery"),
    ("front/battery", "/front/battery"),
    ("front.battery", "/front/battery"),
    ("battery", "/battery"),
    ("/battery", "/battery"),
])
def test_parse(text: str, fqn: str) -> None:
    assert parse_address(text).fqn == fqn


@pytest.mark.parametrize("text", ["", "/", "front/", "front//battery", "front.bat/tery",
                                  "1front.battery", "front.9battery", "front.bat-tery",
                                  "front..battery", 3])
def test_parse_refuses(text: object) -> None:
    with pytest.raises(AddressError) as info:
        parse_address(text)  # type: ignore[arg-type]
    assert isinstance(info.value, SugarcoatError)
    assert info.value.hint


@pytest.mark.parametrize("name", ["", "9lives", "a-b", "a/b", "a.b", "x" * 256, None, "a b"])
def test_node_name_rules(name: object) -> None:
    with pytest.raises(AddressError):
        check_node_name(name)


def test_node_name_ok() -> None:
    assert check_node_name("_battery2") == "_battery2"
    assert check_node_name("x" * 255) == "x" * 255


@pytest.mark.parametrize(("ns", "out"), [("", "/"), ("/", "/"), ("front", "/front"),
                                         ("/a/b_2", "/a/b_2")])
def test_namespace_ok(ns: str, out: str) -> None:
    assert check_namespace(ns) == out


@pytest.mark.parametrize("ns", ["/x/", "//", "/a//b", "/9a", "/a-b", "~x", "{ns}", 5,
                                "/" + "a" * MAX_FQN])
def test_namespace_refused(ns: object) -> None:
    with pytest.raises(AddressError):
        check_namespace(ns)


def test_join_namespace() -> None:
    assert join_namespace() == "/"
    assert join_namespace("", None, "/") == "/"
    assert join_namespace("/robot", "front", "x") == "/robot/front/x"
    assert join_namespace("robot", "/abs") == "/abs"


def test_fqn_too_long() -> None:
    with pytest.raises(AddressError, match="longer"):
        ComponentAddress.make("n" * 200, "m" * 60)


def test_direct_construction_is_checked() -> None:
    with pytest.raises(AddressError):
        ComponentAddress("front", "battery")  # not absolute
    with pytest.raises(AddressError):
        ComponentAddress("/front", "bat-tery")


def test_address_of_a_node_like_object() -> None:
    class Node:
        def get_name(self) -> str:
            return "battery"

        def get_namespace(self) -> str:
            return "/front"

    assert address_of(Node()).fqn == "/front/battery"


def test_orders_and_hashes() -> None:
    a, b = ComponentAddress.make("b", "front"), ComponentAddress.make("a", "rear")
    assert sorted([b, a])[0] == a  # by namespace first
    assert len({a, b, ComponentAddress.make("b", "/front")}) == 2


def test_pure() -> None:
    code = ("import sys, sugarcoat.protocol.address; "
            "print(any(m == 'rclpy' or m.startswith('rclpy.') for m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=60, check=True)
    assert out.stdout.strip() == "False"
