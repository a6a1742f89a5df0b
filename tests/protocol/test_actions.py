"""The system-file action grammar (pure: no ROS)."""

from __future__ import annotations

from typing import Any

import pytest

from sugarcoat.protocol.actions import (
    BUILTIN_ACTIONS,
    TARGETED_ACTIONS,
    ActionRef,
    own_method_kwargs,
    parse_action,
)

# written, owner -> action, component, method, params, bare
PARSES: list[tuple[Any, str | None, tuple[Any, ...] | None]] = [
    ("driver.halt", None, ("driver.halt", "driver", "halt", {}, True)),
    ("driver.halt", "battery", ("driver.halt", "driver", "halt", {}, True)),
    ("restart", "driver", ("restart", "driver", "restart", {}, True)),
    ("fix", "flaky", ("fix", "flaky", "fix", {}, True)),
    ("restart", None, ("restart", None, None, {}, True)),  # the checker asks for a component
    ({"action": "driver.slow", "args": {"k": 1}}, None,
     ("driver.slow", "driver", "slow", {"k": 1}, False)),
    ({"action": "driver.slow"}, None, ("driver.slow", "driver", "slow", {}, False)),
    ({"action": "restart", "wait_time": 2}, "driver",
     ("restart", "driver", None, {"wait_time": 2}, False)),
    ({"action": "restart", "component": "b"}, "driver", ("restart", "b", None, {}, False)),
    ({"action": "set_params", "params": {"x": 1}}, "driver",
     ("set_params", "driver", None, {"params": {"x": 1}}, False)),
    ({"action": "stop"}, None, ("stop", None, None, {}, False)),
    ({"action": "log", "msg": "m"}, "driver", ("log", None, None, {"msg": "m"}, False)),
    ({"action": 3}, None, None),
    ({"msg": "no action"}, None, None),
    (42, None, None),
]


@pytest.mark.parametrize(("written", "owner", "expected"), PARSES)
def test_parse_table(written: Any, owner: str | None, expected: tuple[Any, ...] | None) -> None:
    ref = parse_action(written, owner)
    assert ref == (None if expected is None else ActionRef(*expected))


def test_qualified_and_method() -> None:
    assert parse_action("a.b", None).qualified
    own = parse_action("fix", "a")
    assert own.is_method and not own.qualified
    assert not parse_action({"action": "log", "msg": "x"}, None).is_method


def test_targeted_actions_are_the_actions_with_a_component() -> None:
    """Regression: a third list of them (core.fallbacks) lacked set_params."""
    assert TARGETED_ACTIONS == ("start", "stop", "restart", "reconfigure", "set_param",
                                "set_params")
    for name, (_doc, params) in BUILTIN_ACTIONS.items():
        assert (name in TARGETED_ACTIONS) == any(p.name == "component" for p in params)


# targeted action, file parameters -> the own method's keyword arguments
OWN = [
    ("start", {}, {}),
    ("stop", {}, {}),
    ("restart", {"wait_time": 1.5}, {"wait_time": 1.5}),
    ("set_param", {"name": "a", "value": 1}, {"name": "a", "value": 1}),
    ("set_params", {"params": {"a": 1, "b": 2}, "keep_alive": False},
     {"names": ["a", "b"], "values": [1, 2], "keep_alive": False}),
    ("reconfigure", {"config": {"a": 1}}, {"new_config": {"a": 1}}),
    ("reconfigure", {"config_file": "c.yaml", "keep_alive": True},
     {"new_config": "c.yaml", "keep_alive": True}),
]


@pytest.mark.parametrize(("name", "params", "kwargs"), OWN)
def test_own_method_kwargs_table(name: str, params: dict[str, Any],
                                 kwargs: dict[str, Any]) -> None:
    assert own_method_kwargs(name, params) == kwargs


def test_every_targeted_action_has_an_own_method_form() -> None:
    assert {n for n, _p, _k in OWN} == set(TARGETED_ACTIONS)
    with pytest.raises(KeyError):
        own_method_kwargs("log", {"msg": "x"})


def test_parameters_are_unique_and_required_ones_documented() -> None:
    for name, (doc, params) in BUILTIN_ACTIONS.items():
        names = [p.name for p in params]
        assert len(names) == len(set(names)), name
        assert doc and all(p.doc for p in params), name
