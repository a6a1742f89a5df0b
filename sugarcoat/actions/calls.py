"""System actions that call out: services, action goals, another component's actions."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from sugarcoat.core.action import Action, ActionContext, system_action
from sugarcoat.errors import ActionError

from ._common import _check_component, _check_timeout, _factory

__all__ = ["call_component_action", "send_action_goal", "send_srv_request", "trigger_service"]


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
