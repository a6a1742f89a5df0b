"""The command verbs of the control plane, run against one Launcher.

Every verb takes ``target`` and ``args_json`` (already bounded by the server) and answers a
:class:`CommandResult`; nothing raises out of :meth:`Commands.run`.

======== ======================== =========================================================
verb     target                   what it does
======== ======================== =========================================================
start    COMPONENT                configure + activate (a component that gave up respawns)
stop     COMPONENT                deactivate
restart  COMPONENT                deactivate + activate (processes: a dead process respawns);
                                  ``args_json`` may be ``{"wait_time": SECONDS}`` (bounded
                                  by ``limits.MAX_WAIT_S``): the wait between the two
call     COMPONENT.ACTION         run the ``@component_action`` over ExecuteMethod with the
                                  keyword arguments of ``args_json`` (a JSON object); the
                                  result is the action's result, as JSON
set      COMPONENT.FIELD          set the config field's ROS parameter to ``args_json`` (a
                                  JSON value); the component validates it
trigger  EVENT                    run the event's actions now (Monitor events; events
                                  hosted by components, in their process in processes mode)
shutdown (empty)                  stop the whole system (answers first)
======== ======================== =========================================================

COMPONENT is a component's key (``front_battery``) or its node's fully qualified name
(``/front/battery``; then ``/front/battery.recharge`` for an action).
"""

from __future__ import annotations

import json
import threading
from dataclasses import dataclass
from typing import Any

from sugarcoat.control.names import MAX_PAYLOAD, did_you_mean
from sugarcoat.limits import MAX_WAIT_S, LimitError, check_seconds

__all__ = ["Commands", "CommandResult", "LIFECYCLE_TIMEOUT"]

#: seconds a start/stop/restart may take at most (beyond: refused as timed out)
LIFECYCLE_TIMEOUT = 30.0
#: seconds a call or a set may take at most
CALL_TIMEOUT = 10.0


def _hosted(component: Any) -> list[tuple[Any, Any]]:
    """The events a live BaseComponent hosts ([] for a description or another node)."""
    from sugarcoat.core.component import BaseComponent

    return component.hosted_events if isinstance(component, BaseComponent) else []


@dataclass(frozen=True)
class CommandResult:
    """The answer of one command: ``ok``, the result as JSON, or why it failed."""

    ok: bool
    result_json: str = ""
    error: str = ""


def _fail(text: str) -> CommandResult:
    return CommandResult(False, error=text)


def _wait_time(verb: str, args_json: str) -> float | CommandResult:
    """The ``wait_time`` of a restart's arguments (0 when none), or the refusal."""
    if not args_json.strip():
        return 0.0
    try:
        args = json.loads(args_json)
    except ValueError as exc:
        return _fail(f"{verb} arguments are not JSON: {exc}")
    if not isinstance(args, dict) or (args and (verb != "restart" or set(args) != {"wait_time"})):
        return _fail(f"{verb} takes no arguments" if verb != "restart"
                     else 'restart takes only {"wait_time": SECONDS}')
    if not args:
        return 0.0
    try:
        return check_seconds(args["wait_time"], what="restart wait_time", maximum=MAX_WAIT_S,
                             path="wait_time")
    except LimitError as exc:
        return _fail(str(exc))


class Commands:
    """Runs control verbs on ``launcher``.

    Args:
        launcher: the Launcher (``status()``, ``monitor``, ``backend``, ``events_actions``,
            ``request_shutdown()``, ``activation_timeout``).
    """

    def __init__(self, launcher: Any) -> None:
        self.launcher = launcher
        self._closed = threading.Event()

    def close(self) -> None:
        """Refuse further commands."""
        self._closed.set()

    # --- views ------------------------------------------------------------------------
    def component_names(self) -> list[str]:
        """The components of the launcher."""
        return list(self.launcher.status())

    def hosted_events(self) -> dict[str, str]:
        """``{event: component}`` of the events hosted by components."""
        out: dict[str, str] = {}
        backend = self.launcher.backend
        nodes = getattr(backend, "nodes", None)
        for comp in self.launcher.components:
            specs = getattr(comp, "events", None)
            if isinstance(specs, list):  # a ComponentSpec
                for item in specs:
                    name = (item.get("event") or {}).get("name") if isinstance(item, dict) \
                        else None
                    if name:
                        out[str(name)] = comp.name
            for event, _acts in _hosted(comp):
                out[str(event.name)] = comp.get_name()
        for name, node in (nodes or {}).items():
            for event, _acts in _hosted(node):
                out.setdefault(str(event.name), name)
        return out

    def event_names(self) -> list[str]:
        """Every event of the launcher (run by the Monitor or hosted by components)."""
        names = [str(e.name) for e in self.launcher.events_actions]
        names.extend(n for n in self.hosted_events() if n not in names)
        return names

    def rows(self) -> dict[str, Any]:
        """``{component: row}``: the launcher's status with the Monitor's health message
        and heartbeat age (threads mode has no heartbeat of its own)."""
        status = self.launcher.status()
        monitor = self.launcher.monitor
        known = getattr(monitor, "component_status", {}) if monitor is not None else {}
        addresses = self.addresses()
        rows: dict[str, Any] = {}
        for name, info in status.items():
            seen = known.get(name)
            age = info.heartbeat_age
            if age is None and seen is not None and seen.last_heartbeat is not None:
                age = round(seen.age() or 0.0, 3)
            phase = info.phase
            if info.mode == "threads" and phase == "running" and info.lifecycle_state in (
                    "inactive", "unconfigured", "finalized", "down"):
                phase = "stopped"
            rows[name] = _Row(info, getattr(seen, "message", "") or "", age, phase,
                              addresses.get(name, ""))
        return rows

    # --- dispatch -----------------------------------------------------------------------
    def run(self, verb: str, target: str, args_json: str) -> CommandResult:
        """Run ``verb`` on ``target`` (see the module table)."""
        if self._closed.is_set():
            return _fail("the system is shutting down")
        if verb == "shutdown":
            self.launcher.request_shutdown()
            return CommandResult(True, "true")
        if verb in ("start", "stop", "restart"):
            return self._lifecycle(verb, target, args_json)
        if verb == "call":
            return self._call(target, args_json)
        if verb == "set":
            return self._set(target, args_json)
        if verb == "trigger":
            return self._trigger(target)
        return _fail(f"unknown verb {verb!r}")

    def addresses(self) -> dict[str, str]:
        """``{component: fully qualified node name}`` (as far as the launcher knows)."""
        return dict(getattr(self.launcher, "addresses", None) or {})

    def _component(self, name: str) -> str | None:
        """The component named ``name``: its key, or its node's fully qualified name."""
        names = self.component_names()
        if name in names:
            return name
        if name.startswith("/"):
            return next((k for k, fqn in self.addresses().items()
                         if fqn == name and k in names), None)
        return None

    def _unknown_component(self, name: str) -> CommandResult:
        return _fail(f"no component {name!r} in system {self.launcher.name!r}"
                     + did_you_mean(name, self.component_names()))

    def _lifecycle(self, verb: str, target: str, args_json: str = "") -> CommandResult:
        key = self._component(target)
        if key is None:
            return self._unknown_component(target)
        target = key
        wait = _wait_time(verb, args_json)
        if isinstance(wait, CommandResult):
            return wait
        backend = self.launcher.backend
        if backend is None:
            return _fail("the system is not running")
        timeout = min(LIFECYCLE_TIMEOUT, 2 * float(self.launcher.activation_timeout) + 1.0)
        if wait:
            fut = backend.request(target, verb, wait_time=wait)
            timeout += wait
        else:
            fut = backend.request(target, verb)
        try:
            ok = bool(fut.result(timeout=timeout))
        except TimeoutError:
            return _fail(f"{verb} of {target} did not finish within {timeout:g} s")
        except Exception as exc:  # noqa: BLE001 - reported to the caller
            return _fail(f"{verb} of {target} failed: {type(exc).__name__}: {exc}")
        state = self.launcher.status().get(target)
        label = state.lifecycle_state if state is not None else "unknown"
        if not ok:
            return _fail(f"{verb} of {target} was refused (it is {label})")
        return CommandResult(True, json.dumps({"component": target, "state": label}))

    def _split(self, target: str, what: str) -> tuple[str, str] | CommandResult:
        # /front/battery.recharge: a node's fully qualified name, then the action
        comp, dot, rest = target.rpartition(".") if target.startswith("/") else \
            target.partition(".")
        if not dot or not comp or not rest:
            return _fail(f"expected COMPONENT.{what}, got {target!r}")
        key = self._component(comp)
        if key is None:
            return self._unknown_component(comp)
        return key, rest

    def _context(self) -> Any:
        monitor = self.launcher.monitor
        return getattr(monitor, "action_context", None)

    def _call(self, target: str, args_json: str) -> CommandResult:
        split = self._split(target, "ACTION")
        if isinstance(split, CommandResult):
            return split
        comp, action = split
        try:
            kwargs = json.loads(args_json) if args_json.strip() else {}
        except ValueError as exc:
            return _fail(f"--args is not JSON: {exc}")
        if not isinstance(kwargs, dict):
            return _fail(f"--args must be a JSON object, got {type(kwargs).__name__}")
        ctx = self._context()
        if ctx is None:
            return _fail("no Monitor in this launcher: component actions cannot be called")
        from sugarcoat.errors import SugarcoatError

        try:
            result = ctx.execute_method(comp, action, kwargs, CALL_TIMEOUT)
        except SugarcoatError as exc:
            text = exc.message
            marker = "available: "
            if "unknown action" in text and marker in text:
                known = [a.strip() for a in text.split(marker, 1)[1].split(",")]
                text += did_you_mean(action, [k for k in known if k and k != "(none)"])
            return _fail(text)
        out = json.dumps(result, default=str)
        if len(out) > MAX_PAYLOAD:
            return _fail(f"the result of {target} is larger than {MAX_PAYLOAD} bytes")
        return CommandResult(True, out)

    def _set(self, target: str, args_json: str) -> CommandResult:
        split = self._split(target, "FIELD")
        if isinstance(split, CommandResult):
            return split
        comp, field = split
        try:
            value = json.loads(args_json)
        except ValueError as exc:
            return _fail(f"the value is not JSON: {exc}")
        if isinstance(value, dict) or value is None:
            return _fail("a config field takes a number, a string, a bool or a list")
        ctx = self._context()
        if ctx is None:
            return _fail("no Monitor in this launcher: parameters cannot be set")
        from sugarcoat.errors import SugarcoatError

        try:
            names = self._parameter_names(ctx, comp)
        except SugarcoatError as exc:
            return _fail(f"cannot list the parameters of {comp}: {exc.message}")
        if field not in names:
            return _fail(f"component {comp!r} has no config field {field!r}"
                         + did_you_mean(field, [n for n in names if not n.startswith("qos")]))
        try:
            ctx.set_parameters(comp, {field: value}, CALL_TIMEOUT)
        except (SugarcoatError, TypeError, ValueError) as exc:
            return _fail(getattr(exc, "message", str(exc)))
        return CommandResult(True, json.dumps({"component": comp, "field": field,
                                               "value": value}))

    @staticmethod
    def _parameter_names(ctx: Any, comp: str) -> list[str]:
        from rcl_interfaces.srv import ListParameters

        req = ListParameters.Request()
        res = ctx.call_service(ListParameters, ctx.service_name(comp, "list_parameters"), req,
                               CALL_TIMEOUT)
        return list(res.result.names)

    def _trigger(self, target: str) -> CommandResult:
        monitor = self.launcher.monitor
        watcher = getattr(monitor, "watcher", None)
        if watcher is not None and watcher.fire(target):
            return CommandResult(True, json.dumps({"event": target, "run_by": "monitor"}))
        hosted = self.hosted_events()
        owner = hosted.get(target)
        if owner is None:
            return _fail(f"no event {target!r} in system {self.launcher.name!r}"
                         + did_you_mean(target, self.event_names()))
        nodes = getattr(self.launcher.backend, "nodes", None)
        if nodes is None:  # processes mode: the event runs in the component's process
            return self._trigger_remote(owner, target)
        own = getattr(nodes.get(owner), "_event_watcher", None)
        if own is None or not own.fire(target):
            return _fail(f"event {target!r} is not running in {owner!r} (is the component "
                         "active?)")
        return CommandResult(True, json.dumps({"event": target, "run_by": owner}))

    def _trigger_remote(self, owner: str, target: str) -> CommandResult:
        from sugarcoat_interfaces.srv import ControlCommand

        from sugarcoat.control.names import HOSTED_TRIGGER
        from sugarcoat.errors import SugarcoatError

        ctx = self._context()
        if ctx is None:
            return _fail("no Monitor in this launcher: hosted events cannot be triggered")
        req = ControlCommand.Request()
        req.target = target
        try:
            res = ctx.call_service(ControlCommand, ctx.service_name(owner, HOSTED_TRIGGER),
                                   req, CALL_TIMEOUT)
        except SugarcoatError as exc:
            return _fail(f"event {target!r} of {owner!r}: {exc.message}")
        if not res.success:
            return _fail(res.error_msg or f"event {target!r} of {owner!r} was not fired")
        return CommandResult(True, res.result_json)


class _Row:
    """A ComponentInfo with the health message, heartbeat age and phase filled in."""

    __slots__ = ("lifecycle_state", "health", "health_message", "restarts", "pid", "phase",
                 "heartbeat_age", "errors", "node")

    def __init__(self, info: Any, message: str, age: float | None, phase: str,
                 node: str = "") -> None:
        self.node = node
        self.lifecycle_state = info.lifecycle_state
        self.health = info.health
        self.health_message = message
        self.restarts = info.restarts
        self.pid = info.pid
        self.phase = phase
        self.heartbeat_age = age
        self.errors = info.errors
