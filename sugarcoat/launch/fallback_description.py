"""Processes mode: a live component's Python fallbacks as data for its process.

Each level of a :class:`~sugarcoat.core.fallbacks.ComponentFallbacks` is described on its
own (:func:`describe_fallbacks`), so one action that cannot be data never costs the others:

* a component method (``comp.restart``, ``Action(method=comp.fix, args=..., kwargs=...)``
  — positional arguments are bound to the method's signature and become JSON kwargs) or a
  system action built from a spec is data: it runs in the component's process;
* ``on_giveup`` actions that are not data (a lambda, a Python-built system action) run in
  the launcher when the component's process is given up (as before): that level is left
  out of the description, the live object keeps it;
* any other level holding an action that cannot be data is refused when the component is
  added (``add_pkg``), naming the component, the level and the action — never silently
  dropped.
"""

from __future__ import annotations

import inspect
import json
from typing import Any

from sugarcoat.errors import LaunchError

__all__ = ["describe_fallbacks"]

_HINT = ("in processes mode a fallback action must be a @component_action of the component "
         "(arguments JSON-able) or a system action spec; run Python callables in threads "
         "mode or as on_giveup (it runs in the launcher)")


def _bound_kwargs(action: Any) -> Any:
    """``{"method": name, "kwargs": {...}}`` for an Action of a component method with
    positional arguments, else None."""
    method = getattr(action, "method", None)
    owner = getattr(method, "__self__", None)
    if method is None or owner is None or getattr(action, "system_name", None) or \
            getattr(action, "has_live_values", False):
        return None
    if method.__name__ not in getattr(owner, "get_actions", dict)():
        return None
    try:
        bound = inspect.signature(method).bind(*getattr(action, "args", ()),
                                                **dict(getattr(action, "kwargs", {}) or {}))
        kwargs = dict(bound.arguments)
        json.dumps(kwargs)
    except (TypeError, ValueError):
        return None
    return {"method": method.__name__, "kwargs": kwargs} if kwargs else method.__name__


def _describe_action(action: Any) -> Any:
    from sugarcoat.core.fallbacks import describe_action

    try:
        item = describe_action(action)
        json.dumps(item)
        return item
    except Exception as exc:  # noqa: BLE001 - FallbackError, or data that isn't JSON
        item = _bound_kwargs(action)
        if item is None:
            raise ValueError(str(exc)) from exc
        return item


def describe_fallbacks(fallbacks: Any, component: str) -> dict[str, Any] | None:
    """The data form of ``fallbacks`` for ``component``'s process (None: none to send).

    Raises:
        LaunchError: a level other than ``on_giveup`` holds an action that cannot be data
            (path ``components.<name>.fallbacks.<level>[<i>]``).
    """
    if fallbacks is None or not hasattr(fallbacks, "items"):
        return None
    out: dict[str, Any] = {}
    for level, fb in fallbacks.items():
        items = []
        try:
            for i, action in enumerate(fb.actions):
                try:
                    items.append(_describe_action(action))
                except ValueError as exc:
                    if level == "on_giveup":
                        raise _LauncherSide() from exc
                    raise LaunchError(
                        f"fallback {level}[{i}] of component {component!r} ({action!r}) "
                        "cannot run in the component's process", path=f"components."
                        f"{component}.fallbacks.{level}[{i}]", expected="a component "
                        "action or a system action spec", got=repr(action), hint=_HINT,
                    ) from exc
        except _LauncherSide:
            continue  # the launcher runs it on give-up (Launcher._run_giveup)
        do = items if isinstance(fb.action, list | tuple) else items[0]
        out[level] = {"do": do, "max_retries": fb.max_retries}
    return out or None


class _LauncherSide(Exception):
    """An on_giveup fallback that stays in the launcher."""
