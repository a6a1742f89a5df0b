"""System actions that change a component's configuration or ROS parameters."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from sugarcoat.core.action import Action, ActionContext, system_action
from sugarcoat.errors import ActionError

from ._common import _check_component, _check_timeout, _factory

__all__ = ["reconfigure", "set_params", "update_parameter", "update_parameters"]


@system_action("reconfigure")
def _reconfigure(ctx: ActionContext, component: str, config: Any = None,
                 config_file: str | None = None, keep_alive: bool = False,
                 timeout: float | None = None) -> bool:
    if config_file is not None:
        from sugarcoat_interfaces.srv import ConfigureFromFile

        req = ConfigureFromFile.Request()
        req.path = str(config_file)
        req.keep_alive = bool(keep_alive)
        res = ctx.call_service(ConfigureFromFile,
                               ctx.service_name(component, "configure_from_file"), req, timeout)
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
