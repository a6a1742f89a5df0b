"""The Monitor: the node that supervises a system.

It watches the events whose actions are system actions (through an
:class:`~sugarcoat.core.event_watcher.EventWatcher`: each topic subscribed once, each
message ticking only the events that read it), follows every component's
``<name>/status`` (health, lifecycle state, last heartbeat: the Launcher detects hangs
from it), and talks to components through their lifecycle and ExecuteMethod services —
always asynchronously with timeouts. Lifecycle and restart requests of system actions go
to the Launcher through the internal event queue when one is given.

Build it after ``rclpy.init`` and spin it in an executor (the Launcher does both); the
blocking helpers (:meth:`call_component_action`, :meth:`change_state`, ...) must be
called from another thread than the one spinning it.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Iterable, Mapping
from typing import Any

from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy

from sugarcoat.core.action import Action, ActionContext
from sugarcoat.core.event import Event
from sugarcoat.core.event_watcher import EventWatcher
from sugarcoat.core.trace import TraceRecorder, TraceSink
from sugarcoat.protocol.lifecycle import state_label

__all__ = ["ComponentState", "Monitor", "STATUS_QOS"]

STATUS_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
"""QoS of the ``<component>/status`` subscriptions (reliable, volatile, depth 10)."""


class ComponentState:
    """What the Monitor knows of one component from its status topic.

    Attributes:
        name: the component's node name.
        health: ComponentStatus level (0 healthy … 4 general failure); None before any.
        lifecycle_state: lifecycle_msgs/State id (3 = active); None before any status.
        message: the status text.
        src_topics, src_components, src_algorithms: what the failure names.
        last_heartbeat: monotonic time of the last status message (None: never).
        count: status messages received.
    """

    __slots__ = ("name", "health", "lifecycle_state", "message", "src_topics",
                 "src_components", "src_algorithms", "last_heartbeat", "count")

    def __init__(self, name: str) -> None:
        self.name = name
        self.health: int | None = None
        self.lifecycle_state: int | None = None
        self.message = ""
        self.src_topics: list[str] = []
        self.src_components: list[str] = []
        self.src_algorithms: list[str] = []
        self.last_heartbeat: float | None = None
        self.count = 0

    @property
    def lifecycle_label(self) -> str:
        """``unconfigured``, ``inactive``, ``active``, ``finalized`` or ``unknown``."""
        return state_label(self.lifecycle_state, primary_only=True)

    @property
    def is_healthy(self) -> bool:
        """True when the last status said healthy."""
        return self.health == 0

    def age(self, now: float | None = None) -> float | None:
        """Seconds since the last status (None: never heard of)."""
        if self.last_heartbeat is None:
            return None
        return (time.monotonic() if now is None else now) - self.last_heartbeat

    def __repr__(self) -> str:
        return (f"ComponentState({self.name!r}, health={self.health}, "
                f"state={self.lifecycle_label}, count={self.count})")


class Monitor(Node):
    """Event evaluation and component supervision (an rclpy Node).

    Args:
        node_name: the node's name.
        components_names: the components to supervise (their ROS node names).
        events_actions: ``{Event: action or [actions]}`` the Monitor runs.
        internal_events: the queue to the Launcher (start/stop/restart requests).
        trace: where firings are recorded (a new recorder when None).
        service_timeout: default timeout of every service call, in seconds.
        max_workers: threads running event actions.
        autostart: start watching at once (else call :meth:`start`).
        trace_file: also write every firing as a JSON line to this file.
        eager_clients: create the lifecycle and ExecuteMethod clients of each component
            at once (discovery starts early), else on first use.
        addresses: ``{component: fully qualified node name}`` of components whose node is
            not their name under the Monitor's namespace (an included ``front_battery`` is
            ``/front/battery``); their status and services are addressed there.
        status_pid: ``status_pid(component)`` is the pid whose ``ComponentStatus`` is
            believed (the process the launcher started; None: none); a status from
            another process (a node of the same name of another system) is ignored (one
            without a pid, 0, is believed).
        **node_kwargs: passed to ``rclpy.node.Node`` (``context``, ``namespace`` ...).
    """

    def __init__(
        self,
        node_name: str = "monitor",
        components_names: Iterable[str] = (),
        events_actions: Mapping[Event, Any] | None = None,
        internal_events: Any = None,
        trace: TraceRecorder | None = None,
        service_timeout: float = 5.0,
        max_workers: int = 4,
        autostart: bool = True,
        trace_file: str | None = None,
        eager_clients: bool = True,
        addresses: Mapping[str, str] | None = None,
        status_pid: Callable[[str], int | None] | None = None,
        **node_kwargs: Any,
    ) -> None:
        super().__init__(node_name, **node_kwargs)
        self._eager_clients = eager_clients
        self._status_pid = status_pid
        self.internal_events = internal_events
        self.service_timeout = float(service_timeout)
        self._own_sink = TraceSink(trace_file) if trace_file else None
        if trace is None:
            trace = TraceRecorder.forwarding_to_shared(sink=self._own_sink)
        elif self._own_sink is not None:
            trace.sink = self._own_sink
        self.trace = trace
        self.action_context = ActionContext(self, internal_events, service_timeout,
                                            addresses=addresses)
        self.watcher = EventWatcher(self, trace=self.trace, context=self.action_context,
                                    max_workers=max_workers)
        self.component_status: dict[str, ComponentState] = {}
        self._status_subs: dict[str, Any] = {}
        self._status_hooks: list[Callable[[str, ComponentState], Any]] = []
        self._status_cond = threading.Condition()
        for name in components_names:
            self.add_component(name)
        if events_actions:
            self.watcher.add_many(events_actions)
        if autostart:
            self.start()

    # ----------------------------------------------------------------- set-up
    def add_component(self, name: str, fqn: str | None = None) -> None:
        """Supervise ``name`` (whose node is ``fqn``, default: ``name`` under the Monitor's
        namespace): subscribe its status, create its service clients."""
        if name in self.component_status:
            return
        ctx = self.action_context
        if fqn:
            ctx.addresses[name] = fqn
        from lifecycle_msgs.srv import ChangeState, GetState
        from sugarcoat_interfaces.msg import ComponentStatus
        from sugarcoat_interfaces.srv import ExecuteMethod

        self.component_status[name] = ComponentState(name)
        self._status_subs[name] = self.create_subscription(
            ComponentStatus, ctx.service_name(name, "status"),
            lambda msg, n=name: self._on_status(n, msg), STATUS_QOS)
        if self._eager_clients:  # created now so that discovery starts early
            ctx.client(ChangeState, ctx.service_name(name, "change_state"))
            ctx.client(GetState, ctx.service_name(name, "get_state"))
            ctx.client(ExecuteMethod, ctx.service_name(name, "execute_method"))

    def add_event(self, event: Event, actions: Any) -> None:
        """Watch one more event (its system actions are bound to this Monitor)."""
        self.watcher.add(event, actions)

    @property
    def components_names(self) -> list[str]:
        """The supervised components."""
        return list(self.component_status)

    @property
    def events(self) -> list[Event]:
        """The events this Monitor runs."""
        return self.watcher.events

    def start(self) -> None:
        """Subscribe the event topics and start dispatching."""
        self.watcher.start()

    def stop(self) -> None:
        """Stop watching events (status keeps being followed)."""
        self.watcher.stop()

    def destroy_node(self) -> None:
        """Stop the watcher, destroy publishers/clients, then the node."""
        self.watcher.stop()
        self.action_context.close()
        if self._own_sink is not None:
            self._own_sink.close()
        super().destroy_node()

    # ----------------------------------------------------------------- status
    def on_status(self, fn: Callable[[str, ComponentState], Any]) -> None:
        """Call ``fn(component_name, state)`` on every status message."""
        self._status_hooks.append(fn)

    def _on_status(self, name: str, msg: Any) -> None:
        pid = int(getattr(msg, "pid", 0))
        if pid and self._status_pid is not None and pid != self._status_pid(name):
            return  # not from the process running our component (0: a status without pid)
        state = self.component_status[name]
        with self._status_cond:
            state.health = int(msg.status)
            state.lifecycle_state = int(msg.lifecycle_state)
            state.message = msg.msg
            state.src_topics = list(msg.src_topics)
            state.src_components = list(msg.src_components)
            state.src_algorithms = list(msg.src_algorithms)
            state.last_heartbeat = time.monotonic()
            state.count += 1
            self._status_cond.notify_all()
        for fn in list(self._status_hooks):
            try:
                fn(name, state)
            except Exception as err:
                self.get_logger().error(f"status hook {fn!r} failed: {err}")

    def wait_for_status(self, name: str, predicate: Callable[[ComponentState], bool],
                        timeout: float) -> bool:
        """Block until ``predicate(component_status[name])`` holds (True) or timeout."""
        deadline = time.monotonic() + timeout
        state = self.component_status[name]
        with self._status_cond:
            while not predicate(state):
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    return False
                self._status_cond.wait(remaining)
            return True

    def stale_components(self, max_age: float) -> list[str]:
        """Components with no status for ``max_age`` s (or never): hung or gone."""
        now = time.monotonic()
        out = []
        for name, st in self.component_status.items():
            age = st.age(now)
            if age is None or age > max_age:
                out.append(name)
        return out

    # ---------------------------------------------------------- component calls
    def call_component_action(self, component: str, name: str,
                              kwargs: Mapping[str, Any] | None = None,
                              timeout: float | None = None) -> Any:
        """Run ``component``'s ``@component_action`` ``name`` over ExecuteMethod.

        Returns:
            The decoded result (True, None, a JSON value).

        Raises:
            ActionError: unavailable, timeout, unknown method, or the action failed.
        """
        return self.action_context.execute_method(component, name, kwargs, timeout)

    def confirm_reachable(self, component: str, timeout: float) -> bool:
        """Block until this Monitor's own ``get_state`` and ExecuteMethod clients of
        ``component`` are answered by a live server (True), or ``timeout`` passes (False).

        The processes backend calls it when it brings a respawned process back, before
        activating it: whoever sees the component ACTIVE again can have the Monitor call
        it (system actions, ``sugar call``), though the killed process's server may still
        be in the DDS graph. Probes have no effect: ``get_state`` and an ExecuteMethod with
        an empty name (answered "unknown action", never run). ExecuteMethod is not waited
        for when the graph has no server of that name at all, alive or dead (a plain
        lifecycle node); "service ready" is no test of that: it is False while this client
        is matched to the new server's request reader but not yet to its response writer.
        """
        from lifecycle_msgs.srv import GetState
        from sugarcoat_interfaces.srv import ExecuteMethod

        deadline = time.monotonic() + timeout
        nothing = ExecuteMethod.Request()
        nothing.name = ""
        nothing.kwargs_json = "{}"
        for srv, suffix, req, optional in ((GetState, "get_state", GetState.Request(), False),
                                           (ExecuteMethod, "execute_method", nothing, True)):
            service = f"{component}/{suffix}"
            if optional and not self._served(service):
                continue
            left = deadline - time.monotonic()
            if not self.action_context.probe(srv, service, req, left):
                return False
        return True

    def _served(self, service: str) -> bool:
        """True when the graph knows a server of ``service`` (relative to this node): a
        reader of its request topic (``rq<name>Request`` in the DDS graph; clients only
        write to it, and make the service's name appear in the graph too)."""
        try:
            full = self.resolve_service_name(service)
            return bool(self.get_subscriptions_info_by_topic(f"rq{full}Request",
                                                             no_mangle=True))
        except Exception:  # noqa: BLE001 - the graph could not be read: wait for it
            return True

    def change_state(self, component: str, transition: int | str,
                     timeout: float | None = None) -> bool:
        """Request a lifecycle transition; True when the component accepted it."""
        return self.action_context.change_state(component, transition, timeout)

    def get_state(self, component: str, timeout: float | None = None) -> str:
        """The component's lifecycle state label, asked over ``get_state``."""
        return self.action_context.get_state(component, timeout)

    def change_state_async(self, component: str, transition: int) -> Any:
        """Send a ChangeState request without waiting; returns the rclpy future."""
        from lifecycle_msgs.srv import ChangeState

        req = ChangeState.Request()
        req.transition.id = int(transition)
        ctx = self.action_context
        return ctx.client(ChangeState, ctx.service_name(component, "change_state")).call_async(req)

    def run_action(self, action: Action, msgs: Mapping[str, Any] | None = None) -> Any:
        """Run one action with this Monitor's context (e.g. a system-level fallback)."""
        if action.is_system_action and action.context is None:
            action.bind(self.action_context)
        return action(msgs)
