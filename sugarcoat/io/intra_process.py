"""In-process delivery: nodes of one rclpy context hand each other the message object.

Threads mode runs every component as a node of one process and one rclpy
:class:`~rclpy.context.Context` (one DDS participant). Through DDS, a message from one
component to another is serialized, copied through the participant and deserialized
(~0.5 ms for a 640×480 RGB Image). With in-process delivery enabled for a context
(:func:`enable`), the subscriptions made through :func:`subscribe` register in the
context's :class:`IntraProcess` registry by (resolved topic name, message type), and a
publisher wrapped by :func:`local_publisher` decides at each publish:

- when the number of subscriptions its DDS writer is matched with equals the number of
  registered, QoS-compatible local subscriptions of the topic (so nobody outside this
  context is matched), the message object goes to each of them and **nothing** goes to
  DDS;
- otherwise the message goes to DDS only, and the local subscriptions get their DDS copy
  as without this module.

A message is therefore delivered once to every subscription, never twice (rclpy Jazzy
gives a subscription no way to tell an in-process message's DDS copy apart: its
``MessageInfo`` has no publisher GID and ``create_subscription`` does not expose rmw's
``ignore_local_publications``). Anything this module does not know about (a subscription
made with ``node.create_subscription`` directly, one in another context or process, one
whose QoS is not plain) counts as an outside subscriber, so the rule errs towards DDS.

Delivery never runs the subscriber's callback in the publisher's thread: the message is
queued on the subscription (``KEEP_LAST n``: the oldest is dropped when ``n`` wait, as
the DDS reader's history would) and a task on the subscriber node's own executor
(``executor.create_task``, which rclpy's EventsExecutor and SingleThreadedExecutor both
offer) drains the queue, in the subscriber's executor thread.

The object is shared: every local subscription of one publish gets the same object.
Subscribers must treat it as read-only (the decoded data of ``GenericCallback.get_output``
is a copy already). A message the publisher was handed ready-made (the caller keeps a
reference and may reuse it for the next publish) is copied once per publish
(``copy.deepcopy``, ~0.09 ms for the Image above); one Sugarcoat built from Python data
is handed over as it is (``owned=True``).

Boundaries (docs/internals.md): the count is read right before each publish; an outside
subscriber matched after that read misses that message, as a late DDS subscriber of a
volatile topic would. A subscription made in the same participant is matched by Fast DDS
while it is created (tests/io/test_intra_process.py checks it), so a registered
subscription is always already counted. Publishers with ``transient_local`` durability or a
lifespan, and subscriptions or publishers with a deadline or a liveliness lease, always use
DDS (their semantics live in DDS).

rclpy is imported only inside functions (this module is importable without ROS).
"""

from __future__ import annotations

import copy
import threading
import time
import weakref
from collections import deque
from collections.abc import Callable
from typing import Any

from sugarcoat.logs import log_at

__all__ = ["IntraProcess", "LocalPublisher", "LocalSubscription", "enable", "is_enabled",
           "SWITCH_WAIT_S", "local_publisher", "registry_of", "subscribe", "unadvertise",
           "unsubscribe"]

#: at a switch from in-process delivery back to DDS, the longest the publisher waits for
#: the local subscribers to take what was queued for them (so that the DDS message does
#: not overtake it); a subscriber stuck longer may see that message early
SWITCH_WAIT_S = 0.05

_registries: weakref.WeakKeyDictionary[Any, IntraProcess] = weakref.WeakKeyDictionary()
_registries_lock = threading.Lock()


def enable(context: Any, on: bool = True) -> IntraProcess | None:
    """Turn in-process delivery on (or off) for ``context``; returns its registry (None
    when off). Entities made before it stay on DDS."""
    with _registries_lock:
        if not on:
            _registries.pop(context, None)
            return None
        reg = _registries.get(context)
        if reg is None:
            reg = _registries[context] = IntraProcess()
        return reg


def registry_of(context: Any) -> IntraProcess | None:
    """The registry of ``context``, None when in-process delivery is not enabled for it."""
    if context is None:
        return None
    return _registries.get(context)


def is_enabled(context: Any) -> bool:
    """Whether in-process delivery is on for ``context``."""
    return registry_of(context) is not None


def _plain(qos: Any) -> bool:
    """A profile whose matching DDS decides by reliability and durability alone."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, LivelinessPolicy, ReliabilityPolicy

    return (
        qos.reliability in (ReliabilityPolicy.RELIABLE, ReliabilityPolicy.BEST_EFFORT)
        and qos.durability in (DurabilityPolicy.VOLATILE, DurabilityPolicy.TRANSIENT_LOCAL)
        and qos.history in (HistoryPolicy.KEEP_LAST, HistoryPolicy.KEEP_ALL)
        and not (qos.history == HistoryPolicy.KEEP_LAST and qos.depth < 1)
        and qos.deadline.nanoseconds == 0
        and qos.liveliness in (LivelinessPolicy.SYSTEM_DEFAULT, LivelinessPolicy.AUTOMATIC)
        and qos.liveliness_lease_duration.nanoseconds == 0
    )


def _publisher_eligible(qos: Any) -> bool:
    """A publisher profile whose semantics a delivery outside DDS keeps: plain, volatile
    (a late joiner needs no history), no lifespan."""
    from rclpy.qos import DurabilityPolicy

    return (_plain(qos) and qos.durability == DurabilityPolicy.VOLATILE
            and qos.lifespan.nanoseconds == 0)


def _compatible(pub_qos: Any, sub_qos: Any) -> bool:
    """DDS's request/offer rules for two plain profiles (a volatile publisher)."""
    from rclpy.qos import DurabilityPolicy, ReliabilityPolicy

    if (pub_qos.reliability == ReliabilityPolicy.BEST_EFFORT
            and sub_qos.reliability == ReliabilityPolicy.RELIABLE):
        return False
    return sub_qos.durability == DurabilityPolicy.VOLATILE


class LocalSubscription:
    """A registered subscription: its queue and its node's executor task.

    Args:
        node: the subscriber's node (its executor runs the deliveries).
        callback: the subscription's own callback (called with each message delivered
            in-process; the rclpy subscription calls it with DDS's).
    """

    def __init__(self, node: Any, callback: Callable[[Any], Any]) -> None:
        self.node = node
        self.callback = callback
        self.subscription: Any = None
        self.key: tuple[str, Any] = ("", None)
        self.qos: Any = None
        self._queue: deque[Any] = deque()
        self._lock = threading.Lock()
        self._scheduled: Any = None  # the executor a drain task is pending on
        self._draining = threading.Lock()
        self._thread: int | None = None  # the executor thread that ran the last drain
        self._checked: Any = None  # the executor last looked at, and whether it will do
        self._usable = False
        #: messages delivered in-process / dropped from the queue (KEEP_LAST overflow)
        self.delivered = 0
        self.dropped = 0

    def attach(self, subscription: Any) -> bool:
        """Take the rclpy subscription (made with the same callback); False when its QoS
        is not plain (it then stays an ordinary DDS subscription)."""
        from rclpy.qos import HistoryPolicy

        self.subscription = subscription
        self.key = (subscription.topic_name, subscription.msg_type)
        self.qos = subscription.qos_profile
        keep_last = self.qos.history == HistoryPolicy.KEEP_LAST
        self._queue = deque(maxlen=self.qos.depth if keep_last else None)
        return _plain(self.qos)

    def alive(self) -> bool:
        """False once the rclpy subscription is destroyed (also by ``destroy_node``)."""
        from rclpy.exceptions import InvalidHandle

        try:
            with self.subscription.handle:
                return True
        except InvalidHandle:
            return False

    def executor(self) -> Any:
        """The executor spinning the node, or None — also for a MultiThreadedExecutor:
        a task there could run beside the subscription's callback group, so such a node
        keeps DDS delivery."""
        executor = self.node.executor
        if executor is not self._checked:
            from rclpy.executors import MultiThreadedExecutor

            self._checked = executor
            self._usable = executor is not None and not isinstance(executor,
                                                                   MultiThreadedExecutor)
        return executor if self._usable else None

    def offer(self, msg: Any, executor: Any) -> None:
        """Queue ``msg`` and make sure a drain task is pending on ``executor`` (again when
        the node moved to another executor since: a task left on the old one may never
        run)."""
        with self._lock:
            if self._queue.maxlen is not None and len(self._queue) == self._queue.maxlen:
                self.dropped += 1
            self._queue.append(msg)
            if self._scheduled is executor:
                return
            self._scheduled = executor
        self._schedule(executor)

    def _schedule(self, executor: Any) -> None:
        try:
            executor.create_task(self._drain)
        except Exception:  # an executor shutting down: the subscriber is going away
            with self._lock:
                self._scheduled = None
                self._queue.clear()

    def _take_dds(self) -> None:
        """Deliver what DDS already holds for the subscription (sent before the publisher
        switched to in-process delivery), so the in-process messages do not overtake it.
        Runs in the executor's thread, the only one taking from this subscription."""
        sub = self.subscription
        for _ in range(self._queue.maxlen or 1000):
            try:
                with sub.handle:
                    taken = sub.handle.take_message(sub.msg_type, sub.raw)
            except Exception:  # noqa: BLE001 - destroyed meanwhile
                return
            if taken is None:
                return
            self._call(taken[0])

    def _call(self, msg: Any) -> None:
        try:
            self.callback(msg)
        except Exception as exc:  # noqa: BLE001 - as the executor would, but go on
            self._log_error(exc)

    def _deliver(self, n: int) -> None:
        """Run the callback for up to ``n`` queued messages, oldest first."""
        for _ in range(n):
            with self._lock:
                if not self._queue:
                    return
                msg = self._queue.popleft()
            self.delivered += 1
            self._call(msg)

    def _drain(self) -> None:
        """The executor task: DDS's pending messages, then those queued now (in the
        executor's thread); more arriving meanwhile get a new task, so other callbacks of
        the node are not starved. One drain at a time (a second one, left on an executor
        the node has left, returns at once)."""
        if not self._draining.acquire(blocking=False):
            return
        try:
            self._thread = threading.get_ident()
            self._take_dds()
            with self._lock:
                n = len(self._queue)
            self._deliver(n)
        finally:
            self._draining.release()
        executor = self.executor()
        with self._lock:
            again = bool(self._queue) and executor is not None
            self._scheduled = executor if again else None
        if again:
            self._schedule(executor)

    def _log_error(self, exc: BaseException) -> None:
        try:
            log_at(self.node.get_logger(), "error",
                   f"in-process delivery on {self.key[0]}: {type(exc).__name__}: {exc}")
        except Exception:  # noqa: S110 - a node being destroyed
            pass

    def pending(self) -> int:
        """Messages queued and not yet delivered."""
        with self._lock:
            return len(self._queue)

    def wait_delivered(self, timeout: float) -> bool:
        """Wait until the queue is delivered (not from the subscriber's own executor
        thread: it could not deliver meanwhile); False on timeout."""
        if self._thread == threading.get_ident():
            return self.pending() == 0
        deadline = time.monotonic() + timeout
        while self.pending():
            if time.monotonic() >= deadline:
                return False
            time.sleep(0.0002)
        return True


class IntraProcess:
    """The registry of one context: local subscriptions by (topic name, message type)."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._subs: dict[tuple[str, Any], list[LocalSubscription]] = {}
        #: bumped at every change; publishers recompute their list when it moved
        self.version = 0

    def register(self, local: LocalSubscription) -> None:
        """Add a local subscription."""
        with self._lock:
            self._subs.setdefault(local.key, []).append(local)
            self.version += 1

    def unregister(self, subscription: Any) -> None:
        """Remove the local subscription of an rclpy subscription (no-op if unknown)."""
        with self._lock:
            for key, subs in list(self._subs.items()):
                kept = [s for s in subs if s.subscription is not subscription]
                if len(kept) != len(subs):
                    self.version += 1
                    if kept:
                        self._subs[key] = kept
                    else:
                        del self._subs[key]

    def subscriptions(self, key: tuple[str, Any]) -> tuple[LocalSubscription, ...]:
        """The local subscriptions of ``(topic name, message type)``."""
        with self._lock:
            return tuple(self._subs.get(key, ()))


class LocalPublisher:
    """Publishes through an rclpy publisher, in-process when nobody outside listens.

    Args:
        registry: the context's registry.
        publisher: the rclpy publisher (made on a node of that context).
    """

    def __init__(self, registry: IntraProcess, publisher: Any) -> None:
        self.registry = registry
        self.publisher = publisher
        self.key = (publisher.topic_name, publisher.msg_type)
        qos = publisher.qos_profile
        #: False: always DDS (transient_local, lifespan, deadline, liveliness lease...)
        self.eligible = _publisher_eligible(qos)
        self._qos = qos
        self._version = -1
        self._local: tuple[LocalSubscription, ...] = ()
        self._offered: tuple[LocalSubscription, ...] = ()  # last publish went in-process
        #: publishes delivered in-process / sent to DDS
        self.in_process = 0
        self.via_dds = 0

    def _targets(self) -> tuple[LocalSubscription, ...]:
        if self.registry.version != self._version:
            version = self.registry.version
            self._local = tuple(s for s in self.registry.subscriptions(self.key)
                                if _plain(s.qos) and _compatible(self._qos, s.qos))
            self._version = version
        return self._local

    def publish(self, msg: Any, owned: bool = False) -> bool:
        """Publish ``msg``; True when it went in-process.

        Args:
            msg: the message (of the publisher's type).
            owned: nobody else holds ``msg`` (built for this publish): handed over without
                a copy. Else one copy is made for the local subscribers.
        """
        local = self._targets() if self.eligible else ()
        if local:
            executors = []
            for sub in local:
                executor = sub.executor()
                if executor is None or not sub.alive():
                    if not sub.alive():
                        self.registry.unregister(sub.subscription)
                    break
                executors.append(executor)
            else:
                if self.publisher.get_subscription_count() == len(local):
                    shared = msg if owned else copy.deepcopy(msg)
                    for sub, executor in zip(local, executors, strict=True):
                        sub.offer(shared, executor)
                    self.in_process += 1
                    self._offered = local
                    return True
        if self._offered:  # back to DDS: what went in-process first is delivered first
            for sub in self._offered:
                sub.wait_delivered(SWITCH_WAIT_S)
            self._offered = ()
        self.publisher.publish(msg)
        self.via_dds += 1
        return False


def local_publisher(node: Any, publisher: Any) -> Any:
    """A :class:`LocalPublisher` for ``publisher`` (made on ``node``) when in-process
    delivery is on for the node's context; else a
    :class:`~sugarcoat.io.shm_delivery.ShmPublisher` when this process takes part in
    shared-memory delivery and the topic can use it; else None."""
    reg = registry_of(getattr(node, "context", None))
    if reg is not None:
        return LocalPublisher(reg, publisher)
    from sugarcoat.io.shm_delivery import shm_publisher

    return shm_publisher(node, publisher)


def unadvertise(node: Any, publisher: Any) -> None:
    """Destroy a publisher made for :func:`local_publisher` (its shared-memory segment,
    if any, first)."""
    from sugarcoat.io.shm_delivery import close_publisher

    close_publisher(publisher)
    node.destroy_publisher(publisher)


def subscribe(node: Any, msg_type: Any, topic: str, callback: Callable[[Any], Any], qos: Any,
              callback_group: Any = None) -> Any:
    """``node.create_subscription(...)``, registered for in-process delivery when it is on
    for the node's context (and the QoS is plain), else for shared-memory delivery when
    this process takes part in it (:mod:`sugarcoat.io.shm_delivery`). Returns the rclpy
    subscription."""
    reg = registry_of(getattr(node, "context", None))
    if reg is None:
        sub = node.create_subscription(msg_type, topic, callback, qos,
                                       callback_group=callback_group)
        from sugarcoat.io import shm_delivery

        shm_delivery.subscribe(node, sub, callback)
        return sub
    local = LocalSubscription(node, callback)
    sub = node.create_subscription(msg_type, topic, callback, qos,
                                   callback_group=callback_group)
    if local.attach(sub):
        reg.register(local)
    return sub


def unsubscribe(node: Any, subscription: Any) -> None:
    """Unregister (first: no publish may count it once it is gone) and destroy."""
    reg = registry_of(getattr(node, "context", None))
    if reg is not None:
        reg.unregister(subscription)
    from sugarcoat.io import shm_delivery

    shm_delivery.unsubscribe(subscription)
    node.destroy_subscription(subscription)
