"""@component_action / @component_fallback: explicit registration and their rules."""

from __future__ import annotations

import inspect
from typing import Optional

import pytest

from sugarcoat.core.component import BaseComponent
from sugarcoat.core.decorators import (
    ActionSpec,
    component_action,
    component_fallback,
    get_action_spec,
)
from sugarcoat.errors import ComponentError, LifecycleError


class Decorated(BaseComponent):
    @component_action
    def bare(self, x: int, y: float = 1.0) -> bool:
        """Bare action."""
        return True

    @component_action(description={"type": "function", "function": {"name": "described"}},
                      active=True)
    def described(self) -> None:
        return None

    @component_fallback
    def fb(self) -> Optional[bool]:  # noqa: UP045 - the Optional spelling is accepted too
        return True

    def plain(self) -> bool:
        return True


class Child(Decorated):
    @component_action
    def extra(self) -> bool | None:
        return True

    def bare(self, x: int, y: float = 1.0) -> bool:  # overridden without the decorator
        return False


def test_registration_is_explicit_and_keeps_introspection() -> None:
    actions = Decorated.get_actions()
    assert {"bare", "described", "fb", "start", "stop", "restart", "reconfigure",
            "set_param", "set_params"} <= set(actions)
    assert "plain" not in actions
    spec = actions["bare"]
    assert isinstance(spec, ActionSpec) and spec.kind == "action" and not spec.active
    assert [p.name for p in spec.parameters()] == ["x", "y"]
    assert Decorated.bare.__name__ == "bare" and Decorated.bare.__doc__ == "Bare action."
    assert list(inspect.signature(Decorated.bare).parameters) == ["self", "x", "y"]
    assert actions["described"].active
    assert actions["described"].description["function"]["name"] == "described"
    assert actions["fb"].kind == "fallback"
    assert get_action_spec(Decorated.fb) is actions["fb"]


def test_subclass_inherits_and_override_keeps_registration() -> None:
    actions = Child.get_actions()
    assert "extra" in actions and "fb" in actions
    assert "bare" in actions  # registered by name: an override stays reachable
    assert "extra" not in Decorated.get_actions()


def test_return_annotation_enforced_at_decoration() -> None:
    with pytest.raises(ComponentError, match="bool or None"):
        @component_action
        def no_annotation(self):  # type: ignore[no-untyped-def]
            return True

    with pytest.raises(ComponentError):
        @component_fallback
        def returns_int(self) -> int:
            return 1


def test_string_annotations_accepted() -> None:
    def f(self) -> "bool":  # noqa: UP037
        return True

    assert get_action_spec(component_action(f)).name == "f"


def test_call_time_rules(ros_context) -> None:
    comp = Decorated("deco_comp", context=ros_context)
    try:
        with pytest.raises(LifecycleError, match="needs the component active"):
            comp.described()
        with pytest.raises(LifecycleError, match="configured"):
            comp.fb()  # unconfigured
        assert comp.bare(1) is True  # no state requirement
        comp.trigger_configure()
        assert comp.fb() is True
        comp.trigger_activate()
        assert comp.described() is None
    finally:
        comp.destroy_node()


def test_actions_need_a_lifecycle_node() -> None:
    class NotANode:
        @component_action
        def act(self) -> bool:
            return True

    with pytest.raises(ComponentError, match="lifecycle node"):
        NotANode().act()


def test_sugarcoat_utils_re_exports_the_decorators() -> None:
    """Upstream code imports the decorators from ``sugarcoat.utils``: the same objects."""
    import sugarcoat.core.decorators as decorators
    import sugarcoat.utils as utils

    for name in utils.__all__:
        assert getattr(utils, name) is getattr(decorators, name)
    assert not hasattr(utils, "action_handler")
