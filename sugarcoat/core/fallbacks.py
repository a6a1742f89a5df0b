"""Fallbacks: what a component does, by itself, when its status is a failure.

:class:`Fallback` and :class:`ComponentFallbacks` are declarative;
:class:`~sugarcoat.core.fallback_runner.FallbackRunner` holds the counters and runs them,
one attempt per tick (its module states the semantics).

Data form (processes mode, system files): ``to_dict()`` / ``from_dict(d)`` use
``{level: {"do": item | [items], "max_retries": n}}``; an item is an own action name
(``"restart"``), ``{"method": name, "kwargs": {...}}`` or a system action map
(``{"action": "log", "msg": "..."}``; ``start/stop/restart/reconfigure/set_param`` without
``component`` mean the component itself). They become :class:`MethodRef` /
:class:`SpecRef`, resolved by :meth:`ComponentFallbacks.bind` (BaseComponent does it).
A map with ``action`` is a system action (``{"action": "call_component_action",
"component": c, "method": m, "kwargs": {...}}`` calls another component's action).
With a node, the runner runs system actions in a worker thread (they wait for service
replies the component's executor thread must process; see
:mod:`sugarcoat.core.fallback_runner`); own methods run inline on the executor thread.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import attrs

from sugarcoat.errors import FallbackError
from sugarcoat.protocol.actions import TARGETED_ACTIONS, own_method_kwargs

__all__ = [
    "Fallback",
    "ComponentFallbacks",
    "MethodRef",
    "SpecRef",
    "describe_action",
]


class MethodRef:
    """A component method by name (with keyword arguments), bound later to the component.

    Args:
        name: the action name (``restart``, ``fix``, ``set_param``...).
        kwargs: keyword arguments for the call.
    """

    def __init__(self, name: str, kwargs: dict[str, Any] | None = None) -> None:
        self.name = name
        self.kwargs = dict(kwargs or {})
        self._bound: Callable[..., Any] | None = None

    def bind(self, component: Any) -> None:
        """Resolve against ``component`` (its registered actions only)."""
        actions = component.get_actions() if hasattr(component, "get_actions") else {}
        if self.name not in actions:
            raise FallbackError(
                f"component has no action named {self.name!r}",
                path=self.name, expected=sorted(actions), got=self.name,
            )
        self._bound = getattr(component, self.name)

    def __call__(self) -> Any:
        if self._bound is None:
            raise FallbackError(f"fallback action {self.name!r} is not bound to a component")
        from .action import Action  # live values ${topic.field}: the component's latest msgs

        return Action(self._bound, kwargs=self.kwargs)()

    def describe(self) -> Any:
        return {"method": self.name, "kwargs": dict(self.kwargs)} if self.kwargs else self.name

    def __repr__(self) -> str:
        return f"MethodRef({self.name!r}, {self.kwargs!r})"

class SpecRef:
    """A system action written as a spec (``{"action": "log", "msg": "..."}``), built with
    :func:`sugarcoat.core.action.build_from_spec` (:func:`sugarcoat.actions.build_action`,
    registered by that layer) and bound to the component's node by ``bind``."""

    def __init__(self, spec: dict[str, Any]) -> None:
        if not isinstance(spec.get("action"), str):
            raise FallbackError("a fallback action spec needs 'action'", got=spec)
        self.spec = dict(spec)
        self._action: Any = None

    def bind(self, component: Any) -> None:
        from .action import build_from_spec

        params = {k: v for k, v in self.spec.items() if k != "action"}
        self._action = build_from_spec(self.spec["action"], params)
        _bind_system_action(self._action, component)

    def __call__(self) -> Any:
        if self._action is None:
            raise FallbackError(f"fallback action {self.spec['action']!r} is not bound")
        return self._action()

    def describe(self) -> Any:
        return dict(self.spec)

    def __repr__(self) -> str:
        return f"SpecRef({self.spec!r})"

def _bind_system_action(action: Any, component: Any) -> None:
    if getattr(action, "is_system_action", False) and getattr(action, "context", 1) is None:
        from sugarcoat.core.action import ActionContext

        action.bind(ActionContext(component))


def _item_from_data(item: Any, owner: str | None = None) -> Callable[[], Any]:
    if isinstance(item, str):
        prefix, dot, method = item.rpartition(".")
        if dot and owner is not None and prefix != owner:
            raise FallbackError(
                "a fallback calls its own component's actions or system actions",
                path=item, got=item, hint=f"write {method!r} or a system action map",
            )
        return MethodRef(method if dot else item)
    if isinstance(item, dict):
        if "method" in item and "action" not in item:
            return MethodRef(str(item["method"]), item.get("kwargs") or {})
        name = item.get("action")
        params = {k: v for k, v in item.items() if k != "action"}
        if "component" in params or name not in TARGETED_ACTIONS:
            return SpecRef(item)
        return MethodRef(str(name), own_method_kwargs(str(name), params))
    raise FallbackError("a fallback action is a name or a map", got=item)


def describe_action(action: Any) -> Any:
    """The data form of a fallback action (see the module docstring).

    Raises:
        FallbackError: the callable cannot be described (e.g. a lambda).
    """
    if isinstance(action, MethodRef | SpecRef):
        return action.describe()
    spec = getattr(action, "spec", None)
    if isinstance(spec, dict) and "action" in spec:
        return dict(spec)
    owner = getattr(action, "__self__", None)
    name = getattr(action, "__name__", None)
    if owner is not None and name and callable(getattr(owner, "get_actions", None)):
        return name
    method = getattr(action, "method", None)  # an Action wrapping a component method
    if method is not None and not getattr(action, "system_name", None) and \
            getattr(method, "__self__", None) is not None and not getattr(action, "args", ()):
        kwargs = dict(getattr(action, "kwargs", {}) or {})
        return {"method": method.__name__, "kwargs": kwargs} if kwargs else method.__name__
    raise FallbackError("this fallback action cannot be described as data", got=action,
                        hint="use a component method or a system action spec")


def _check_action(_inst: Any, _attr: Any, value: Any) -> None:
    actions = value if isinstance(value, list | tuple) else [value]
    if not actions:
        raise FallbackError("a fallback needs at least one action", expected="callable(s)")
    for a in actions:
        if not callable(a):
            raise FallbackError("a fallback action must be callable", expected="callable", got=a)


def _check_retries(_inst: Any, _attr: Any, value: Any) -> None:
    if value is not None and (isinstance(value, bool) or not isinstance(value, int) or value < 0):
        raise FallbackError("max_retries must be None or an int >= 0", got=value)


@attrs.define
class Fallback:
    """One fallback: an action (a callable with no arguments) or a list of them.

    Args:
        action: a callable (bound method, ``Action``) or a list of callables.
        max_retries: attempts per action; ``None``: forever (single) / once each (list).
    """

    action: Callable[[], Any] | list[Callable[[], Any]] = attrs.field(validator=_check_action)
    max_retries: int | None = attrs.field(default=None, validator=_check_retries)

    @property
    def actions(self) -> list[Callable[[], Any]]:
        """The actions as a list."""
        return list(self.action) if isinstance(self.action, list | tuple) else [self.action]

    def to_dict(self) -> dict[str, Any]:
        """``{"do": item | [items], "max_retries": n}`` (raises FallbackError if a callable
        cannot be described)."""
        items = [describe_action(a) for a in self.actions]
        do = items if isinstance(self.action, list | tuple) else items[0]
        return {"do": do, "max_retries": self.max_retries}

    @classmethod
    def from_dict(cls, data: Any, owner: str | None = None) -> Fallback:
        """From ``{"do": ..., "max_retries": n}`` (or a bare item); items become refs."""
        if not isinstance(data, dict) or "do" not in data:
            data = {"do": data}
        extra = set(data) - {"do", "max_retries"}
        if extra:
            raise FallbackError(f"unknown fallback key(s) {sorted(extra)}", got=sorted(extra))
        do = data["do"]
        action: Any = (
            [_item_from_data(i, owner) for i in do] if isinstance(do, list)
            else _item_from_data(do, owner)
        )
        return cls(action=action, max_retries=data.get("max_retries"))

    def bind(self, component: Any) -> None:
        """Resolve references and bind system actions to ``component``."""
        for a in self.actions:
            if isinstance(a, MethodRef | SpecRef):
                a.bind(component)
            else:
                _bind_system_action(a, component)

    def attempts_per_action(self) -> int | None:
        """Attempts each action gets (None: unlimited)."""
        if self.max_retries is None:
            return None if len(self.actions) == 1 else 1
        return self.max_retries


def _opt_fallback(_inst: Any, attr: Any, value: Any) -> None:
    if value is not None and not isinstance(value, Fallback):
        raise FallbackError(f"{attr.name} must be a Fallback", expected="Fallback", got=value)


@attrs.define
class ComponentFallbacks:
    """The fallbacks of one component, by failure level."""

    on_any_fail: Fallback | None = attrs.field(default=None, validator=_opt_fallback)
    on_component_fail: Fallback | None = attrs.field(default=None, validator=_opt_fallback)
    on_algorithm_fail: Fallback | None = attrs.field(default=None, validator=_opt_fallback)
    on_system_fail: Fallback | None = attrs.field(default=None, validator=_opt_fallback)
    on_giveup: Fallback | None = attrs.field(default=None, validator=_opt_fallback)

    def is_empty(self) -> bool:
        """True when no fallback is set."""
        return not self.items()

    def items(self) -> list[tuple[str, Fallback]]:
        """``[(level, Fallback)]`` of the fallbacks that are set."""
        return [(f.name, getattr(self, f.name)) for f in attrs.fields(type(self))
                if getattr(self, f.name) is not None]

    def to_dict(self) -> dict[str, Any]:
        """The system-file form (see the module docstring)."""
        return {level: fb.to_dict() for level, fb in self.items()}

    @classmethod
    def from_dict(cls, data: Any, owner: str | None = None) -> ComponentFallbacks:
        """From the system-file form; bind with :meth:`bind` (BaseComponent does it)."""
        if data is None:
            return cls()
        if not isinstance(data, dict):
            raise FallbackError("fallbacks must be a mapping of level → fallback", got=data)
        names = {f.name for f in attrs.fields(cls)}
        unknown = set(data) - names
        if unknown:
            raise FallbackError(f"unknown fallback level(s) {sorted(unknown)}",
                                expected=sorted(names), got=sorted(unknown))
        return cls(**{k: Fallback.from_dict(v, owner) for k, v in data.items()
                      if v is not None})

    def bind(self, component: Any) -> None:
        """Resolve every reference against ``component`` (FallbackError if unknown)."""
        for _level, fb in self.items():
            fb.bind(component)
