"""Where component classes and actions come from: entry points and import paths.

A component ``type`` is an entry point name in the ``sugarcoat.components`` group or an
import path ``package.module:ClassName``; it must resolve to a
:class:`sugarcoat.core.component.BaseComponent` subclass. Actions are the built-in system
actions (:data:`sugarcoat.system.model.BUILTIN_ACTIONS`) plus the ``sugarcoat.actions``
group. A name offered by two installed distributions is an error naming both.

Loading a component class imports its module, and so rclpy (components subclass
LifecycleNode): importing is not starting ROS. This module itself imports neither; nothing
here ever calls ``rclpy.init`` or creates a node. Tests inject classes with
``Registry(components={...})``.
"""

from __future__ import annotations

import functools
import inspect
import typing
from collections.abc import Mapping
from typing import Any

import attrs

from sugarcoat.errors import ComponentError
from sugarcoat.protocol.actions import BUILTIN_ACTIONS, TARGETED_ACTIONS
from sugarcoat.protocol.component_types import (
    ACTION_GROUP,
    COMPONENT_GROUP,
    annotated_config,
    entry_points_of,
    find_type,
    load_type,
    one_provider,
    optional_args,
)
from sugarcoat.system.diagnostics import did_you_mean

__all__ = [
    "COMPONENT_GROUP",
    "ACTION_GROUP",
    "ParamInfo",
    "ActionInfo",
    "ComponentInfo",
    "Registry",
    "entry_points_of",
    "default_registry",
]


_BUILTIN_DOCS = {
    "start": "Activate the component.",
    "stop": "Deactivate the component.",
    "restart": "Deactivate, then activate the component.",
    "reconfigure": "Apply a new configuration.",
    "set_param": "Set one configuration parameter.",
    "set_params": "Set several configuration parameters.",
}


@attrs.frozen
class ParamInfo:
    """One parameter of a component action: name, annotation text, default, required."""

    name: str
    annotation: str = ""
    py_type: Any = None
    default: Any = None
    required: bool = False


@attrs.frozen
class ActionInfo:
    """A component action: ``kind`` is ``action``, ``fallback`` or ``builtin``."""

    name: str
    description: str = ""
    kind: str = "action"
    params: tuple[ParamInfo, ...] = ()
    var_kwargs: bool = False

    @property
    def required(self) -> list[str]:
        """Names of the parameters without a default."""
        return [p.name for p in self.params if p.required]


@attrs.frozen
class ComponentInfo:
    """A resolved component type: its class, config class and actions."""

    type_name: str
    cls: type
    config_class: type
    actions: dict[str, ActionInfo]
    origin: str = ""


def _base_component() -> type:
    from sugarcoat.core.component import BaseComponent

    return BaseComponent


def _unwrap_optional(tp: Any) -> Any:
    rest = optional_args(tp)
    return rest[0] if len(rest) == 1 else tp


def config_class_of(cls: type) -> type:
    """A component's config class: ``cls.config_class()``, else ``__init__``'s annotation
    (an attrs class), else BaseComponentConfig."""
    getter = getattr(cls, "config_class", None)
    if callable(getter):
        found = getter()
        if isinstance(found, type):
            return found
    annotated = annotated_config(cls, attrs.has)
    if annotated is not None:
        return annotated
    from sugarcoat.config import BaseComponentConfig

    return BaseComponentConfig


def _params_of(fn: Any, spec: Any) -> tuple[tuple[ParamInfo, ...], bool]:
    sig = getattr(spec, "signature", None)
    if not isinstance(sig, inspect.Signature):
        try:
            sig = inspect.signature(fn)
        except (TypeError, ValueError):
            return (), True
    try:
        hints = typing.get_type_hints(fn) if fn is not None else {}
    except Exception:  # noqa: BLE001
        hints = {}
    params: list[ParamInfo] = []
    var_kwargs = False
    for p in sig.parameters.values():
        if p.name in ("self", "cls"):
            continue
        if p.kind is p.VAR_KEYWORD:
            var_kwargs = True
            continue
        if p.kind is p.VAR_POSITIONAL:
            continue
        tp = _unwrap_optional(hints.get(p.name, p.annotation))
        ann = getattr(tp, "__name__", "" if tp is inspect.Parameter.empty else str(tp))
        required = p.default is inspect.Parameter.empty
        params.append(ParamInfo(p.name, ann, tp if isinstance(tp, type) else None,
                                None if required else p.default, required))
    return tuple(params), var_kwargs


def actions_of(cls: type) -> dict[str, ActionInfo]:
    """The built-in actions plus ``cls.get_actions()`` (``@component_action``/``_fallback``)."""
    out = {n: ActionInfo(n, _BUILTIN_DOCS[n], "builtin", var_kwargs=True)
           for n in TARGETED_ACTIONS}
    getter = getattr(cls, "get_actions", None)
    found: Mapping[str, Any] = {}
    if callable(getter):
        try:
            found = getter() or {}
        except Exception:  # noqa: BLE001
            found = {}
    for name, spec in found.items():
        fn = getattr(cls, name, None)
        params, var_kw = _params_of(fn, spec)
        desc = getattr(spec, "description", "") or ""
        if isinstance(desc, Mapping):
            desc = str(desc.get("function", desc).get("description", ""))
        if not desc:
            doc = inspect.getdoc(fn) if fn is not None else None
            desc = doc.strip().splitlines()[0] if doc else ""
        kind = getattr(spec, "kind", "action") or "action"
        kind = str(getattr(kind, "value", kind))
        if name in TARGETED_ACTIONS:
            kind = "builtin"
        out[name] = ActionInfo(name, str(desc), kind, params, var_kw)
    return out


class Registry:
    """Resolves component types and action names, caching every class it loads.

    Args:
        components: extra (or, with ``entry_points=False``, the only) component types:
            name → class or ``"module:Class"``. Injected classes are not checked against
            BaseComponent, so tests can use light stand-ins.
        actions: extra system action names → callable (or anything).
        entry_points: also read the ``sugarcoat.components``/``sugarcoat.actions`` groups.
    """

    def __init__(self, components: Mapping[str, Any] | None = None,
                 actions: Mapping[str, Any] | None = None, entry_points: bool = True) -> None:
        self._extra = dict(components or {})
        self._extra_actions = dict(actions or {})
        self._use_eps = entry_points
        self._cache: dict[str, ComponentInfo | ComponentError] = {}

    def component_names(self) -> list[str]:
        """Every component type name known by name (entry points and injected)."""
        names = set(self._extra)
        if self._use_eps:
            names |= set(entry_points_of(COMPONENT_GROUP))
        return sorted(names)

    def action_names(self) -> list[str]:
        """Every system action name: the built-ins and the plugin actions."""
        names = set(BUILTIN_ACTIONS) | set(self._extra_actions)
        if self._use_eps:
            names |= set(entry_points_of(ACTION_GROUP))
        return sorted(names)

    def plugin_action(self, name: str) -> bool:
        """Whether ``name`` is a plugin action (raises when two distributions offer it)."""
        if name in self._extra_actions:
            return True
        return self._use_eps and one_provider(ACTION_GROUP, name) is not None

    def component(self, type_name: str) -> ComponentInfo:
        """Resolve a component ``type``.

        Raises:
            ComponentError: unknown name (with a did-you-mean hint), clashing providers,
                import failure, or not a BaseComponent subclass.
        """
        cached = self._cache.get(type_name)
        if cached is None:
            try:
                cached = self._resolve(type_name)
            except ComponentError as exc:
                cached = exc
            self._cache[type_name] = cached
        if isinstance(cached, ComponentError):
            raise cached
        return cached

    def _resolve(self, type_name: str) -> ComponentInfo:
        injected = type_name in self._extra
        target: Any = self._extra.get(type_name)
        origin = "injected"
        if target is None:
            target = find_type(type_name, entry_points=self._use_eps)
            origin = type_name if ":" in type_name else f"entry point {type_name}"
        if target is None:
            hint = did_you_mean(type_name, self.component_names()) or (
                "use an entry point name (see `sugar components`) or package.module:Class")
            raise ComponentError(f"unknown component type '{type_name}'", hint=hint,
                                 got=type_name)
        cls = load_type(target, type_name) if isinstance(target, str) else target
        if not isinstance(cls, type):
            raise ComponentError(f"'{type_name}' is not a class", got=type_name)
        base = None if injected else _base_component()
        if base is not None and not issubclass(cls, base):
            raise ComponentError(f"'{type_name}' ({cls.__module__}.{cls.__qualname__}) is not "
                                 f"a BaseComponent subclass", got=type_name)
        return ComponentInfo(type_name, cls, config_class_of(cls), actions_of(cls), origin)


@functools.cache
def default_registry() -> Registry:
    """The process-wide registry over the installed entry points."""
    return Registry()
