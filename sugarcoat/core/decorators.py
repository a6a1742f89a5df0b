"""Decorators that register component methods as actions and fallbacks.

Registration is explicit: the decorator sets ``__sugarcoat_action__`` (an :class:`ActionSpec`)
on the wrapper, and :class:`~sugarcoat.core.component.BaseComponent` collects them
(:func:`collect_actions`) in ``__init_subclass__``. ``sugarcoat.utils`` re-exports the
decorators (upstream code imports them from there). No source text is read;
``functools.wraps`` keeps names, docstrings and signatures for introspection.

Rules (checked by the decorators):

* the return annotation is checked at decoration: a fallback returns ``bool`` or ``None``
  (or ``bool | None``); an action may return any JSON-able value but must say so (a
  missing annotation raises :class:`~sugarcoat.errors.ComponentError`);
* the method must be called on a ``LifecycleNode`` (a ``BaseComponent``);
* ``@component_action(active=True)``: the component must be ``active`` when called, else
  :class:`~sugarcoat.errors.LifecycleError` is **raised** (over ExecuteMethod this becomes
  ``success=False`` with the reason);
* ``@component_fallback``: rclpy must be running and the component at least ``inactive``
  (configured), else LifecycleError is raised.
"""

from __future__ import annotations

import functools
import inspect
from collections.abc import Callable
from typing import Any, Literal, TypeVar

import attrs

from sugarcoat.errors import ComponentError, LifecycleError

__all__ = [
    "ActionSpec",
    "component_action",
    "component_fallback",
    "collect_actions",
    "get_action_spec",
    "ACTION_ATTR",
]

ACTION_ATTR = "__sugarcoat_action__"
F = TypeVar("F", bound=Callable[..., Any])

_OK_RETURNS = {
    "bool", "None", "bool | None", "None | bool", "Optional[bool]", "typing.Optional[bool]"
}


@attrs.frozen
class ActionSpec:
    """What a decorated method declares.

    Attributes:
        name: the method name (the action's name in system files and ExecuteMethod).
        kind: ``action`` or ``fallback``.
        description: optional OpenAI-style tool description dict.
        active: the component must be active for the call.
        signature: the method's signature (with ``self``).
    """

    name: str
    kind: Literal["action", "fallback"]
    description: dict[str, Any] | None
    active: bool
    signature: inspect.Signature = attrs.field(eq=False)

    def parameters(self) -> list[inspect.Parameter]:
        """The call parameters, without ``self``."""
        return list(self.signature.parameters.values())[1:]


def _check_return(func: Callable[..., Any], kind: str = "fallback") -> None:
    """An action may return any JSON-able value (annotated); a fallback bool or None."""
    ann = inspect.signature(func).return_annotation
    if kind == "action" and ann is not inspect.Signature.empty:
        return
    ok = ann is bool or ann is None or ann is type(None)
    if not ok and isinstance(ann, str):
        ok = ann.replace(" ", "").strip("'\"") in {s.replace(" ", "") for s in _OK_RETURNS}
    if not ok and ann is not inspect.Signature.empty:
        import typing

        args = set(typing.get_args(ann))
        ok = bool(args) and args <= {bool, type(None)}
    if not ok:
        got = "no annotation" if ann is inspect.Signature.empty else repr(ann)
        what = ("must be annotated with what it returns (bool or None for success, any "
                "JSON-able type for a result)") if kind == "action" else \
            "must be annotated to return bool or None"
        raise ComponentError(
            f"{func.__qualname__} {what}",
            path=func.__qualname__,
            expected="-> bool or -> None" if kind == "fallback" else "a return annotation",
            got=got,
            hint="add a return annotation, e.g. `def halt(self) -> bool:`",
        )


def _state_of(node: Any) -> str:
    from rclpy.lifecycle import LifecycleNode

    if not isinstance(node, LifecycleNode):
        raise ComponentError(
            "component actions can only be called on a lifecycle node",
            expected="a BaseComponent instance",
            got=type(node).__name__,
        )
    label = getattr(node, "lifecycle_state", None)
    if isinstance(label, str):
        return label
    from .rclpy_adapter import state_label

    return state_label(node)


def _decorate(
    func: Callable[..., Any],
    kind: Literal["action", "fallback"],
    description: dict[str, Any] | None,
    active: bool,
) -> Callable[..., Any]:
    if not callable(func):
        raise ComponentError(f"@component_{kind} must decorate a method", got=func)
    _check_return(func, kind)
    name = func.__name__

    @functools.wraps(func)
    def wrapper(self: Any, *args: Any, **kwargs: Any) -> Any:
        state = _state_of(self)
        if kind == "action" and active and state != "active":
            raise LifecycleError(
                f"action {name!r} needs the component active",
                path=f"{getattr(self, 'get_name', lambda: '?')()}.{name}",
                expected="active",
                got=state,
            )
        if kind == "fallback":
            ctx = getattr(self, "context", None)
            if ctx is not None and not ctx.ok():
                raise LifecycleError(f"fallback {name!r}: rclpy is not running")
            if state not in ("inactive", "active"):
                raise LifecycleError(
                    f"fallback {name!r} needs the component configured",
                    expected="inactive or active",
                    got=state,
                )
        return func(self, *args, **kwargs)

    spec = ActionSpec(
        name=name,
        kind=kind,
        description=description,
        active=active,
        signature=inspect.signature(func),
    )
    setattr(wrapper, ACTION_ATTR, spec)
    return wrapper


def component_action(
    func: F | None = None,
    *,
    description: dict[str, Any] | None = None,
    active: bool = False,
) -> Any:
    """Register a method as a component action (bare or with arguments).

    Args:
        func: the method (when used bare, ``@component_action``).
        description: an OpenAI-compatible tool description dict.
        active: require the component to be active at call time (else LifecycleError).
    """
    if func is not None:
        return _decorate(func, "action", description, active)
    return lambda f: _decorate(f, "action", description, active)


def component_fallback(
    func: F | None = None, *, description: dict[str, Any] | None = None
) -> Any:
    """Register a method as a fallback: callable when the component is inactive or active."""
    if func is not None:
        return _decorate(func, "fallback", description, False)
    return lambda f: _decorate(f, "fallback", description, False)


def get_action_spec(obj: Any) -> ActionSpec | None:
    """The ActionSpec of a decorated function or bound method, or None."""
    return getattr(getattr(obj, "__func__", obj), ACTION_ATTR, None)


def collect_actions(cls: type) -> dict[str, ActionSpec]:
    """Decorated methods along the MRO. An override keeps its base's registration (the
    action is known by name); overriding with a non-callable removes it."""
    found: dict[str, ActionSpec] = {}
    for klass in reversed(cls.__mro__):
        for name, value in vars(klass).items():
            spec = getattr(value, ACTION_ATTR, None)
            if isinstance(spec, ActionSpec):
                found[name] = spec
            elif name in found and not callable(value):
                del found[name]
    return found
