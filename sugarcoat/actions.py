"""System actions: what an event can do besides calling a component's own methods.

Each public function here is a *factory*: it checks its arguments now and returns an
:class:`~sugarcoat.core.action.Action` that runs later, in the Monitor (or in the owning
component's EventWatcher), with an :class:`~sugarcoat.core.action.ActionContext`::

    from sugarcoat import actions
    events_actions = {
        low_battery: [actions.publish_message(alerts, {"data": "low: ${/battery.data}"}),
                      actions.restart("driver"),
                      actions.log("battery at ${/battery.data}", level="warn")],
    }

``start``, ``stop`` and ``restart`` go to the Launcher through the internal event queue
when the context has one; otherwise they drive the component's lifecycle services
directly. Every service or goal call has a timeout; failures raise
:class:`~sugarcoat.errors.ActionError`, which the dispatcher logs with the event's name.

Third-party packages add actions through the ``sugarcoat.actions`` entry point group
(name → factory returning an Action, or a plain callable); see :func:`get_action_factory`.
"""

from __future__ import annotations

import copy
import difflib
import time
from collections.abc import Callable, Mapping, Sequence
from importlib.metadata import entry_points
from typing import Any

from sugarcoat.core.action import FACTORY_ATTR, Action, ActionContext, system_action
from sugarcoat.core.trace import MAX_LOG_CHARS, truncate_text
from sugarcoat.errors import ActionError
from sugarcoat.limits import (
    MAX_PERIOD_S,
    MAX_PUBLISH_RATE_HZ,
    MAX_TIMEOUT_S,
    MAX_WAIT_S,
    LimitError,
    check_rate,
    check_seconds,
)
from sugarcoat.logs import LOG_LEVELS, log_at
from sugarcoat.protocol import lifecycle

__all__ = [
    "SYSTEM_ACTIONS",
    "build_action",
    "call_component_action",
    "get_action_factory",
    "load_entry_point_actions",
    "log",
    "publish_message",
    "reconfigure",
    "restart",
    "send_action_goal",
    "set_params",
    "send_srv_request",
    "start",
    "stop",
    "trigger_service",
    "update_parameter",
    "update_parameters",
]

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


# --------------------------------------------------------------------------- publish


def _to_msg(ctx: ActionContext, topic: Any, msg: Any, frame_id: str | None = None) -> Any:
    """Convert ``msg`` as a component's output would be (``sugarcoat.io.Publisher.to_msg``).

    The topic's SupportedType converts it (a ready message passes, a dict of fields goes
    through ``msg_from_dict``, other data through the type's ``convert``); a message with a
    ``std_msgs/Header`` gets ``frame_id`` (when given) and, when its stamp is zero, the
    node's current time. A ready message is copied first: the Action keeps that object
    for every firing, and stamping it in place would freeze its first stamp.
    """
    if isinstance(msg, topic.ros_msg_type):
        msg = copy.deepcopy(msg)
    return ctx.io_publisher(topic).to_msg(msg, frame_id=frame_id)


@system_action("publish_message")
def _publish_message(ctx: ActionContext, topic: Any, msg: Any, publish_rate: float | None = None,
                     publish_period: float | None = None, wait_for_subscriber: float = 1.0,
                     frame_id: str | None = None) -> bool:
    pub = ctx.publisher(topic)
    if publish_rate is None:
        ctx.wait_matched(topic, wait_for_subscriber)  # the first message is not lost
        pub.publish(_to_msg(ctx, topic, msg, frame_id))  # stamped now, after the wait
        return True
    end = None if publish_period is None else ctx.now() + publish_period
    pub.publish(_to_msg(ctx, topic, msg, frame_id))  # a conversion error is raised here
    holder: list[Any] = []

    def stop() -> None:
        if holder:
            ctx.cancel_timer(holder[0])

    def tick() -> None:
        if end is not None and ctx.now() >= end - 1e-4:
            stop()
            return
        try:  # converted again so that each message gets its own stamp
            pub.publish(_to_msg(ctx, topic, msg, frame_id))
        except Exception as err:  # never raise into the executor
            ctx.logger.error(f"publish_message on {topic.name}: {err}; stopped")
            stop()

    holder.append(ctx.create_timer(1.0 / publish_rate, tick))
    return True


def _prepare_publish(ctx: ActionContext, topic: Any, *_: Any, **__: Any) -> None:
    ctx.publisher(topic)


_publish_message.prepare = _prepare_publish  # type: ignore[attr-defined]


@_factory(_publish_message)
def publish_message(topic: Any, msg: Any, publish_rate: float | None = None,
                    publish_period: float | None = None,
                    wait_for_subscriber: float = 1.0, frame_id: str | None = None) -> Action:
    """Publish ``msg`` on ``topic`` once, or at ``publish_rate`` Hz (for ``publish_period`` s,
    forever if None).

    Args:
        topic: a ``Topic``.
        msg: a message of the topic's type, a dict of its fields (may hold live values),
            or data its SupportedType converts.
        publish_rate: Hz; None publishes once.
        publish_period: seconds of publishing at the rate; None: until shutdown.
        wait_for_subscriber: once-only: seconds to wait for a subscriber to match first.
        frame_id: set on the header of stamped messages (may be a live value).

    Messages are converted with the topic's SupportedType like a component's outputs
    (``sugarcoat.io.Publisher``): stamped ones get the node's time when their stamp is
    zero (each message at a rate gets its own) and keep ``frame_id``.
    """
    if not hasattr(topic, "ros_msg_type"):
        raise ActionError("publish_message needs a Topic", path="topic", got=topic)
    if publish_rate is not None:
        publish_rate = _limited(check_rate, publish_rate, "publish_rate",
                                maximum=MAX_PUBLISH_RATE_HZ)
    if publish_period is not None:
        publish_period = _limited(check_seconds, publish_period, "publish_period",
                                  maximum=MAX_PERIOD_S, positive=True)
    if publish_period is not None and publish_rate is None:
        raise ActionError("publish_period needs publish_rate", path="publish_period")
    if frame_id is not None and not isinstance(frame_id, str):
        raise ActionError("frame_id must be a string", path="frame_id", got=frame_id)
    return Action(_publish_message, (topic, msg),
                  {"publish_rate": publish_rate, "publish_period": publish_period,
                   "wait_for_subscriber": wait_for_subscriber, "frame_id": frame_id},
                  name="publish_message")


# ------------------------------------------------------------------ services, goals


@system_action("send_srv_request")
def _send_srv_request(ctx: ActionContext, srv_name: str, srv_type: Any, srv_request_msg: Any,
                      timeout: float | None = None) -> Any:
    return ctx.call_service(srv_type, srv_name, srv_request_msg, timeout)


@_factory(_send_srv_request)
def send_srv_request(srv_name: str, srv_type: Any, srv_request_msg: Any = None,
                     timeout: float | None = None) -> Action:
    """Call service ``srv_name`` of ``srv_type`` (class or ``pkg/srv/Name``) with a request
    (instance or dict of fields); returns the response."""
    from sugarcoat.core.action import import_interface

    cls = import_interface(srv_type, "srv")
    req = {} if srv_request_msg is None else srv_request_msg
    return Action(_send_srv_request, (srv_name, cls, req), {"timeout": _check_timeout(timeout)},
                  name=f"send_srv_request({srv_name})")


@system_action("trigger_service")
def _trigger_service(ctx: ActionContext, srv_name: str, timeout: float | None = None) -> bool:
    from std_srvs.srv import Trigger

    res = ctx.call_service(Trigger, srv_name, Trigger.Request(), timeout)
    if not res.success:
        raise ActionError(f"{srv_name} answered success=false: {res.message}", path=srv_name)
    return True


@_factory(_trigger_service)
def trigger_service(srv_name: str, timeout: float | None = None) -> Action:
    """Call a ``std_srvs/srv/Trigger`` service; an answer with success=false is an error."""
    return Action(_trigger_service, (srv_name,), {"timeout": _check_timeout(timeout)},
                  name=f"trigger_service({srv_name})")


@system_action("send_action_goal")
def _send_action_goal(ctx: ActionContext, server_name: str, server_type: Any, request_msg: Any,
                      timeout: float | None = None, wait_result: bool = False) -> Any:
    return ctx.send_goal(server_type, server_name, request_msg, timeout, wait_result)


@_factory(_send_action_goal)
def send_action_goal(server_name: str, server_type: Any, request_msg: Any = None,
                     timeout: float | None = None, wait_result: bool = False) -> Action:
    """Send a goal to action server ``server_name``; returns the goal handle once accepted
    (or the result with ``wait_result=True``)."""
    from sugarcoat.core.action import import_interface

    cls = import_interface(server_type, "action")
    goal = {} if request_msg is None else request_msg
    return Action(_send_action_goal, (server_name, cls, goal),
                  {"timeout": _check_timeout(timeout), "wait_result": bool(wait_result)},
                  name=f"send_action_goal({server_name})")


# ----------------------------------------------------------------------- lifecycle


def _run_lifecycle(ctx: ActionContext, goal: str, component: str, timeout: float | None,
                   wait_time: float | None = None) -> bool:
    """Plan ``goal`` (start|stop|restart) from the component's state and run it over its
    lifecycle services; a refused transition raises."""
    def step(label: str) -> bool:
        if not ctx.change_state(component, label, timeout):
            raise ActionError(f"{component} refused to {label}", path=component)
        return True

    def wait() -> bool:
        if wait_time:
            time.sleep(wait_time)  # asked for by the user, in an action worker thread
        return False

    if not lifecycle.execute(goal, lambda: ctx.get_state(component, timeout), step, wait):
        raise ActionError(f"{component} cannot {goal} (it is finalized)", path=component)
    return True


@system_action("start")
def _start(ctx: ActionContext, component: str, timeout: float | None = None) -> bool:
    if ctx.emit("start", component):
        return True
    return _run_lifecycle(ctx, "start", component, timeout)


@system_action("stop")
def _stop(ctx: ActionContext, component: str, timeout: float | None = None) -> bool:
    if ctx.emit("stop", component):
        return True
    return _run_lifecycle(ctx, "stop", component, timeout)


@system_action("restart")
def _restart(ctx: ActionContext, component: str, timeout: float | None = None,
             wait_time: float | None = None) -> bool:
    if ctx.emit("restart", component, {"wait_time": wait_time} if wait_time else None):
        return True
    return _run_lifecycle(ctx, "restart", component, timeout, wait_time)


@_factory(_start)
def start(component: Any, timeout: float | None = None) -> Action:
    """Bring ``component`` to ACTIVE (via the Launcher when there is one)."""
    name = _check_component(component)
    return Action(_start, (name,), {"timeout": _check_timeout(timeout)}, name=f"start({name})")


@_factory(_stop)
def stop(component: Any, timeout: float | None = None) -> Action:
    """Deactivate ``component`` (via the Launcher when there is one)."""
    name = _check_component(component)
    return Action(_stop, (name,), {"timeout": _check_timeout(timeout)}, name=f"stop({name})")


@_factory(_restart)
def restart(component: Any, timeout: float | None = None,
            wait_time: float | None = None) -> Action:
    """Restart ``component`` (the Launcher restarts its process or cycles its lifecycle),
    waiting ``wait_time`` seconds between stop and start when given."""
    name = _check_component(component)
    if wait_time is not None:
        wait_time = _limited(check_seconds, wait_time, "wait_time", maximum=MAX_WAIT_S)
    return Action(_restart, (name,), {"timeout": _check_timeout(timeout),
                                      "wait_time": wait_time}, name=f"restart({name})")


# ------------------------------------------------------------------ configuration


@system_action("reconfigure")
def _reconfigure(ctx: ActionContext, component: str, config: Any = None,
                 config_file: str | None = None, keep_alive: bool = False,
                 timeout: float | None = None) -> bool:
    if config_file is not None:
        from sugarcoat_interfaces.srv import ConfigureFromFile

        req = ConfigureFromFile.Request()
        req.path = str(config_file)
        req.keep_alive = bool(keep_alive)
        res = ctx.call_service(ConfigureFromFile, f"{component}/configure_from_file", req,
                               timeout)
        if not res.success:
            raise ActionError(f"{component} refused {config_file}: {res.error_msg}",
                              path=component)
        return True
    if hasattr(config, "asdict"):
        config = config.asdict()
    result = ctx.execute_method(component, "reconfigure", {"new_config": dict(config)}, timeout)
    return result is not False


@_factory(_reconfigure)
def reconfigure(component: Any, config: Mapping[str, Any] | Any = None,
                config_file: str | None = None, keep_alive: bool = False,
                timeout: float | None = None) -> Action:
    """Reconfigure ``component`` from a config map (its ``reconfigure`` action over
    ExecuteMethod) or from a file (its ``configure_from_file`` service)."""
    name = _check_component(component)
    if (config is None) == (config_file is None):
        raise ActionError("reconfigure needs exactly one of config and config_file",
                          path="reconfigure")
    return Action(_reconfigure, (name,),
                  {"config": config, "config_file": config_file, "keep_alive": keep_alive,
                   "timeout": _check_timeout(timeout)}, name=f"reconfigure({name})")


@system_action("update_parameter")
def _update_parameters(ctx: ActionContext, component: str, params: Mapping[str, Any],
                       timeout: float | None = None) -> bool:
    ctx.set_parameters(component, params, timeout)
    return True


@_factory(_update_parameters)
def update_parameter(component: Any, param_name: str, new_value: Any, keep_alive: bool = True,
                     timeout: float | None = None) -> Action:
    """Set one ROS parameter of ``component`` (through ``<component>/set_parameters``)."""
    name = _check_component(component)
    if not isinstance(param_name, str) or not param_name:
        raise ActionError("a parameter name is needed", path="param_name", got=param_name)
    return Action(_update_parameters, (name, {param_name: new_value}),
                  {"timeout": _check_timeout(timeout)},
                  name=f"update_parameter({name}.{param_name})")


@_factory(_update_parameters)
def set_params(component: Any, params: Mapping[str, Any], keep_alive: bool = True,
               timeout: float | None = None) -> Action:
    """Set several ROS parameters of ``component`` from a ``{name: value}`` map (the
    system file's ``set_params``)."""
    if not isinstance(params, Mapping) or not params:
        raise ActionError("set_params needs a non-empty map of name to value",
                          path="params", got=params)
    return update_parameters(component, list(params), list(params.values()),
                             keep_alive=keep_alive, timeout=timeout)


def update_parameters(component: Any, params_names: Sequence[str], new_values: Sequence[Any],
                      keep_alive: bool = True, timeout: float | None = None) -> Action:
    """Set several ROS parameters of ``component`` in one request."""
    name = _check_component(component)
    if len(params_names) != len(new_values):
        raise ActionError("params_names and new_values differ in length",
                          expected=len(params_names), got=len(new_values))
    return Action(_update_parameters, (name, dict(zip(params_names, new_values, strict=True))),
                  {"timeout": _check_timeout(timeout)}, name=f"update_parameters({name})")


@system_action("call_component_action")
def _call_component_action(ctx: ActionContext, component: str, method: str,
                           kwargs: Mapping[str, Any] | None = None,
                           timeout: float | None = None) -> Any:
    return ctx.execute_method(component, method, kwargs, timeout)


@_factory(_call_component_action)
def call_component_action(component: Any, method: str, kwargs: Mapping[str, Any] | None = None,
                          timeout: float | None = None) -> Action:
    """Call a ``@component_action`` of another process's component over ExecuteMethod."""
    name = _check_component(component)
    return Action(_call_component_action, (name, method),
                  {"kwargs": dict(kwargs or {}), "timeout": _check_timeout(timeout)},
                  name=f"{name}.{method}")


# ------------------------------------------------------------------------------ log


@system_action("log")
def _log(ctx: ActionContext, msg: Any, level: str = "info", logger_name: str | None = None
         ) -> str:
    logger = ctx.logger if logger_name is None else ctx.logger.get_child(logger_name)
    text = truncate_text(str(msg), MAX_LOG_CHARS)  # a live value may be a 20 MB string
    log_at(logger, level, text)
    return text


@_factory(_log)
def log(msg: Any, level: str = "info", logger_name: str | None = None) -> Action:
    """Log ``msg`` (``${...}`` live values interpolated) at ``level``
    (debug | info | warn | error) on the owner's logger or its child ``logger_name``; a
    message longer than ``MAX_LOG_CHARS`` (4096) is cut, with ``…[truncated: N chars]``."""
    if level not in _LEVELS:
        raise ActionError("unknown log level", path="level", expected=sorted(_LEVELS), got=level)
    return Action(_log, (msg,), {"level": level, "logger_name": logger_name}, name="log")


# ------------------------------------------------------------------------ registry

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


def load_entry_point_actions(group: str = "sugarcoat.actions") -> dict[str, Callable[..., Any]]:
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
