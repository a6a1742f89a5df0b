"""The context system actions run with: a node and the ROS helpers built on it.

:class:`ActionContext` is what the Monitor (or a component's EventWatcher) binds system
actions to (:meth:`sugarcoat.core.action.Action.bind`). It owns the publishers, timers and
service/action clients the actions use, and talks to the Launcher through the internal
event queue. Every ROS call has a timeout and raises
:class:`~sugarcoat.errors.ActionError`.

rclpy is imported only when a helper talks to ROS, so importing this module (through
:mod:`sugarcoat.core.action` or :mod:`sugarcoat.actions`) does not start ROS.
"""

from __future__ import annotations

import contextvars
import importlib
import json
import re
import threading
import time
from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING, Any

from sugarcoat.errors import ActionError
from sugarcoat.protocol.events import InternalEvent
from sugarcoat.protocol.lifecycle import TRANSITION_IDS

if TYPE_CHECKING:
    from sugarcoat.io.publisher import Publisher

__all__ = ["CURRENT_EVENT", "ActionContext", "import_interface"]

CURRENT_EVENT: contextvars.ContextVar[str | None] = contextvars.ContextVar(
    "sugarcoat_current_event", default=None
)
"""The name of the event whose actions run in this thread (set by the dispatcher)."""


def import_interface(spec: Any, kind: str = "srv") -> type:
    """A ROS interface class from a class or a name (``std_srvs/srv/Trigger``).

    The module is imported by name (``std_srvs.srv``); nothing is evaluated.

    Raises:
        ActionError: the name does not resolve to an interface class.
    """
    if isinstance(spec, type):
        return spec
    text = str(spec).strip()
    parts = [p for p in re.split(r"[/.]", text) if p]
    if len(parts) == 2:
        parts = [parts[0], kind, parts[1]]
    if len(parts) != 3 or not all(re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", p) for p in parts):
        raise ActionError(f"not a ROS interface name: {text!r}",
                          expected=f"package/{kind}/Name", got=spec)
    try:
        cls = getattr(importlib.import_module(f"{parts[0]}.{parts[1]}"), parts[2])
    except (ImportError, AttributeError) as err:
        raise ActionError(f"unknown ROS interface {text!r}", got=spec,
                          hint="is its package installed in this environment?") from err
    return cls


def _wait_future(future: Any, timeout: float, what: str, client: Any = None) -> Any:
    """Wait for an rclpy future from a worker thread (never the executor's)."""
    done = threading.Event()
    future.add_done_callback(lambda _f: done.set())
    if not done.wait(timeout):
        future.cancel()
        remove = getattr(client, "remove_pending_request", None)
        if callable(remove):
            try:
                remove(future)
            except Exception:  # noqa: S110 - best effort cleanup
                pass
        raise ActionError(f"{what}: no answer within {timeout:g} s", expected="a reply",
                          got="timeout")
    exc = future.exception()
    if exc is not None:
        raise ActionError(f"{what}: {exc}") from exc
    return future.result()


def _wait_ready(ready: Callable[[], bool], timeout: float) -> bool:
    """Wait for discovery of a server (rclpy has no event for it: poll every 5 ms, bounded;
    ``wait_for_service`` would poll every 250 ms)."""
    deadline = time.monotonic() + timeout
    while not ready():
        if time.monotonic() >= deadline:
            return False
        time.sleep(0.005)
    return True


class ActionContext:
    """What system actions run with: a node and the ROS helpers built on it.

    Publishers (each wrapped in a :class:`sugarcoat.io.publisher.Publisher`, which
    converts and stamps) and clients are created once per name and kept until :meth:`close`
    (so a message published just after creation is not lost to discovery). Every call
    has a timeout. Call the blocking helpers from worker threads, never from the thread
    spinning ``node`` (the reply is processed there).

    Args:
        node: the rclpy node that owns publishers and clients (it must be spun).
        internal_events: the queue to the Launcher (start/stop/restart go there when set).
        service_timeout: default timeout of service and goal calls, in seconds.
        addresses: ``{component key: fully qualified node name}`` of the components whose
            node is not the key under this node's namespace (``front_battery`` →
            ``/front/battery``); others are addressed by their key, relative.
    """

    def __init__(self, node: Any, internal_events: Any = None,
                 service_timeout: float = 5.0,
                 addresses: Mapping[str, str] | None = None) -> None:
        self.node = node
        self.addresses: dict[str, str] = dict(addresses or {})
        self.internal_events = internal_events
        self.service_timeout = float(service_timeout)
        self._lock = threading.Lock()
        self._clients: dict[tuple[str, str], Any] = {}
        self._publishers: dict[str, tuple[Publisher, threading.Event]] = {}
        self._timers: list[Any] = []
        self._closed = False

    def service_name(self, component: str, suffix: str) -> str:
        """The name of ``component``'s service or topic ``suffix``: ``/front/battery/<suffix>``
        for an addressed component, else ``<component>/<suffix>`` (relative)."""
        return f"{self.addresses.get(component, component)}/{suffix}"

    @property
    def logger(self) -> Any:
        """The node's logger."""
        return self.node.get_logger()

    def now(self) -> float:
        """Monotonic seconds on the clock the actions run on (a virtual one in ``sugar test``)."""
        return time.monotonic()

    def _timeout(self, timeout: float | None) -> float:
        return self.service_timeout if timeout is None else float(timeout)

    # ---------------------------------------------------------------- publishers
    def publisher(self, topic: Any) -> Any:
        """The (cached) rclpy publisher for ``topic``."""
        return self._publisher_entry(topic)[0].publisher

    def io_publisher(self, topic: Any) -> Publisher:
        """The (cached) :class:`sugarcoat.io.publisher.Publisher` for ``topic``.

        It converts data with the topic's SupportedType and stamps messages that have a
        ``std_msgs/Header`` from the node's clock (keeping a given ``frame_id``), as a
        component's outputs do. It publishes through :meth:`publisher`.
        """
        return self._publisher_entry(topic)[0]

    def _publisher_entry(self, topic: Any) -> tuple[Publisher, threading.Event]:
        with self._lock:
            entry = self._publishers.get(topic.name)
            if entry is None:
                from rclpy.event_handler import PublisherEventCallbacks

                from sugarcoat.io.publisher import Publisher

                matched = threading.Event()

                def on_matched(status: Any) -> None:
                    if getattr(status, "current_count", 1) > 0:
                        matched.set()

                qos = topic.qos_profile.to_ros() if topic.qos_profile is not None else 10
                pub = self.node.create_publisher(
                    topic.ros_msg_type, topic.name, qos,
                    event_callbacks=PublisherEventCallbacks(matched=on_matched))
                wrapper = Publisher(topic, node_name=self.node.get_name())
                wrapper.set_publisher(pub, self.node.get_clock())
                entry = (wrapper, matched)
                self._publishers[topic.name] = entry
        if entry[0].publisher.get_subscription_count() > 0:
            entry[1].set()
        return entry

    def wait_matched(self, topic: Any, timeout: float) -> bool:
        """Wait (event-driven) until ``topic``'s publisher has a subscriber.

        Args:
            topic: the topic (its publisher is created if needed).
            timeout: seconds to wait at most.

        Returns:
            True when a subscriber is matched.
        """
        wrapper, matched = self._publisher_entry(topic)
        pub = wrapper.publisher
        if pub.get_subscription_count() > 0:
            return True
        matched.clear()  # an earlier match may be gone: wait for a current one
        if pub.get_subscription_count() > 0:
            return True
        return matched.wait(timeout) or pub.get_subscription_count() > 0

    def create_timer(self, period: float, callback: Callable[[], Any]) -> Any:
        """A node timer, destroyed by :meth:`close` or :meth:`cancel_timer`."""
        timer = self.node.create_timer(period, callback)
        with self._lock:
            self._timers.append(timer)
        return timer

    def cancel_timer(self, timer: Any) -> None:
        """Cancel and forget a timer made by :meth:`create_timer`."""
        timer.cancel()
        with self._lock:
            if timer in self._timers:
                self._timers.remove(timer)
        try:
            self.node.destroy_timer(timer)
        except Exception:  # noqa: S110 - destroyed with the node already
            pass

    # ----------------------------------------------------------------- services
    def client(self, srv_type: Any, name: str) -> Any:
        """The (cached) service client of ``name``."""
        srv = import_interface(srv_type, "srv")
        key = (name, f"{srv.__module__}.{srv.__name__}")
        with self._lock:
            cli = self._clients.get(key)
            if cli is None:
                cli = self.node.create_client(srv, name)
                self._clients[key] = cli
        return cli

    def call_service(self, srv_type: Any, name: str, request: Any,
                     timeout: float | None = None) -> Any:
        """Call service ``name`` and return the response.

        Raises:
            ActionError: unavailable within the timeout, no reply in time, or failure.
        """
        timeout = self._timeout(timeout)
        cli = self.client(srv_type, name)
        if not _wait_ready(cli.service_is_ready, timeout):
            raise ActionError(f"service {name!r} is not available", path=name,
                              expected="a server", got="none within timeout")
        if isinstance(request, Mapping):
            from sugarcoat.io.supported_types import msg_from_dict

            request = msg_from_dict(cli.srv_type.Request, request)
        return _wait_future(cli.call_async(request), timeout, f"service {name!r}", cli)

    def probe(self, srv_type: Any, name: str, request: Any, timeout: float,
              period: float = 0.25) -> bool:
        """True once a live server of ``name`` answered ``request`` through this context's
        own (cached) client, re-sent every ``period`` s; False at ``timeout``.

        "Service ready" only says *some* server is in the graph: after a kill -9 the dead
        process's server stays there until its lease ends, and a request written before
        the client matched the new server is never delivered to it. Only an answer proves
        that this client reaches a live server. ``request`` must have no effect (a
        ``get_state``, an ExecuteMethod with an empty name): it may be served several times.
        """
        deadline = time.monotonic() + timeout
        cli = self.client(srv_type, name)
        while True:
            left = deadline - time.monotonic()
            if left <= 0 or not _wait_ready(cli.service_is_ready, left):
                return False
            done = threading.Event()
            fut = cli.call_async(request)
            fut.add_done_callback(lambda _f, d=done: d.set())
            if done.wait(min(period, max(0.0, deadline - time.monotonic()))):
                return True
            try:
                cli.remove_pending_request(fut)  # a late answer to it is dropped
            except Exception:  # noqa: S110 - answered meanwhile
                pass

    def send_goal(self, action_type: Any, server_name: str, goal: Any,
                  timeout: float | None = None, wait_result: bool = False) -> Any:
        """Send an action goal; return the goal handle (or the result if ``wait_result``).

        Raises:
            ActionError: no server, goal rejected, or no answer in time.
        """
        from rclpy.action import ActionClient

        timeout = self._timeout(timeout)
        act = import_interface(action_type, "action")
        key = (server_name, f"action:{act.__module__}.{act.__name__}")
        with self._lock:
            cli = self._clients.get(key)
            if cli is None:
                cli = ActionClient(self.node, act, server_name)
                self._clients[key] = cli
        if not _wait_ready(cli.server_is_ready, timeout):
            raise ActionError(f"action server {server_name!r} is not available",
                              path=server_name)
        if isinstance(goal, Mapping):
            from sugarcoat.io.supported_types import msg_from_dict

            goal = msg_from_dict(act.Goal, goal)
        handle = _wait_future(cli.send_goal_async(goal), timeout, f"goal to {server_name!r}")
        if not handle.accepted:
            raise ActionError(f"goal rejected by {server_name!r}", path=server_name)
        if not wait_result:
            return handle
        return _wait_future(handle.get_result_async(), timeout,
                            f"result from {server_name!r}").result

    # --------------------------------------------------------------- components
    def change_state(self, component: str, transition: int | str,
                     timeout: float | None = None) -> bool:
        """Request a lifecycle transition (``configure``/``activate``/... or its id)."""
        from lifecycle_msgs.srv import ChangeState

        tid = TRANSITION_IDS.get(transition) if isinstance(transition, str) else int(transition)
        if tid is None:
            raise ActionError(f"unknown lifecycle transition {transition!r}",
                              expected=sorted(TRANSITION_IDS), got=transition)
        req = ChangeState.Request()
        req.transition.id = tid
        name = self.service_name(component, "change_state")
        res = self.call_service(ChangeState, name, req, timeout)
        return bool(res.success)

    def get_state(self, component: str, timeout: float | None = None) -> str:
        """The component's lifecycle state label (``unconfigured``, ``active`` ...)."""
        from lifecycle_msgs.srv import GetState

        name = self.service_name(component, "get_state")
        res = self.call_service(GetState, name, GetState.Request(), timeout)
        return str(res.current_state.label)

    def execute_method(self, component: str, name: str,
                       kwargs: Mapping[str, Any] | None = None,
                       timeout: float | None = None) -> Any:
        """Call a ``@component_action`` over ExecuteMethod; return its decoded result.

        Raises:
            ActionError: the call failed or the component reported an error.
        """
        from sugarcoat_interfaces.srv import ExecuteMethod

        if "\x00" in name or "\x00" in component:  # rosidl would send the part before it
            raise ActionError(f"{component}.{name!r}: a name with a NUL character",
                              path=f"{component}.{name}")
        req = ExecuteMethod.Request()
        req.name = name
        req.kwargs_json = json.dumps(dict(kwargs or {}))
        res = self.call_service(ExecuteMethod, self.service_name(component, "execute_method"),
                                req, timeout)
        if not res.success:
            raise ActionError(f"{component}.{name} failed: {res.error_msg}",
                              path=f"{component}.{name}")
        if not res.response_json:
            return None
        try:
            return json.loads(res.response_json)
        except ValueError:
            return res.response_json

    def set_parameters(self, component: str, params: Mapping[str, Any],
                       timeout: float | None = None) -> None:
        """Set ROS parameters of ``component`` through ``<component>/set_parameters``.

        Raises:
            ActionError: a parameter was refused.
        """
        from rcl_interfaces.srv import SetParameters
        from rclpy.parameter import Parameter

        req = SetParameters.Request()
        req.parameters = [Parameter(k, value=v).to_parameter_msg() for k, v in params.items()]
        res = self.call_service(SetParameters, self.service_name(component, "set_parameters"),
                                req, timeout)
        bad = [f"{p}: {r.reason}" for p, r in zip(params, res.results, strict=False)
               if not r.successful]
        if bad:
            raise ActionError(f"{component} refused parameters: {'; '.join(bad)}",
                              path=component)

    def emit(self, kind: str, component: str = "", payload: Mapping[str, Any] | None = None
             ) -> bool:
        """Put an InternalEvent on the Launcher's queue; False when there is none."""
        if self.internal_events is None:
            return False
        self.internal_events.put(InternalEvent(kind, component, payload, CURRENT_EVENT.get()))
        return True

    def close(self) -> None:
        """Destroy the timers, publishers and clients this context created."""
        with self._lock:
            timers, self._timers = self._timers, []
            pubs, self._publishers = list(self._publishers.values()), {}
            clients, self._clients = list(self._clients.values()), {}
        node = self.node
        for obj, destroy in ([(t, node.destroy_timer) for t in timers]
                             + [(p.publisher, node.destroy_publisher) for p, _ in pubs]
                             + [(c, node.destroy_client) for c in clients]):
            try:
                if hasattr(obj, "server_is_ready"):  # an ActionClient
                    obj.destroy()
                else:
                    destroy(obj)
            except Exception:  # noqa: S110 - the node may be gone already
                pass
