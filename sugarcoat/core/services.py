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

* ``<node>/configure_from_file`` (ConfigureFromFile): reload the config from a file, with
  :func:`~sugarcoat.config.load_config_file`'s limits (a regular file of at most 16 MiB,
  checked on the non-blocking open file: a FIFO, a device or a directory is refused
  without reading; YAML node/alias limits); it is read and parsed off the executor
  thread, and a read that takes longer than :data:`CONFIG_READ_TIMEOUT_S` is answered as
  failed. One read at a time.
* ``<node>/replace_topic`` (ReplaceTopic): replace an input or output topic.
"""

from __future__ import annotations

import inspect
import json
import threading
from typing import Any

from sugarcoat_interfaces.srv import ConfigureFromFile, ExecuteMethod, ReplaceTopic

from sugarcoat.config import load_config_file
from sugarcoat.errors import ConfigError, SugarcoatError

__all__ = [
    "ComponentServices", "execute_action", "ExecuteReply", "MAX_KWARGS_JSON",
    "CONFIG_READ_TIMEOUT_S", "read_config_bounded",
]

#: seconds a ConfigureFromFile read + parse may take before the peer is answered "failed"
CONFIG_READ_TIMEOUT_S = 3.0


def read_config_bounded(path: str, section: str | None,
                        timeout: float = CONFIG_READ_TIMEOUT_S) -> dict[str, Any]:
    """:func:`~sugarcoat.config.load_config_file` (regular files only, size, YAML node and
    alias limits: :mod:`sugarcoat.config.files`) in a worker thread, waited for at most
    ``timeout`` s, so the caller's thread (a component's executor) never blocks longer.

    Raises:
        ConfigError: not a regular file, too large, unreadable, invalid, or too slow.
    """
    box: dict[str, Any] = {}
    done = threading.Event()

    def work() -> None:
        try:
            box["data"] = load_config_file(path, section=section)
        except BaseException as exc:  # noqa: BLE001 - handed to the caller
            box["error"] = exc
        finally:
            done.set()

    threading.Thread(target=work, name="sugar-config-read", daemon=True).start()
    if not done.wait(timeout):
        raise ConfigError(f"reading the config file took more than {timeout:g} s", path=path)
    if "error" in box:
        exc = box["error"]
        if isinstance(exc, SugarcoatError):
            raise exc
        raise ConfigError(f"cannot load config file: {type(exc).__name__}: {exc}",
                          path=path) from exc
    return box["data"]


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
        self._reading = threading.Lock()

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
        if not self._reading.acquire(blocking=False):
            resp.success, resp.error_msg = False, "busy: another configure_from_file is running"
            return resp
        try:
            data = read_config_bounded(req.path, section=self._c.get_name())
            resp.success = bool(self._c.reconfigure(data, keep_alive=req.keep_alive))
            if not resp.success:
                resp.error_msg = "reconfiguration failed"
        except SugarcoatError as exc:
            resp.success, resp.error_msg = False, str(exc)
        except Exception as exc:  # noqa: BLE001
            resp.success, resp.error_msg = False, f"{type(exc).__name__}: {exc}"
        finally:
            self._reading.release()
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
