"""Lifecycle transitions of components, in-process or over the standard services.

Two drivers share one interface (:class:`LifecycleDriver`): ``transition(name, label)``
returns a ``concurrent.futures.Future[bool]`` (True: the transition succeeded) and
``state(name)`` the last known lifecycle state label.

- :class:`LocalDriver` (threads mode) calls ``trigger_<transition>()`` on the in-process
  ``LifecycleNode``; a small thread pool runs transitions of independent components
  concurrently. No service round trip, no discovery wait.
- :class:`RemoteDriver` (processes mode) calls ``<node>/change_state`` / ``get_state``
  asynchronously from a node spun by a background executor (never
  ``spin_until_future_complete``), with a deadline per call. It also follows
  ``<node>/transition_event`` and the ``<node>/status`` heartbeat, so the state of a
  component stuck inside a transition (``configuring``, ``activating``) is known even when
  its services cannot answer.

  It talks only to the nodes its launcher started: a ``ComponentStatus`` counts only when
  its ``pid`` is the spawned process's (:attr:`RemoteDriver.owner_pid`), a
  ``TransitionEvent`` only while one node has the name, and no request is sent (nor an
  answer believed) while the graph holds more than one node of the name: the transition
  fails and :attr:`RemoteDriver.clashes` says why (see :mod:`sugarcoat.launch.graph_guard`).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass
from typing import Any, Protocol

from sugarcoat.core.rclpy_adapter import state_label_or
from sugarcoat.errors import LifecycleError
from sugarcoat.protocol.lifecycle import (
    SHUTDOWN_FROM,
    STATE_LABELS,
    TRANSITION_GOAL,
    TRANSITION_IDS,
    TRANSITION_START,
    TRANSITIONS,
)

__all__ = [
    "LifecycleDriver",
    "LocalDriver",
    "RemoteDriver",
    "Heartbeat",
]


class LifecycleDriver(Protocol):
    """What bring-up and shutdown (:mod:`sugarcoat.launch.sequencing`) and the backends
    use of a driver: :class:`LocalDriver` (threads mode) and :class:`RemoteDriver`
    (processes mode) implement it."""

    def transition(self, name: str, label: str, timeout: float = 5.0) -> Future[bool]:
        """Request ``label`` (configure|activate|deactivate|cleanup|shutdown) on ``name``."""
        ...

    def transition_now(self, name: str, label: str, timeout: float = 5.0) -> bool:
        """Run the transition in the calling thread; True on success."""
        ...

    def state(self, name: str) -> str:
        """Last known lifecycle state label of ``name``."""
        ...

    def get_state_now(self, name: str, timeout: float = 1.0) -> str | None:
        """The state as the component answers it now (None: no answer in time)."""
        ...

    def submit(self, fn: Callable[..., Any], *args: Any) -> Future[Any]:
        """Run ``fn(*args)`` on the driver's worker pool."""
        ...

    def close(self) -> None:
        """Release threads and ROS entities."""
        ...


def _check_label(label: str) -> None:
    if label not in TRANSITIONS:
        raise LifecycleError(
            f"unknown lifecycle transition {label!r}",
            expected=sorted(TRANSITIONS),
            got=label,
        )


class LocalDriver:
    """Transitions on in-process ``LifecycleNode`` objects (threads mode).

    Args:
        nodes: ``{component name: node}``; more may be added with :meth:`add`.
        workers: size of the thread pool running transitions concurrently.
    """

    def __init__(self, nodes: dict[str, Any] | None = None, workers: int = 4) -> None:
        self._nodes: dict[str, Any] = dict(nodes or {})
        self._pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="sugar-lc")
        self._locks: dict[str, threading.Lock] = {}

    def add(self, name: str, node: Any) -> None:
        """Register a node under its component name."""
        self._nodes[name] = node

    def node(self, name: str) -> Any:
        """The node of ``name``."""
        return self._nodes[name]

    def state(self, name: str) -> str:
        node = self._nodes.get(name)
        if node is None:
            return "unknown"
        return state_label_or(node, not_lifecycle="finalized", destroyed="finalized")

    def transition_now(self, name: str, label: str, timeout: float = 5.0) -> bool:
        """Run the transition in the calling thread; True on success (``timeout`` is
        unused: an in-process transition runs its callbacks to the end here)."""
        _check_label(label)
        node = self._nodes[name]
        lock = self._locks.setdefault(name, threading.Lock())
        with lock:
            current = self.state(name)
            if label == "shutdown":
                if current == "finalized":
                    return True
                if current not in SHUTDOWN_FROM:
                    return False
                fn: Callable[[], Any] = node.trigger_shutdown
            else:
                fn = getattr(node, f"trigger_{label}")
            try:
                ret = fn()
            except Exception as exc:  # invalid transition (RCLError) or a raising callback
                node.get_logger().error(f"transition {label} failed: {exc!r}")
                return False
            return getattr(ret, "name", str(ret)).upper() == "SUCCESS"

    def transition(self, name: str, label: str, timeout: float = 5.0) -> Future[bool]:
        _check_label(label)
        return self._pool.submit(self.transition_now, name, label)

    def get_state_now(self, name: str, timeout: float = 1.0) -> str | None:
        """The node's state (in-process: always known at once)."""
        return self.state(name)

    def submit(self, fn: Callable[..., Any], *args: Any) -> Future[Any]:
        """Run ``fn(*args)`` on the driver's worker pool."""
        return self._pool.submit(fn, *args)

    def close(self) -> None:
        self._pool.shutdown(wait=False, cancel_futures=True)


@dataclass
class Heartbeat:
    """What the ``<node>/status`` topic last told about a component."""

    last: float | None = None  # monotonic time of the last status message
    health: int | None = None  # ComponentStatus.status (0 healthy .. 4 general failure)
    lifecycle_state: str | None = None
    count: int = 0


class RemoteDriver:
    """Transitions over ``<node>/change_state`` from a node spun elsewhere (processes mode).

    Args:
        node: an rclpy ``Node`` already added to a spinning executor.
        call_timeout: deadline of one service round trip before retrying (s).
        workers: threads waiting on calls (each waits on an Event, not on spin).

    Attributes:
        owner_pid: ``owner_pid(name)`` is the pid of the process started for ``name``
            (None: not running); set by the backend. A status from another pid is
            ignored (counted in :attr:`foreign_status`); one without a pid (0) is
            believed while a single node has the name.
        clashes: ``{name: nodes seen}`` for every component a request was refused to
            because more than one node had its name.
    """

    def __init__(self, node: Any, call_timeout: float = 0.5, workers: int = 16) -> None:
        self._node = node
        self._call_timeout = call_timeout
        self._pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="sugar-rlc")
        self._targets: dict[str, str] = {}
        self._clients: dict[str, tuple[Any, Any]] = {}
        self._subs: dict[str, list[Any]] = {}
        self._states: dict[str, str] = {}
        self._heartbeats: dict[str, Heartbeat] = {}
        self._lock = threading.Lock()
        self._closed = threading.Event()
        self.listeners: list[Callable[[str, str], None]] = []
        self.owner_pid: Callable[[str], int | None] | None = None
        self.foreign_status: dict[str, int] = {}
        self.clashes: dict[str, int] = {}
        self._ghosts: dict[str, int] = {}

    # --- registration -----------------------------------------------------------------
    def add(self, name: str, fqn: str) -> None:
        """Follow component ``name`` whose node's fully qualified name is ``fqn``."""
        from lifecycle_msgs.msg import TransitionEvent
        from lifecycle_msgs.srv import ChangeState, GetState
        from rclpy.qos import QoSProfile, ReliabilityPolicy

        self._targets[name] = fqn
        self._clients[name] = (
            self._node.create_client(ChangeState, f"{fqn}/change_state"),
            self._node.create_client(GetState, f"{fqn}/get_state"),
        )
        subs = [
            self._node.create_subscription(
                TransitionEvent,
                f"{fqn}/transition_event",
                lambda msg, n=name: self._on_transition(n, msg),
                10,
            )
        ]
        try:
            from sugarcoat_interfaces.msg import ComponentStatus

            qos = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)
            subs.append(
                self._node.create_subscription(
                    ComponentStatus,
                    f"{fqn}/status",
                    lambda msg, n=name: self._on_status(n, msg),
                    qos,
                )
            )
        except ImportError:  # interfaces not installed: no heartbeat supervision
            pass
        self._subs[name] = subs
        self._states[name] = "unknown"
        self._heartbeats[name] = Heartbeat()

    def reset(self, name: str) -> None:
        """Forget what is known of ``name`` (its process was respawned)."""
        with self._lock:
            self._states[name] = "unknown"
            hb = self._heartbeats[name]
            # the count stays monotonic: supervisors compare it with a baseline
            self._heartbeats[name] = Heartbeat(count=hb.count)
        # a killed process's node stays in the graph until its lease expires: that ghost
        # (ours) is not another system's node
        self._ghosts[name] = self._count(name)

    # --- observation ------------------------------------------------------------------
    def _set_state(self, name: str, label: str) -> None:
        with self._lock:
            self._states[name] = label
        for fn in list(self.listeners):
            try:
                fn(name, label)
            except Exception:  # a listener must never break the driver
                self._node.get_logger().error(f"state listener failed for {name}")

    def _on_transition(self, name: str, msg: Any) -> None:
        if self._shared(name, record=False):
            return  # another node of the name may have sent it
        self._set_state(name, msg.goal_state.label or STATE_LABELS.get(msg.goal_state.id, "?"))

    def _count(self, name: str) -> int:
        from sugarcoat.launch.graph_guard import count_nodes

        try:
            return count_nodes(self._node, self._targets[name])
        except Exception:  # noqa: BLE001 - the node is being destroyed
            return 0

    def _shared(self, name: str, record: bool = True) -> bool:
        """True when more nodes in the graph have ``name``'s node name than the process
        we started (and the ghosts of those we saw die, see :meth:`reset`)."""
        seen = self._count(name)
        ghosts = min(self._ghosts.get(name, 0), seen)
        self._ghosts[name] = ghosts
        if seen > 1 + ghosts and record:
            with self._lock:
                if name not in self.clashes:
                    self._node.get_logger().error(
                        f"{seen} nodes are named {self._targets[name]}: no request is sent "
                        f"to {name} (another system uses the name)")
                self.clashes[name] = seen
        return seen > 1 + ghosts

    def _on_status(self, name: str, msg: Any) -> None:
        if self.owner_pid is not None:
            pid = int(getattr(msg, "pid", 0))
            # pid 0: a status written without it (a raw LifecycleNode's own heartbeat),
            # believed only while no other node has the name
            if (pid != self.owner_pid(name)) if pid else self._shared(name, record=False):
                with self._lock:  # not from the process we started: not ours to believe
                    self.foreign_status[name] = self.foreign_status.get(name, 0) + 1
                return
        with self._lock:
            hb = self._heartbeats[name]
            hb.last = time.monotonic()
            hb.health = int(msg.status)
            hb.count += 1
            label = STATE_LABELS.get(int(getattr(msg, "lifecycle_state", 0)), None)
            hb.lifecycle_state = label

    def set_known_state(self, name: str, label: str) -> None:
        """Record ``label`` as ``name``'s state (learnt elsewhere, e.g. its heartbeat)."""
        self._set_state(name, label)

    def heartbeat(self, name: str) -> Heartbeat:
        """A copy of the last heartbeat data of ``name``."""
        with self._lock:
            hb = self._heartbeats[name]
            return Heartbeat(hb.last, hb.health, hb.lifecycle_state, hb.count)

    def state(self, name: str) -> str:
        with self._lock:
            return self._states.get(name, "unknown")

    # --- calls ------------------------------------------------------------------------
    def _call(self, client: Any, request: Any, deadline: float) -> Any | None:
        """One async call; the response, or None when the deadline passed first."""
        while not client.service_is_ready():
            if time.monotonic() >= deadline or self._closed.is_set():
                return None
            time.sleep(0.005)
        done = threading.Event()
        fut = client.call_async(request)
        fut.add_done_callback(lambda _f: done.set())
        while not done.wait(max(0.0, min(0.1, deadline - time.monotonic()))):
            if time.monotonic() >= deadline or self._closed.is_set():
                client.remove_pending_request(fut)
                return None
        return fut.result()

    def get_state_now(self, name: str, timeout: float = 1.0) -> str | None:
        """Ask ``<node>/get_state``; the label, or None without an answer in time."""
        from lifecycle_msgs.srv import GetState

        if self._shared(name):
            return None  # the answer could come from a node we did not start
        resp = self._call(self._clients[name][1], GetState.Request(), time.monotonic() + timeout)
        if resp is None:
            return None
        label = resp.current_state.label
        self._set_state(name, label)
        return label

    def wait_alive(self, name: str, timeout: float, period: float = 0.1) -> str | None:
        """Probe ``get_state`` until a process answers; its state label, or None.

        "Service ready" alone can be a dead process's server still in the DDS graph (a
        killed participant stays until its lease expires), and a request written before
        the new server matched is not delivered to it: only an answer proves a live
        server that can reach us. Costs one round trip (~1.5 ms) when all is well.
        """
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline and not self._closed.is_set():
            label = self.get_state_now(name, min(period, max(0.0, deadline - time.monotonic())))
            if label is not None:
                return label
        return None

    def wait_ready(self, name: str, timeout: float) -> bool:
        """Wait until ``<node>/change_state`` is discovered."""
        deadline = time.monotonic() + timeout
        client = self._clients[name][0]
        while not client.service_is_ready():
            if time.monotonic() >= deadline or self._closed.is_set():
                return False
            time.sleep(0.005)
        return True

    def transition_now(self, name: str, label: str, timeout: float = 5.0) -> bool:
        """Run the transition, blocking the calling thread (never an executor thread).

        Waits for the service to be discovered, sends the request, and waits for the answer
        until ``timeout``. Without an answer after ``call_timeout`` it asks ``get_state``:
        at the goal → success; still at the start state → the request was lost, resend;
        no answer (the component is busy inside the transition) → keep waiting.
        """
        from lifecycle_msgs.srv import ChangeState

        _check_label(label)
        deadline = time.monotonic() + timeout
        goal = TRANSITION_GOAL[label]
        client = self._clients[name][0]
        if not self.wait_ready(name, timeout):
            return False
        if self._shared(name):
            return False  # never a transition to a node we did not start
        if self.state(name) == "unknown" and self.wait_alive(name, timeout) is None:
            return False
        tid = TRANSITION_IDS.get(label, -1)
        start_state = TRANSITION_START.get(label, "unknown")
        if label == "shutdown":
            current = self.state(name)
            if current not in SHUTDOWN_FROM and current != goal:
                current = self.wait_alive(name, min(2.0, max(0.0, deadline - time.monotonic())),
                                          period=0.25)
            if current == goal:
                return True
            if current not in SHUTDOWN_FROM:
                return False
            tid = SHUTDOWN_FROM[current]
            start_state = current
        while time.monotonic() < deadline and not self._closed.is_set():
            if self._shared(name):
                return False
            req = ChangeState.Request()
            req.transition.id = tid
            done = threading.Event()
            fut = client.call_async(req)
            fut.add_done_callback(lambda _f, d=done: d.set())
            sent = time.monotonic()
            resend = False
            while not resend:
                remaining = deadline - time.monotonic()
                if remaining <= 0 or self._closed.is_set():
                    client.remove_pending_request(fut)
                    return False
                if done.wait(min(self._call_timeout, remaining, 0.1)):
                    ok = bool(fut.result().success)
                    if ok:
                        self._set_state(name, goal)
                    return ok
                if self.state(name) == goal:
                    client.remove_pending_request(fut)
                    return True
                if time.monotonic() - sent < self._call_timeout:
                    continue
                sent = time.monotonic()
                current = self.get_state_now(name, min(0.5, max(0.0, remaining)))
                if current == goal:
                    client.remove_pending_request(fut)
                    return True
                if current is not None and current == start_state:
                    client.remove_pending_request(fut)
                    resend = True  # the request was lost before the server matched us
        return False

    def transition(self, name: str, label: str, timeout: float = 5.0) -> Future[bool]:
        _check_label(label)
        return self._pool.submit(self.transition_now, name, label, timeout)

    def submit(self, fn: Callable[..., Any], *args: Any) -> Future[Any]:
        """Run ``fn(*args)`` on the driver's worker pool."""
        return self._pool.submit(fn, *args)

    def abort(self) -> None:
        """Make every pending and future call give up at once (workers end quickly)."""
        self._closed.set()

    def close(self) -> None:
        self._closed.set()
        self._pool.shutdown(wait=True, cancel_futures=True)
