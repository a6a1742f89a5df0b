"""Processes mode: an action bound to a component's method runs in that component's process.

A Python recipe writes ``Action(method=driver.halt)`` with the live ``driver`` object. In
processes mode that object is only a description (the component lives in its own process):
calling it in the launcher would change nothing. :func:`remote_events` rewrites such actions
into calls of the component's ``<node>/execute_method`` from the Monitor (arguments, live
values included, bound to the method's signature and sent as JSON kwargs); the result is
the action's result, ``False`` or an error an :class:`~sugarcoat.errors.ActionError`.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Mapping
from typing import Any

from sugarcoat.errors import LaunchError

__all__ = ["remote_events", "remote_call"]


def remote_call(component: str, method: Any, monitor: Callable[[], Any]) -> Callable[..., Any]:
    """A callable running ``method`` (a bound method of a described component) remotely.

    Args:
        component: the component's fully qualified node name (``/ns/driver``).
        method: the bound method (its name and signature are used, never the object).
        monitor: returns the Monitor whose ExecuteMethod client makes the call.
    """
    name = method.__name__
    signature = inspect.signature(method)
    actions = getattr(getattr(method, "__self__", None), "get_actions", dict)()
    if name not in actions:
        raise LaunchError(
            f"{component}.{name} is not a @component_action: a component process cannot "
            "run it", path=f"{component}.{name}", expected=sorted(actions), got=name,
            hint="decorate the method with @component_action (or use threads mode)",
        )

    def call(*args: Any, **kwargs: Any) -> Any:
        bound = signature.bind(*args, **kwargs)
        result = monitor().call_component_action(component.lstrip("/"), name,
                                                 dict(bound.arguments))
        return result

    call.__name__ = name
    return call


def remote_events(events_actions: Mapping[Any, list[Any]], described: Mapping[int, str],
                  monitor: Callable[[], Any]) -> dict[Any, list[Any]]:
    """``events_actions`` with every action bound to a described component made remote.

    Args:
        events_actions: ``{event: [Action, ...]}``.
        described: ``{id(live component object): fully qualified node name}``.
        monitor: returns the Monitor (made after this rewrite).
    """
    from sugarcoat.core.action import Action

    out: dict[Any, list[Any]] = {}
    for event, actions in events_actions.items():
        new = []
        for action in actions:
            owner = getattr(action, "component", None) if isinstance(action, Action) else \
                getattr(action, "__self__", None)
            fqn = described.get(id(owner)) if owner is not None else None
            if fqn is None:
                new.append(action)
                continue
            if isinstance(action, Action):
                new.append(Action(remote_call(fqn, action.method, monitor), args=action.args,
                                  kwargs=action.kwargs, name=action.name,
                                  topic_aliases=action.topic_aliases))
            else:  # a bare bound method
                new.append(Action(remote_call(fqn, action, monitor)))
        out[event] = new
    return out
