"""What every system-action factory shares: argument checks and the factory marker."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from sugarcoat.core.action import FACTORY_ATTR, Action
from sugarcoat.errors import ActionError
from sugarcoat.limits import MAX_TIMEOUT_S, LimitError, check_seconds
from sugarcoat.logs import LOG_LEVELS

__all__: list[str] = []  # private helpers of the sugarcoat.actions modules

_LEVELS = LOG_LEVELS


def _factory(impl: Callable[..., Any]) -> Callable[[Callable[..., Action]], Callable[..., Action]]:
    def mark(fn: Callable[..., Action]) -> Callable[..., Action]:
        setattr(fn, FACTORY_ATTR, impl)
        return fn

    return mark


def _check_component(component: Any) -> str:
    name = getattr(component, "get_name", None)
    if callable(name):
        return str(name())
    if not isinstance(component, str) or not component:
        raise ActionError("a component name is needed", expected="str", got=component)
    return component


def _limited(check: Callable[..., float], value: Any, label: str, **kw: Any) -> float:
    """``check(value, ...)`` of :mod:`sugarcoat.limits`, its LimitError as an ActionError."""
    try:
        return check(value, what=label, path=label, **kw)
    except LimitError as exc:
        raise ActionError(exc.message, path=label, expected=exc.expected, got=exc.got,
                          hint=exc.hint) from exc


def _check_timeout(timeout: Any) -> float | None:
    if timeout is None:
        return None
    return _limited(check_seconds, timeout, "timeout", maximum=MAX_TIMEOUT_S, positive=True)
