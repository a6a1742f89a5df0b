"""EventWatcher: subscribes the topics of some events, evaluates them, runs their actions.

One watcher per owner: the Monitor has one for the events whose actions are system
actions, and a component has one for the events whose actions are its own (see
:func:`split_by_owner`). The hot path is lean:

* one subscription per topic, whatever the number of events reading it;
* a message updates the blackboard and ticks only the events that read that topic
  (cost proportional to those, not to all events);
* a firing is handed to a worker pool through a per-event serial queue: the
  subscription callback never runs an action, the actions of one event run in firing
  order, and a trigger arriving while that event's actions still run is queued, not
  dropped;
* ``for_duration`` deadlines and callable polls run on one scheduler thread that sleeps
  until the earliest deadline (no fixed-rate polling when nothing happens).

A failing action (exception, timeout, unavailable service) is logged with the event's
name and recorded in the trace; it never stops the watcher.
"""

from __future__ import annotations

import collections
import threading
import time
from collections.abc import Callable, Iterable, Mapping
from typing import Any

from sugarcoat.core.action import CURRENT_EVENT, Action, ActionContext
from sugarcoat.core.blackboard import EventBlackboardEntry
from sugarcoat.core.event import Event, EventEvaluator, Firing
from sugarcoat.core.trace import ActionOutcome, TraceRecord, TraceRecorder
from sugarcoat.errors import EventError

from .watcher_threads import Scheduler, Workers

__all__ = ["EventWatcher", "as_actions", "split_by_owner"]

MAX_PENDING = 10_000
"""Triggers queued per event before the oldest is dropped (with an error log)."""


def as_actions(actions: Any) -> list[Action]:
    """Normalise one action / callable / list of them into a list of :class:`Action`."""
    items = actions if isinstance(actions, list | tuple) else [actions]
    out: list[Action] = []
    for a in items:
        if isinstance(a, Action):
            out.append(a)
        elif callable(a):
            out.append(Action(a))
        else:
            raise EventError("an event's action must be an Action or a callable", got=a)
    if not out:
        raise EventError("an event needs at least one action")
    return out


def split_by_owner(events_actions: Mapping[Event, Any]
                   ) -> tuple[dict[Event, list[Action]], dict[str, dict[Event, list[Action]]]]:
    """Who runs which event: ``(monitor_pairs, {component_name: pairs})``.

    An event goes to a component when all its actions are bound methods of that one
    component; every other event (system actions, inline callables, mixed owners) goes
    to the Monitor.
    """
    monitor: dict[Event, list[Action]] = {}
    components: dict[str, dict[Event, list[Action]]] = {}
    for event, actions in events_actions.items():
        acts = as_actions(actions)
        owners = {a.component_name for a in acts}
        if len(owners) == 1 and None not in owners:
            components.setdefault(owners.pop(), {})[event] = acts  # type: ignore[arg-type]
        else:
            monitor[event] = acts
    return monitor, components


def _summary(result: Any) -> str:
    """A short text of an action's result for the trace ("" for None/True)."""
    if result is None or result is True:
        return ""
    if result is False:
        return "returned False"
    text = repr(result)
    return text if len(text) <= 200 else text[:197] + "..."


class _EventSlot:
    """Runtime state of one watched event."""

    __slots__ = ("event", "actions", "evaluator", "lock", "scheduled", "pending", "running",
                 "extra_topics", "dropped")

    def __init__(self, event: Event, actions: list[Action], extra_topics: tuple[str, ...]
                 ) -> None:
        self.event = event
        self.actions = actions
        self.evaluator: EventEvaluator = event.evaluator()
        self.lock = threading.Lock()
        self.scheduled: float | None = None
        self.pending: collections.deque[Firing] = collections.deque()
        self.running = False
        self.extra_topics = extra_topics
        self.dropped = 0


class EventWatcher:
    """Watches events on a node and runs their actions.

    Args:
        node: the rclpy node that owns the subscriptions (it must be spun elsewhere).
        callback_group: group of the subscriptions; a new mutually exclusive group when
            None (keeps the blackboard updates serial).
        trace: where firings are recorded; a new :class:`TraceRecorder` when None.
        context: the :class:`ActionContext` that system actions are bound to; a new one
            on ``node`` when None.
        max_workers: threads running actions (events run concurrently, each serially).
        clock: None (``sugar run``): real time, a deadline thread and worker threads.
            Otherwise a virtual-time driver (``sugar test``) with ``now()`` (monotonic
            seconds), ``wall()`` (trace timestamps), ``scheduler(name)`` (an object with
            ``schedule(when, fn)`` and ``stop()``) and ``workers(count, name, drain)`` (an
            object with ``submit(slot)`` and ``shutdown(wait, timeout)``): the same
            evaluation, queues and dispatch then run on its clock. Messages come through
            :meth:`inject` with an explicit ``now``.
    """

    def __init__(self, node: Any, callback_group: Any = None,
                 trace: TraceRecorder | None = None, context: ActionContext | None = None,
                 max_workers: int = 4, clock: Any = None) -> None:
        self.node = node
        self._group = callback_group
        self.trace = trace if trace is not None else TraceRecorder.forwarding_to_shared()
        self.context = context if context is not None else ActionContext(node)
        self._max_workers = max_workers
        self._slots: list[_EventSlot] = []
        self._by_topic: dict[str, tuple[_EventSlot, ...]] = {}
        self._topics: dict[str, Any] = {}
        self._subs: dict[str, Any] = {}
        self._bb: dict[str, EventBlackboardEntry] = {}
        self._lock = threading.Lock()
        self._eval_lock = threading.Lock()
        self._pool: Workers | None = None
        self._scheduler: Scheduler | None = None
        self._running = False
        self._subscribe = True
        self._owner = node.get_name() if hasattr(node, "get_name") else ""
        self._clock = clock

    # -------------------------------------------------------------------- set-up
    def add(self, event: Event, actions: Any) -> None:
        """Watch ``event``; run ``actions`` (one or a list) in order when it fires.

        May be called after :meth:`start` (new topics are subscribed then).

        Raises:
            EventError: a topic is used with two message types, or bad actions.
        """
        if not isinstance(event, Event):
            raise EventError("EventWatcher.add needs an Event", got=event)
        acts = as_actions(actions)
        for a in acts:
            if a.is_system_action and a.context is None:
                a.bind(self.context)
        names = set(event.topic_names())
        extra: dict[str, Any] = {}
        for a in acts:
            for f in a.live_fields():
                if f.topic.name not in names:
                    extra[f.topic.name] = f.topic
        slot = _EventSlot(event, acts, tuple(extra))
        with self._lock:
            for t in list(event.topics()) + list(extra.values()):
                known = self._topics.get(t.name)
                if known is not None and known.ros_msg_type is not t.ros_msg_type:
                    raise EventError(f"topic {t.name!r} is watched with two message types",
                                     path=event.name, expected=known.ros_msg_type,
                                     got=t.ros_msg_type)
                self._topics.setdefault(t.name, t)
                self._by_topic.setdefault(t.name, ())
            for name in names:
                self._by_topic[name] = (*self._by_topic[name], slot)
            self._slots.append(slot)
            running = self._running
        if running:
            if self._subscribe:
                self._subscribe_all()
            if event.is_polled:
                self._schedule_poll(slot)

    def add_many(self, events_actions: Mapping[Event, Any] | Iterable[tuple[Event, Any]]
                 ) -> None:
        """:meth:`add` every ``(event, actions)`` pair."""
        pairs = events_actions.items() if isinstance(events_actions, Mapping) else events_actions
        for event, actions in pairs:
            self.add(event, actions)

    @property
    def events(self) -> list[Event]:
        """The watched events."""
        return [s.event for s in self._slots]

    @property
    def blackboard(self) -> Mapping[str, EventBlackboardEntry]:
        """The latest entry per watched topic (read-only view)."""
        return dict(self._bb)

    def topic_names(self) -> list[str]:
        """The topics subscribed (or to be subscribed on start)."""
        return list(self._topics)

    def fired_count(self, event: Event) -> int:
        """How many times ``event`` fired."""
        for s in self._slots:
            if s.event is event:
                return s.evaluator.fired_count
        raise EventError("event not watched here", got=event.name)

    # ------------------------------------------------------------------ running
    def start(self, subscribe: bool = True) -> None:
        """Subscribe every topic (once each) and start polling callable events.

        Args:
            subscribe: False to create no subscription: messages then come only
                through :meth:`inject` (a caller that subscribes itself, tests).
        """
        with self._lock:
            if self._running:
                return
            self._running = True
            clock = self._clock
            if clock is None:
                self._pool = Workers(self._max_workers, f"events-{self._owner}", self._drain)
                self._scheduler = Scheduler(f"event-deadlines-{self._owner}")
            else:
                self._pool = clock.workers(self._max_workers, f"events-{self._owner}",
                                           self._drain)
                self._scheduler = clock.scheduler(f"event-deadlines-{self._owner}")
            self._subscribe = subscribe
        if subscribe:
            self._subscribe_all()
        for slot in self._slots:
            if slot.event.is_polled:
                self._schedule_poll(slot)

    def _subscribe_all(self) -> None:
        if self._group is None:
            from rclpy.callback_groups import MutuallyExclusiveCallbackGroup

            self._group = MutuallyExclusiveCallbackGroup()
        with self._lock:
            todo = [t for n, t in self._topics.items() if n not in self._subs]
        from sugarcoat.io.intra_process import subscribe

        for topic in todo:
            qos = topic.qos_profile.to_ros() if topic.qos_profile is not None else 10
            sub = subscribe(  # registered: components' in-process delivery reaches it
                self.node, topic.ros_msg_type, topic.name, self._make_callback(topic.name),
                qos, callback_group=self._group)
            with self._lock:
                self._subs[topic.name] = sub

    def _make_callback(self, name: str) -> Callable[[Any], None]:
        def callback(msg: Any) -> None:
            self.inject(name, msg)

        return callback

    def inject(self, topic_name: str, msg: Any, now: float | None = None) -> None:
        """Process ``msg`` as if it arrived on ``topic_name`` (the subscription path).

        The blackboard update and the evaluations run under one lock (consistent even
        with a reentrant callback group); the hand-off to the workers happens after it.
        """
        if not self._running:
            return
        if now is None:
            now = time.monotonic()
        fired: list[tuple[_EventSlot, Firing]] | None = None
        with self._eval_lock:
            bb = self._bb
            bb[topic_name] = EventBlackboardEntry(msg, None, now)
            for slot in self._by_topic.get(topic_name, ()):
                firing = self._evaluate(slot, bb, now)
                if firing is not None:
                    if fired is None:
                        fired = []
                    fired.append((slot, firing))
        if fired is not None:
            handed = False
            for slot, firing in fired:
                handed = self._submit(slot, firing) or handed
            if handed:
                # one yield per message, not per firing: the workers start now, and a
                # message firing many events does not thrash the GIL once per event
                time.sleep(0)

    def _evaluate(self, slot: _EventSlot, bb: Mapping[str, EventBlackboardEntry], now: float
                  ) -> Firing | None:
        """Tick one event (caller holds ``_eval_lock``); arm its deadline if it has one."""
        ev = slot.evaluator
        try:
            firing = ev.tick(bb, now)
        except Exception as err:  # never let one event break the subscription callback
            self._log_error(f"event '{slot.event.name}': evaluation failed: {err!r}")
            return None
        deadline = ev.deadline
        if deadline is not None and deadline != slot.scheduled:
            slot.scheduled = deadline
            scheduler = self._scheduler
            if scheduler is not None:
                scheduler.schedule(deadline, lambda: self._on_deadline(slot, deadline))
        return firing

    def _on_deadline(self, slot: _EventSlot, when: float) -> None:
        if not self._running:
            return
        # a polled (callable) event reads no blackboard: its own lock, so a slow callable
        # never holds up the subscription path
        with slot.lock if slot.event.is_polled else self._eval_lock:
            if slot.scheduled != when:
                return  # a deadline of an earlier true stretch
            slot.scheduled = None
            firing = self._evaluate(slot, self._bb, self._now())
        if firing is not None and self._submit(slot, firing):
            time.sleep(0)

    def _schedule_poll(self, slot: _EventSlot) -> None:
        period = slot.event.poll_period or 0.1
        scheduler = self._scheduler

        def poll() -> None:
            if not self._running or scheduler is None:
                return
            start = self._now()
            with slot.lock:
                firing = self._evaluate(slot, {}, start)
            if firing is not None and self._submit(slot, firing):
                time.sleep(0)
            scheduler.schedule(start + period, poll)

        if scheduler is not None:
            scheduler.schedule(self._now() + period, poll)

    def _now(self) -> float:
        """Monotonic seconds: real, or the virtual driver's (deadlines, polls, dispatch)."""
        return time.monotonic() if self._clock is None else self._clock.now()

    def fire(self, event_name: str) -> bool:
        """Run the actions of ``event_name`` now, by hand (the control plane's ``trigger``).

        The firing carries the event's latest messages from the blackboard (live values of
        topics never heard of are not available); it is traced like any firing.

        Returns:
            False when no running event of that name is watched here.
        """
        slot = next((s for s in self._slots if s.event.name == event_name), None)
        if slot is None or not self._running:
            return False
        with self._eval_lock:
            names = set(slot.event.topic_names()) | set(slot.extra_topics)
            entries = {n: e for n, e in self._bb.items() if n in names}
        self._submit(slot, Firing(slot.event, self._now(), entries))
        return True

    # ----------------------------------------------------------------- dispatch
    def _submit(self, slot: _EventSlot, firing: Firing) -> bool:
        """Queue ``firing``; True when the slot was handed to the pool (a worker starts it;
        the caller yields the GIL once so that it starts now)."""
        with slot.lock:
            if len(slot.pending) >= MAX_PENDING:
                slot.pending.popleft()
                slot.dropped += 1
                self._log_error(f"event '{slot.event.name}': {MAX_PENDING} triggers pending, "
                                "dropping the oldest")
            slot.pending.append(firing)
            if slot.running:
                return False
            slot.running = True
        pool = self._pool
        if pool is None:
            return False
        pool.submit(slot)
        return True

    def _drain(self, slot: _EventSlot) -> None:
        while True:
            with slot.lock:
                if not self._running:
                    slot.pending.clear()
                if not slot.pending:
                    slot.running = False
                    return
                firing = slot.pending.popleft()
            self._run(slot, firing)

    def _run(self, slot: _EventSlot, firing: Firing) -> None:
        event = slot.event
        token = CURRENT_EVENT.set(event.name)
        try:
            msgs = firing.msgs
            for name in slot.extra_topics:
                entry = self._bb.get(name)
                if entry is not None:
                    msgs[name] = entry.msg
            now = self._now
            started = now()
            outcomes: list[ActionOutcome] = []
            for action in slot.actions:
                t0 = now()
                try:
                    result = action(msgs)
                except Exception as err:  # an action never stops the watcher
                    message = f"{type(err).__name__}: {err}"
                    outcomes.append(ActionOutcome(action.name, False, message,
                                                  now() - t0))
                    self._log_error(f"event '{event.name}': action '{action.name}' failed: "
                                    f"{message}")
                    continue
                ok = result is not False
                outcomes.append(ActionOutcome(action.name, ok, _summary(result),
                                              now() - t0))
            try:
                values = firing.values
            except Exception:
                values = {}
            wall = time.time() if self._clock is None else self._clock.wall()
            self.trace.record(TraceRecord(event.name, wall, values, tuple(outcomes),
                                          self._owner, started - firing.time))
        finally:
            CURRENT_EVENT.reset(token)

    def _log_error(self, text: str) -> None:
        try:
            self.node.get_logger().error(text)
        except Exception:  # noqa: S110 - logging must not break dispatch
            pass

    def stop(self, wait: bool = True, timeout: float = 10.0) -> None:
        """Unsubscribe, stop the scheduler, drop queued triggers, end the workers.

        Safe to call from a worker (an action that deactivates its own component).

        Args:
            wait: wait for the actions running now to end (they all have timeouts).
            timeout: at most this long in all, in seconds.
        """
        with self._lock:
            if not self._running:
                return
            self._running = False
            subs, self._subs = list(self._subs.values()), {}
            pool, self._pool = self._pool, None
            scheduler, self._scheduler = self._scheduler, None
        from sugarcoat.io.intra_process import unsubscribe

        for sub in subs:
            try:
                unsubscribe(self.node, sub)  # its in-process / shared-memory registration too
            except Exception:  # noqa: S110 - node already destroyed
                pass
        if scheduler is not None:
            scheduler.stop()
        if pool is not None:
            pool.shutdown(wait=wait, timeout=timeout)

    def __enter__(self) -> EventWatcher:
        self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()
