"""The system actions by name, third-party entry points, and ``build_action`` (data form)."""

from __future__ import annotations

import difflib
from collections.abc import Callable, Mapping
from importlib.metadata import entry_points
from typing import Any

from sugarcoat.core.action import FACTORY_ATTR, Action, register_spec_builder
from sugarcoat.errors import ActionError
from sugarcoat.protocol.component_types import ACTION_GROUP

from .calls import call_component_action, send_action_goal, send_srv_request, trigger_service
from .lifecycle import restart, start, stop
from .log_message import log
from .parameters import reconfigure, set_params, update_parameter, update_parameters
from .publish import publish_message

__all__ = ["SYSTEM_ACTIONS", "build_action", "get_action_factory", "load_entry_point_actions"]


SYSTEM_ACTIONS: dict[str, Callable[..., Action]] = {
    "publish_message": publish_message,
    "send_srv_request": send_srv_request,
    "call_service": send_srv_request,
    "trigger_service": trigger_service,
    "send_action_goal": send_action_goal,
    "send_goal": send_action_goal,
    "start": start,
    "stop": stop,
    "restart": restart,
    "reconfigure": reconfigure,
    "update_parameter": update_parameter,
    "set_param": update_parameter,
    "update_parameters": update_parameters,
    "set_params": set_params,
    "call_component_action": call_component_action,
    "log": log,
}
"""Built-in system actions by name (system-file spellings included)."""

# system-file parameter names -> factory keyword names
_SPEC_KEYS: dict[str, dict[str, str]] = {
    "publish_message": {"rate": "publish_rate", "duration": "publish_period"},
    "call_service": {"service": "srv_name", "type": "srv_type", "request": "srv_request_msg"},
    "send_goal": {"server": "server_name", "type": "server_type", "goal": "request_msg"},
    "set_param": {"name": "param_name", "value": "new_value"},
}


def load_entry_point_actions(group: str = ACTION_GROUP) -> dict[str, Callable[..., Any]]:
    """The callables registered in entry point ``group`` (name → loaded object).

    An entry point that fails to load is skipped; :func:`get_action_factory` reports it.
    """
    out: dict[str, Callable[..., Any]] = {}
    for ep in entry_points(group=group):
        try:
            obj = ep.load()
        except Exception:  # noqa: S112 - reported on use
            continue
        if callable(obj):
            out[ep.name] = obj
    return out


def get_action_factory(name: str) -> Callable[..., Any]:
    """A built-in system action or a ``sugarcoat.actions`` entry point, by name.

    Raises:
        ActionError: unknown name (with a did-you-mean hint).
    """
    if name in SYSTEM_ACTIONS:
        return SYSTEM_ACTIONS[name]
    third = load_entry_point_actions()
    if name in third:
        return third[name]
    known = sorted(set(SYSTEM_ACTIONS) | set(third))
    close = difflib.get_close_matches(name, known, n=1)
    raise ActionError(f"unknown action {name!r}", expected=known, got=name,
                      hint=f"did you mean {close[0]!r}?" if close else None)


def build_action(name: str, params: Mapping[str, Any] | None = None,
                 topic_aliases: Mapping[str, str] | None = None,
                 topics: Mapping[str, Any] | None = None) -> Action:
    """An Action from a system-file style spec: ``build_action("set_param", {...})``.

    Parameter names of the system file (``rate``, ``service``, ``type``, ...) are mapped
    to the factory's; a third-party entry point that returns a plain callable is wrapped
    as ``Action(callable, kwargs=params)``.

    Args:
        name: the action's name (built-in or entry point).
        params: its parameters.
        topic_aliases: ``{key: topic_name}`` for ``${key.path}`` live values.
        topics: ``{key: Topic}``: a ``topic`` parameter given as a key is resolved through
            it, and its keys become live-value aliases.

    Raises:
        ActionError: unknown action, bad parameters, unknown topic key.
    """
    params = dict(params or {})
    if topics:
        topic_aliases = {**{k: t.name for k, t in topics.items()}, **(topic_aliases or {})}
        key = params.get("topic")
        if isinstance(key, str):
            if key not in topics:
                close = difflib.get_close_matches(key, list(topics), n=1)
                raise ActionError(f"unknown topic {key!r}", path=f"{name}.topic",
                                  expected=sorted(topics), got=key,
                                  hint=f"did you mean {close[0]!r}?" if close else None)
            params["topic"] = topics[key]
    if isinstance(params.get("topic"), Mapping):  # an inline topic {name, type, qos?}
        from sugarcoat.io.topic import Topic

        params["topic"] = Topic.from_dict(dict(params["topic"]), path=f"{name}.topic")
    # the data form of this action (ComponentFallbacks.to_dict / process descriptions)
    spec = {"action": name, **{k: (v.to_dict() if hasattr(v, "ros_msg_type") else v)
                               for k, v in params.items()}}
    factory = get_action_factory(name)
    mapping = _SPEC_KEYS.get(name, {})
    kwargs = {mapping.get(k, k): v for k, v in params.items()}
    if getattr(factory, FACTORY_ATTR, None) is None and factory not in SYSTEM_ACTIONS.values():
        result = factory
        action = Action(result, kwargs=kwargs, name=name, topic_aliases=topic_aliases)
    else:
        try:
            action = factory(**kwargs)
        except TypeError as err:
            raise ActionError(f"bad parameters for action {name!r}: {err}", path=name,
                              got=sorted(params)) from None
    if topic_aliases:
        action.topic_aliases.update(topic_aliases)
    action.spec = spec
    return action


register_spec_builder(build_action)  # the core's data forms build system actions through it
