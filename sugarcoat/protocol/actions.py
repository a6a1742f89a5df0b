"""The system-file action grammar: which actions exist, which target a component, their
parameters, and how one written action reads.

One table (:data:`BUILTIN_ACTIONS`) names every built-in system action with its
parameters (key, JSON Schema, whether required); the checker, the schema generator, the
model filler, ``core.fallbacks`` and ``sugarcoat.actions`` read it. The runtime classes of
the actions stay in :mod:`sugarcoat.actions`; this module only says what may be written.

An action is written as:

- ``component.method`` (a string) or ``{action: component.method, args: {...}}``;
- a bare name in a fallback: an action of the fallback's own component (``restart``,
  ``fix``);
- ``{action: NAME, ...parameters}``: a system action; the *targeted* ones (those with a
  ``component`` parameter: :data:`TARGETED_ACTIONS`) default to the fallback's own component.

Example:
    >>> parse_action("driver.halt", None)
    ActionRef(action='driver.halt', component='driver', method='halt', params={}, bare=True)
    >>> parse_action({"action": "restart", "wait_time": 1}, "driver").component
    'driver'
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

__all__ = [
    "ActionRef",
    "BUILTIN_ACTIONS",
    "NAME_PATTERN",
    "ParamSpec",
    "TARGETED_ACTIONS",
    "TOPIC_REF",
    "own_method_kwargs",
    "parse_action",
]

NAME_PATTERN = r"^[A-Za-z][A-Za-z0-9_]*$"
"""A key of the system file (component, topic, event names)."""

TOPIC_REF: dict[str, Any] = {
    "if": {"type": "object"},
    "then": {"$ref": "#/$defs/TopicSpec"},
    "else": {"type": "string", "pattern": NAME_PATTERN},
}
"""The JSON Schema of a topic reference: a topic key or an inline topic."""


@dataclass(frozen=True)
class ParamSpec:
    """One parameter of a built-in action: its key, JSON Schema, and whether it is required."""

    name: str
    schema: dict[str, Any]
    doc: str
    required: bool = False


_COMP = ParamSpec("component", {"type": "string", "pattern": NAME_PATTERN},
                  "the component (default in a fallback: the component itself)")

BUILTIN_ACTIONS: dict[str, tuple[str, tuple[ParamSpec, ...]]] = {
    "start": ("Activate a component.", (_COMP,)),
    "stop": ("Deactivate a component.", (_COMP,)),
    "restart": ("Deactivate then activate a component.", (
        _COMP, ParamSpec("wait_time", {"type": "number", "minimum": 0},
                         "seconds to wait between stop and start"))),
    "reconfigure": ("Reconfigure a component from a map or a file.", (
        _COMP,
        ParamSpec("config", {"type": "object"}, "configuration keys to set"),
        ParamSpec("config_file", {"type": "string"}, "a configuration file"),
        ParamSpec("keep_alive", {"type": "boolean"}, "reconfigure without deactivating"))),
    "set_param": ("Set one configuration parameter of a component.", (
        _COMP,
        ParamSpec("name", {"type": "string"}, "the parameter's name", True),
        ParamSpec("value", {}, "its new value", True),
        ParamSpec("keep_alive", {"type": "boolean"}, "set it without deactivating"))),
    "set_params": ("Set several configuration parameters of a component.", (
        _COMP,
        ParamSpec("params", {"type": "object"}, "map of parameter name to value", True),
        ParamSpec("keep_alive", {"type": "boolean"}, "set them without deactivating"))),
    "publish_message": ("Publish a message on a topic (once, or at a rate).", (
        ParamSpec("topic", TOPIC_REF, "a topic key or an inline topic", True),
        ParamSpec("msg", {"type": "object"}, "the message's fields", True),
        ParamSpec("rate", {"type": "number", "exclusiveMinimum": 0}, "publish at this rate (Hz)"),
        ParamSpec("duration", {"type": "number", "exclusiveMinimum": 0},
                  "keep publishing for this long (s)"),
        ParamSpec("frame_id", {"type": "string"},
                  "frame_id of a stamped message (a ${topic.field} live value too)"))),
    "call_service": ("Call a ROS service.", (
        ParamSpec("service", {"type": "string", "minLength": 1}, "the service name", True),
        ParamSpec("type", {"type": "string", "minLength": 1},
                  "the service type, e.g. std_srvs/srv/Trigger", True),
        ParamSpec("request", {"type": "object"}, "the request's fields"))),
    "send_goal": ("Send a goal to a ROS action server.", (
        ParamSpec("server", {"type": "string", "minLength": 1}, "the action server name", True),
        ParamSpec("type", {"type": "string", "minLength": 1}, "the action type", True),
        ParamSpec("goal", {"type": "object"}, "the goal's fields"))),
    "log": ("Write a log line.", (
        ParamSpec("msg", {"type": "string"}, "the text; ${topic.field} is filled in", True),
        ParamSpec("level", {"enum": ["debug", "info", "warn", "error"], "default": "info"},
                  "the log level"))),
}
"""Built-in system action → (description, parameters)."""

TARGETED_ACTIONS: tuple[str, ...] = tuple(
    name for name, (_doc, params) in BUILTIN_ACTIONS.items()
    if any(p.name == "component" for p in params))
"""The actions on one component (``start`` ... ``set_params``); each is also an action of
every component (its own method of that name), so a fallback may write it bare."""


def own_method_kwargs(name: str, params: Mapping[str, Any]) -> dict[str, Any]:
    """The keyword arguments of the component's own method ``name`` that a targeted action
    written without a ``component`` (in a fallback) calls, from the action's parameters.

    ``reconfigure``'s ``config``/``config_file`` are the method's ``new_config``;
    ``set_params``' ``{name: value}`` map is its ``names`` and ``values``.

    Raises:
        KeyError: ``name`` is not one of :data:`TARGETED_ACTIONS`.
    """
    if name not in TARGETED_ACTIONS:
        raise KeyError(name)
    kwargs = dict(params)
    if name == "reconfigure":
        for key in ("config", "config_file"):
            if key in kwargs:
                kwargs["new_config"] = kwargs.pop(key)
    elif name == "set_params" and isinstance(kwargs.get("params"), Mapping):
        values = kwargs.pop("params")
        kwargs["names"], kwargs["values"] = list(values), list(values.values())
    return kwargs


@dataclass(frozen=True)
class ActionRef:
    """One written action, read.

    Attributes:
        action: the name as written (``driver.halt``, ``restart``, ``log``).
        component: the component it concerns (the dotted prefix, the ``component``
            parameter, or the owner for a bare name / a targeted action); None for
            system-wide actions.
        method: the component method it calls (``component.method`` and a fallback's bare
            names); None for a system action.
        params: the method's ``args`` or the system action's parameters (without
            ``action`` and ``component``).
        bare: written as a string.
    """

    action: str
    component: str | None
    method: str | None
    params: dict[str, Any] = field(default_factory=dict)
    bare: bool = False

    @property
    def is_method(self) -> bool:
        """True when it calls a component method."""
        return self.method is not None

    @property
    def qualified(self) -> bool:
        """True for ``component.method`` (the component written in the name)."""
        return self.method is not None and "." in self.action


def parse_action(value: Any, owner: str | None) -> ActionRef | None:
    """Read one action of an event (``owner`` None) or of ``owner``'s fallbacks.

    Shapes are not checked beyond telling the forms apart (the JSON Schema does that):
    a value that is neither a string nor a map with a string ``action`` gives None.
    A bare name in an event reads as a system action (the checker then asks for its
    parameters or a component).
    """
    if isinstance(value, str):
        comp, dot, method = value.partition(".")
        if dot:
            return ActionRef(value, comp, method, {}, True)
        if owner is not None:
            return ActionRef(value, owner, value, {}, True)
        return ActionRef(value, None, None, {}, True)
    if not isinstance(value, Mapping) or not isinstance(value.get("action"), str):
        return None
    name = value["action"]
    params = {k: v for k, v in value.items() if k != "action"}
    comp, dot, method = name.partition(".")
    if dot:
        args = params.get("args")
        return ActionRef(name, comp, method, dict(args) if isinstance(args, Mapping) else {})
    target = params.pop("component", None)
    if target is None and name in TARGETED_ACTIONS:
        target = owner
    return ActionRef(name, target, None, params)
