"""The live side of a system's components for the dashboard: ROS parameters and log lines.

:class:`LiveParams` keeps the config fields' values as the running nodes have them: one
``get_parameters`` call (asynchronous: nothing waits on it, the reply is stored by the
spinning thread) when a component appears or its process changes, then the node's own
``/parameter_events`` (what rclpy publishes on every accepted change, whoever made it:
``sugar set``, a ``set_param`` action, a fallback, ``ros2 param set``).

:class:`LogTail` keeps the last lines of each component from ``/rosout`` (every node
publishes there, in threads and processes modes; transient local, so the recent lines come
first), filtered by the logger of the component's node (``/front/battery`` logs as
``front.battery``, its child loggers as ``front.battery.x``), at most
:data:`~sugarcoat.limits.MAX_LOG_LINES` per component. New lines wait in a bounded queue
that the hub takes (:meth:`LogTail.take`) and pushes in batches.

Both live on a node spun by someone else (the topic sampler's): their callbacks only copy
and filter. Everything from the domain is input: values and lines are bounded, never
evaluated, and the page shows them as text.
"""

from __future__ import annotations

import json
import threading
import time
from collections import deque
from collections.abc import Callable, Iterable
from typing import Any

from sugarcoat.limits import MAX_LOG_LINES

__all__ = ["LiveParams", "LogTail", "logger_of", "MAX_VALUE_JSON", "MAX_LOG_TEXT",
           "MAX_WATCHED", "LEVELS"]

#: bytes of a parameter value as JSON, beyond which the value is not shown
MAX_VALUE_JSON = 4096
#: characters of a log line's text kept (longer ones are cut, with an ellipsis)
MAX_LOG_TEXT = 2000
#: components watched at most (parameters and logs each)
MAX_WATCHED = 512
#: seconds a get_parameters call may take before it is asked again
FETCH_TIMEOUT = 5.0
#: seconds before asking again a node whose service was not seen yet
RETRY = 0.5
#: rcl_interfaces/msg/Log levels
LEVELS = {10: "debug", 20: "info", 30: "warn", 40: "error", 50: "fatal"}

Key = tuple[str, str]  # (system, component)


def logger_of(fqn: str) -> str:
    """The logger name of the node ``fqn`` (``/front/battery`` → ``front.battery``)."""
    return fqn.strip("/").replace("/", ".")


def _bounded(value: Any) -> tuple[Any, str]:
    """``(value, "")``, or ``(None, why)`` when its JSON is larger than the bound."""
    try:
        size = len(json.dumps(value, default=str))
    except (TypeError, ValueError) as exc:
        return None, f"not shown: {exc}"
    if size > MAX_VALUE_JSON:
        return None, f"not shown: {size} bytes of JSON (at most {MAX_VALUE_JSON})"
    return value, ""


def _values(pairs: Iterable[tuple[str, Any]]) -> dict[str, Any]:
    """``{name: value}`` of ``(name, ParameterValue)`` pairs; a parameter not set (a nested
    config's name, which has no parameter of its own) or of a type rclpy does not know is
    left out (the page shows the file's value)."""
    from rcl_interfaces.msg import ParameterType
    from rclpy.parameter import parameter_value_to_python

    out = {}
    for name, msg in pairs:
        if msg.type == ParameterType.PARAMETER_NOT_SET:
            continue
        try:
            out[name] = parameter_value_to_python(msg)
        except Exception:  # noqa: BLE001 - a peer's message is input
            continue
    return out


class _Watched:
    def __init__(self, fqn: str, names: Iterable[str], pid: int) -> None:
        self.fqn = fqn
        self.names = set(names)
        self.pid = pid
        self.values: dict[str, Any] = {}
        self.errors: dict[str, str] = {}
        self.stamp = 0.0
        self.asked = 0.0  # monotonic time of the pending get_parameters (0: none)
        self.fetched = False

    def view(self) -> dict[str, Any]:
        return {"node": self.fqn, "values": dict(self.values), "errors": dict(self.errors),
                "stamp": self.stamp, "live": self.fetched}


class LiveParams:
    """The live ROS parameters of watched components, by ``(system, component)``.

    Args:
        node: an rclpy node spun by another thread (clients and a subscription are made on it).
        on_change: called ``(system, component, view)`` when values changed (from the
            spinning thread: keep it cheap).
    """

    def __init__(self, node: Any,
                 on_change: Callable[[str, str, dict[str, Any]], Any] | None = None) -> None:
        from rcl_interfaces.msg import ParameterEvent
        from rclpy.qos import qos_profile_parameter_events

        self.node = node
        self.on_change = on_change
        self._lock = threading.Lock()
        self._watched: dict[Key, _Watched] = {}
        self._clients: dict[str, Any] = {}
        self._sub = node.create_subscription(ParameterEvent, "/parameter_events",
                                             self._on_event, qos_profile_parameter_events)

    def watch(self, system: str, component: str, fqn: str, names: Iterable[str],
              pid: int = 0) -> None:
        """Follow ``names`` of ``component`` (node ``fqn``); (re)read them when the component
        is new, moved to another node or process, or the last reading did not answer.
        Never blocks: the reading is asynchronous."""
        key = (system, component)
        with self._lock:
            w = self._watched.get(key)
            if w is None:
                if len(self._watched) >= MAX_WATCHED:
                    return
                w = self._watched[key] = _Watched(fqn, names, pid)
            elif w.fqn != fqn or w.pid != pid:
                w.fqn, w.pid, w.fetched, w.asked = fqn, pid, False, 0.0
            w.names = set(names)
            now = time.monotonic()
            due = not w.fetched and (not w.asked or now - w.asked > FETCH_TIMEOUT)
            if due:
                w.asked = now
        if due:
            self._fetch(key, w)

    def _fetch(self, key: Key, w: _Watched) -> None:
        from rcl_interfaces.srv import GetParameters

        names = sorted(w.names)
        fqn = w.fqn
        cli = self._clients.get(fqn)
        if cli is None:
            cli = self._clients[fqn] = self.node.create_client(
                GetParameters, f"{fqn.rstrip('/')}/get_parameters")
        if not names or not cli.service_is_ready():
            with self._lock:  # asked again in RETRY s
                w.asked = time.monotonic() - FETCH_TIMEOUT + RETRY
            return
        fut = cli.call_async(GetParameters.Request(names=names))
        fut.add_done_callback(lambda f: self._on_reply(key, fqn, names, f))

    def _on_reply(self, key: Key, fqn: str, names: list[str], fut: Any) -> None:
        try:
            res = None if fut.cancelled() else fut.result()
        except Exception:  # noqa: BLE001 - the node went away mid-call: asked again later
            res = None
        if res is None:
            return
        self._store(key, fqn, _values(zip(names, res.values, strict=False)), fetched=True)

    def _on_event(self, msg: Any) -> None:
        with self._lock:
            keys = [k for k, w in self._watched.items() if w.fqn == msg.node]
        if not keys:
            return
        got = _values((p.name, p.value) for p in
                      list(msg.new_parameters) + list(msg.changed_parameters))
        for key in keys:
            self._store(key, msg.node, got, fetched=False)

    def _store(self, key: Key, fqn: str, got: dict[str, Any], fetched: bool) -> None:
        with self._lock:
            w = self._watched.get(key)
            if w is None or w.fqn != fqn:
                return
            changed = fetched and not w.fetched
            w.fetched = w.fetched or fetched
            w.asked = 0.0 if fetched else w.asked
            for name, value in got.items():
                if name not in w.names:
                    continue
                value, why = _bounded(value)
                if w.values.get(name) != value or w.errors.get(name, "") != why or \
                        name not in w.values:
                    changed = True
                    w.values[name] = value
                    if why:
                        w.errors[name] = why
                    else:
                        w.errors.pop(name, None)
            if not changed:
                return
            w.stamp = time.time()
            view = w.view()
        if self.on_change is not None:
            self.on_change(key[0], key[1], view)

    def views(self, system: str) -> dict[str, dict[str, Any]]:
        """``{component: {node, values, errors, stamp, live}}`` of ``system``."""
        with self._lock:
            return {c: w.view() for (s, c), w in sorted(self._watched.items()) if s == system}

    def close(self) -> None:
        """Destroy the subscription and the clients (before the node goes)."""
        for obj, destroy in ([(self._sub, self.node.destroy_subscription)]
                             + [(c, self.node.destroy_client) for c in self._clients.values()]):
            try:
                destroy(obj)
            except Exception:  # noqa: BLE001 - the node is going away
                continue
        self._clients.clear()


class LogTail:
    """The last lines of watched components from ``/rosout``.

    Args:
        node: an rclpy node spun by another thread.
        lines: lines kept per component (at most :data:`~sugarcoat.limits.MAX_LOG_LINES`).
    """

    def __init__(self, node: Any, lines: int = 100) -> None:
        from rcl_interfaces.msg import Log
        from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

        if isinstance(lines, bool) or not isinstance(lines, int) or \
                not 1 <= lines <= MAX_LOG_LINES:
            from sugarcoat.limits import LimitError

            raise LimitError("log lines kept per component out of bounds",
                             expected=f"1..{MAX_LOG_LINES}", got=lines)
        self.node = node
        self.lines = lines
        self._lock = threading.Lock()
        self._loggers: dict[str, list[Key]] = {}
        self._of: dict[Key, str] = {}
        self._kept: dict[Key, deque[dict[str, Any]]] = {}
        self._new: deque[tuple[Key, dict[str, Any]]] = deque(maxlen=4 * MAX_LOG_LINES)
        qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self._sub = node.create_subscription(Log, "/rosout", self._on_log, qos)

    def watch(self, system: str, component: str, fqn: str) -> None:
        """Keep the lines of ``component``, whose node is ``fqn``."""
        key, logger = (system, component), logger_of(fqn)
        with self._lock:
            old = self._of.get(key)
            if old == logger:
                return
            if old is None and len(self._of) >= MAX_WATCHED:
                return
            if old is not None:
                self._loggers[old].remove(key)
            self._of[key] = logger
            self._loggers.setdefault(logger, []).append(key)
            self._kept.setdefault(key, deque(maxlen=self.lines))

    def _keys(self, name: str) -> list[Key]:
        keys = self._loggers.get(name)
        while keys is None and "." in name:  # a child logger: front.battery.planner
            name = name.rpartition(".")[0]
            keys = self._loggers.get(name)
        return keys or []

    def _on_log(self, m: Any) -> None:
        with self._lock:
            keys = self._keys(m.name)
        if not keys:
            return
        text = m.msg if len(m.msg) <= MAX_LOG_TEXT else m.msg[:MAX_LOG_TEXT] + "…"
        level = int(m.level)
        line = {"time": m.stamp.sec + m.stamp.nanosec * 1e-9, "level": level,
                "level_name": LEVELS.get(level, str(level)), "logger": m.name[:256],
                "msg": text}
        with self._lock:
            for key in keys:
                self._kept[key].append(line)
                self._new.append((key, line))

    def lines_of(self, system: str, component: str | None = None,
                 last: int = 0) -> list[dict[str, Any]]:
        """The kept lines of ``system`` (or only ``component``), oldest first, each with
        its ``component``; the ``last`` ones when > 0."""
        with self._lock:
            out = [{**line, "component": c} for (s, c), kept in self._kept.items()
                   if s == system and (component is None or c == component) for line in kept]
        out.sort(key=lambda d: d["time"])
        return out[-last:] if last > 0 else out

    def take(self) -> dict[str, list[dict[str, Any]]]:
        """The lines that arrived since the last call: ``{system: [line, ...]}``."""
        with self._lock:
            new, self._new = list(self._new), deque(maxlen=self._new.maxlen)
        out: dict[str, list[dict[str, Any]]] = {}
        for (system, component), line in new:
            out.setdefault(system, []).append({**line, "component": component})
        return out

    def close(self) -> None:
        """Destroy the subscription (before the node goes)."""
        try:
            self.node.destroy_subscription(self._sub)
        except Exception:  # noqa: BLE001 - the node is going away
            pass
