"""The runtime services of a component.

* ``<node>/execute_method`` (ExecuteMethod): call a registered ``@component_action`` or
  ``@component_fallback`` by name — nothing else is reachable. ``kwargs_json`` must be a JSON
  object; it is bound to the method's signature *before* the call. Replies:

  ================================  ==========  =================  =========================
  case                              success     response_json      error_msg starts with
  ================================  ==========  =================  =========================
  returned True                     True        ``true``
  returned None                     True        ``""``
  returned another JSON value       True        that value, JSON
  returned False                    False       ``false``          ``action returned False``
  result not JSON-serialisable      False       ``""``             ``result not serialisable``
  unknown name (or not an           False       ``""``             ``unknown action``
  identifier: NUL, spaces...)
  kwargs_json not a JSON object     False       ``""``             ``invalid kwargs``
  (or longer than 1 MB)
  kwargs do not fit the signature   False       ``""``             ``bad arguments``
  the method raised                 False       ``""``             ``action raised``
  ================================  ==========  =================  =========================

* ``<node>/configure_from_file`` (ConfigureFromFile): reload the config from a file.
* ``<node>/replace_topic`` (ReplaceTopic): replace an input or output topic.
"""

from __future__ import annotations

import inspect
import json
from typing import Any

from sugarcoat_interfaces.srv import ConfigureFromFile, ExecuteMethod, ReplaceTopic

from sugarcoat.errors import SugarcoatError

__all__ = ["ComponentServices", "execute_action", "ExecuteReply", "MAX_KWARGS_JSON"]


class ExecuteReply:
    """The outcome of an ExecuteMethod call (``success``, ``response_json``, ``error_msg``)."""

    __slots__ = ("success", "response_json", "error_msg")

    def __init__(self, success: bool, response_json: str = "", error_msg: str = "") -> None:
        self.success = success
        self.response_json = response_json
        self.error_msg = error_msg

    def __repr__(self) -> str:
        return f"ExecuteReply({self.success}, {self.response_json!r}, {self.error_msg!r})"


#: the longest ``kwargs_json`` an ExecuteMethod request may carry (bytes of text)
MAX_KWARGS_JSON = 1 << 20


def execute_action(component: Any, name: str, kwargs_json: str) -> ExecuteReply:
    """Run the registered action ``name`` of ``component`` with JSON kwargs (see module doc)."""
    if not isinstance(name, str) or not name.isidentifier() or not name.isascii():
        # a NUL (``halt\x00x``), spaces, dots...: never looked up, never cut to a prefix
        return ExecuteReply(
            False, error_msg=f"unknown action: {name[:80]!r} is not an action name "
            "(ASCII letters, digits and _)",
        )
    actions = component.get_actions()
    spec = actions.get(name)
    if spec is None:
        available = ", ".join(sorted(actions)) or "(none)"
        return ExecuteReply(
            False,
            error_msg=f"unknown action: component {component.get_name()!r} does not have an "
            f"action named {name!r}; available: {available}",
        )
    if len(kwargs_json) > MAX_KWARGS_JSON:
        return ExecuteReply(
            False, error_msg=f"invalid kwargs: {len(kwargs_json)} characters, at most "
            f"{MAX_KWARGS_JSON}",
        )
    try:
        kwargs = json.loads(kwargs_json) if kwargs_json.strip() else {}
    except json.JSONDecodeError as exc:
        return ExecuteReply(False, error_msg=f"invalid kwargs: not JSON ({exc})")
    if not isinstance(kwargs, dict):
        return ExecuteReply(
            False, error_msg=f"invalid kwargs: expected a JSON object, got {type(kwargs).__name__}"
        )
    method = getattr(component, spec.name)
    try:
        inspect.signature(method).bind(**kwargs)
    except TypeError as exc:
        params = ", ".join(str(p) for p in spec.parameters()) or "no arguments"
        return ExecuteReply(False, error_msg=f"bad arguments for {name}({params}): {exc}")
    try:
        result = method(**kwargs)
    except Exception as exc:  # noqa: BLE001 - reported to the caller
        return ExecuteReply(False, error_msg=f"action raised {type(exc).__name__}: {exc}")
    if result is True:
        return ExecuteReply(True, "true")
    if result is False:
        return ExecuteReply(False, "false", error_msg=f"action returned False: {name}")
    if result is None:
        return ExecuteReply(True, "")
    try:
        return ExecuteReply(True, json.dumps(result))
    except (TypeError, ValueError) as exc:
        return ExecuteReply(
            False,
            error_msg=f"result not serialisable: {name} returned {type(result).__name__} ({exc})",
        )


class ComponentServices:
    """Creates and destroys the three runtime services of a component.

    Args:
        component: the BaseComponent.
        callback_group: for the services.
    """

    def __init__(self, component: Any, callback_group: Any = None) -> None:
        self._c = component
        self._group = callback_group
        self._services: list[Any] = []

    def create(self) -> None:
        """Create the services (idempotent)."""
        if self._services:
            return
        c, name = self._c, self._c.get_name()
        for srv_type, suffix, cb in (
            (ExecuteMethod, "execute_method", self._on_execute),
            (ConfigureFromFile, "configure_from_file", self._on_configure_from_file),
            (ReplaceTopic, "replace_topic", self._on_replace_topic),
        ):
            self._services.append(
                c.create_service(srv_type, f"{name}/{suffix}", cb, callback_group=self._group)
            )

    def destroy(self) -> None:
        """Destroy the services."""
        for srv in self._services:
            self._c.destroy_service(srv)
        self._services.clear()

    def _on_execute(self, req: Any, resp: Any) -> Any:
        try:
            reply = execute_action(self._c, req.name, req.kwargs_json)
        except Exception as exc:  # noqa: BLE001 - a service must always answer
            reply = ExecuteReply(False, error_msg=f"internal error: {exc}")
        resp.success, resp.response_json, resp.error_msg = (
            reply.success, reply.response_json, reply.error_msg
        )
        return resp

    def _on_configure_from_file(self, req: Any, resp: Any) -> Any:
        try:
            resp.success = bool(self._c.reconfigure_from_file(req.path, keep_alive=req.keep_alive))
            if not resp.success:
                resp.error_msg = "reconfiguration failed"
        except SugarcoatError as exc:
            resp.success, resp.error_msg = False, str(exc)
        except Exception as exc:  # noqa: BLE001
            resp.success, resp.error_msg = False, f"{type(exc).__name__}: {exc}"
        return resp

    def _on_replace_topic(self, req: Any, resp: Any) -> Any:
        try:
            resp.success = bool(
                self._c.replace_topic(
                    req.direction, req.old_name, req.new_name,
                    msg_type=req.new_msg_type or None, keep_alive=req.keep_alive,
                )
            )
        except SugarcoatError as exc:
            resp.success, resp.error_msg = False, str(exc)
        except Exception as exc:  # noqa: BLE001
            resp.success, resp.error_msg = False, f"{type(exc).__name__}: {exc}"
        return resp
