"""Recording doubles of the ROS boundary for offline runs.

What ``sugar run`` sends out of the process is recorded here instead: component actions
(in-process hosted methods and ExecuteMethod calls), lifecycle requests, service and goal
calls, parameter updates, log lines, and messages published by ``publish_message``. A
published message is also delivered back to the system's watchers, so chained events work.
Nothing here talks to ROS; message classes are used to build real messages.
"""

from __future__ import annotations

import types
from collections.abc import Callable, Mapping
from typing import Any

import attrs

from sugarcoat.core.action_context import ActionContext, import_interface
from sugarcoat.scenario.virtual import VirtualClock

__all__ = ["Call", "ComponentDouble", "LogLine", "NodeDouble", "Published", "Recording",
           "RecordingContext"]


@attrs.define(frozen=True)
class Call:
    """An action that crossed the ROS boundary: ``name`` is ``component.method`` (also
    ``component.start``/``restart``...) or a service / action server name."""

    time: float
    name: str
    args: Any
    owner: str


@attrs.define(frozen=True)
class Published:
    """A message a ``publish_message`` action published (as a plain dict)."""

    time: float
    topic: str
    msg: Any


@attrs.define(frozen=True)
class LogLine:
    """A line a log action (or a fallback) wrote."""

    time: float
    level: str
    text: str
    owner: str


def _plain(msg: Any) -> Any:
    from sugarcoat.io.msg_dict import msg_to_dict

    return msg_to_dict(msg) if hasattr(msg, "get_fields_and_field_types") else msg


class Recording:
    """Everything an offline run recorded, in time order."""

    def __init__(self, clock: VirtualClock) -> None:
        self.clock = clock
        self.calls: list[Call] = []
        self.published: list[Published] = []
        self.logs: list[LogLine] = []
        self.deliver: Callable[[str, Any], None] = lambda _topic, _msg: None
        self.results: dict[str, Any] = {}
        self._used: dict[str, int] = {}

    def result(self, name: str) -> Any:
        """What the recorded action ``name`` returns (the scenario's ``results``, else True)."""
        value = self.results.get(name, True)
        if not isinstance(value, list):
            return value
        i = self._used.get(name, 0)
        self._used[name] = i + 1
        return value[min(i, len(value) - 1)]

    def call(self, name: str, args: Any, owner: str) -> None:
        self.calls.append(Call(self.clock.now(), name, args, owner))

    def log(self, level: str, text: str, owner: str) -> None:
        self.logs.append(LogLine(self.clock.now(), level, str(text), owner))

    def publish(self, topic: str, msg: Any) -> None:
        self.published.append(Published(self.clock.now(), topic, _plain(msg)))
        self.clock.at(self.clock.now(), lambda: self.deliver(topic, msg))


class _Logger:
    """An rclpy-style logger that records what it is told."""

    def __init__(self, rec: Recording, owner: str) -> None:
        self._rec = rec
        self._owner = owner

    def get_child(self, name: str) -> _Logger:
        return _Logger(self._rec, f"{self._owner}.{name}")

    def _say(self, level: str, text: Any) -> bool:
        self._rec.log(level, str(text), self._owner)
        return True

    def debug(self, text: Any, **_: Any) -> bool:
        return self._say("debug", text)

    def info(self, text: Any, **_: Any) -> bool:
        return self._say("info", text)

    def warning(self, text: Any, **_: Any) -> bool:
        return self._say("warn", text)

    warn = warning

    def error(self, text: Any, **_: Any) -> bool:
        return self._say("error", text)

    def fatal(self, text: Any, **_: Any) -> bool:
        return self._say("fatal", text)


class NodeDouble:
    """The node an offline EventWatcher or ActionContext runs on (name and logger only)."""

    def __init__(self, name: str, rec: Recording) -> None:
        self._name = name
        self._logger = _Logger(rec, name)

    def get_name(self) -> str:
        return self._name

    def get_logger(self) -> _Logger:
        return self._logger

    def destroy_subscription(self, _sub: Any) -> None:
        return None


class _PublisherDouble:
    def __init__(self, topic: Any, rec: Recording) -> None:
        self._topic = topic
        self._rec = rec

    def publish(self, msg: Any) -> None:
        self._rec.publish(self._topic.name, msg)

    def get_subscription_count(self) -> int:
        return 1


class RecordingContext(ActionContext):
    """The :class:`ActionContext` of offline runs: the system actions of
    :mod:`sugarcoat.actions` run unchanged; what they would send to ROS is recorded.

    Args:
        node: a :class:`NodeDouble`.
        rec: where calls, messages and logs go.
        clock: the virtual clock (``now``, timers).
        launcher: True for the Monitor's context (``start``/``stop``/``restart`` go to the
            Launcher, as in ``sugar run``); False for a component's (lifecycle services).
    """

    def __init__(self, node: NodeDouble, rec: Recording, clock: VirtualClock,
                 launcher: bool = True) -> None:
        super().__init__(node, internal_events=None)
        self._rec = rec
        self._clock = clock
        self._launcher = launcher
        self._owner = node.get_name()

    def now(self) -> float:
        return self._clock.now()

    def _publisher_entry(self, topic: Any) -> Any:
        import threading

        from sugarcoat.io.publisher import Publisher

        with self._lock:
            entry = self._publishers.get(topic.name)
            if entry is None:
                wrapper = Publisher(topic, node_name=self._owner)
                wrapper.set_publisher(_PublisherDouble(topic, self._rec))
                done = threading.Event()
                done.set()
                entry = (wrapper, done)
                self._publishers[topic.name] = entry
        return entry

    def wait_matched(self, topic: Any, timeout: float) -> bool:
        return True

    def create_timer(self, period: float, callback: Callable[[], Any]) -> Any:
        return self._clock.timer(period, callback)

    def cancel_timer(self, timer: Any) -> None:
        timer.cancel()

    def client(self, srv_type: Any, name: str) -> Any:
        return None

    def call_service(self, srv_type: Any, name: str, request: Any,
                     timeout: float | None = None) -> Any:
        srv = import_interface(srv_type, "srv")
        self._rec.call(name, _plain(request), self._owner)
        return _success(srv.Response())

    def send_goal(self, action_type: Any, server_name: str, goal: Any,
                  timeout: float | None = None, wait_result: bool = False) -> Any:
        act = import_interface(action_type, "action")
        self._rec.call(server_name, _plain(goal), self._owner)
        if wait_result:
            return _success(act.Result())
        return types.SimpleNamespace(accepted=True)

    def change_state(self, component: str, transition: int | str,
                     timeout: float | None = None) -> bool:
        self._rec.call(f"{component}.{transition}", {}, self._owner)
        return True

    def get_state(self, component: str, timeout: float | None = None) -> str:
        return "active"

    def execute_method(self, component: str, name: str,
                       kwargs: Mapping[str, Any] | None = None,
                       timeout: float | None = None) -> Any:
        self._rec.call(f"{component}.{name}", dict(kwargs or {}), self._owner)
        return self._rec.result(f"{component}.{name}")

    def set_parameters(self, component: str, params: Mapping[str, Any],
                       timeout: float | None = None) -> None:
        name = "set_param" if len(params) == 1 else "set_params"
        self._rec.call(f"{component}.{name}", dict(params), self._owner)

    def emit(self, kind: str, component: str = "", payload: Mapping[str, Any] | None = None
             ) -> bool:
        if not self._launcher:
            return False
        self._rec.call(f"{component}.{kind}" if component else kind, dict(payload or {}),
                       self._owner)
        return True

    def close(self) -> None:
        return None


def _success(msg: Any) -> Any:
    if hasattr(msg, "success"):
        try:
            msg.success = True
        except Exception:  # noqa: S110 - a success field of another type
            pass
    return msg


class ComponentDouble(NodeDouble):
    """A component that is not started: its registered actions are recorded and return
    the scenario's ``results`` (default True).

    Hosted events and fallbacks bind to it as they bind to the real component
    (``get_actions()`` and ``getattr(component, name)``).

    Args:
        name: the component's name.
        cls: the component class (for its registered actions).
        rec: where calls go.
    """

    def __init__(self, name: str, cls: type, rec: Recording) -> None:
        super().__init__(name, rec)
        self._cls = cls
        self._rec = rec
        self.hosted: list[tuple[Any, Any]] = []

    def get_actions(self) -> dict[str, Any]:
        return self._cls.get_actions() if hasattr(self._cls, "get_actions") else {}

    def add_event_actions(self, event: Any, actions: Any) -> None:
        self.hosted.append((event, actions))

    def __getattr__(self, item: str) -> Any:
        if item.startswith("_") or item not in self.get_actions():
            raise AttributeError(item)
        rec, owner = self._rec, self._name

        def recorded(_self: Any, *args: Any, **kwargs: Any) -> Any:
            rec.call(f"{owner}.{item}", dict(kwargs) if kwargs or not args else list(args),
                     owner)
            return rec.result(f"{owner}.{item}")

        recorded.__name__ = item
        return types.MethodType(recorded, self)
