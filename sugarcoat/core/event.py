"""Events: a condition on topic data (or a polled callable) and the rules for firing.

:class:`Event` is the declaration; :class:`EventEvaluator` is its state machine — a pure
class that, given the blackboard and the current time, says whether the event fires
now. It never sleeps and never touches ROS, so it is tested tick by tick.

Firing rules (in order, for one :meth:`EventEvaluator.tick`):

1. ``handle_once``: after the first firing, never again.
2. The condition is evaluated on the blackboard (stale data counts as absent; a topic
   leaf is true only for a message no firing of this event has used yet). False resets
   the edge and the ``for_duration`` stretch.
3. ``on_change``: only a false→true transition arms the event. The state before any
   evaluation is False, so the first true evaluation *is* a rising edge. An armed edge
   waits (e.g. for a fresh message on another topic) until it fires or the condition
   goes false; an edge inside the ``keep_event_delay`` window is dropped.
4. ``for_duration``: fires once the condition has been true for that long, once per true
   stretch; :attr:`EventEvaluator.deadline` tells the caller when to tick again without
   a message (a one-shot timer), and re-arms when the condition goes false.
5. ``keep_event_delay``: no firing within that many seconds of the previous one
   (timestamps, not sleeps).
6. Never twice on the same message: every topic read by a field leaf must hold a message
   that no previous firing of this event used. After a firing, the ids of all the
   messages of the event's topics are remembered.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Mapping
from typing import Any

from sugarcoat.core.condition import Condition, TopicCondition
from sugarcoat.core.msg_field import MsgField
from sugarcoat.errors import ConditionError, EventError

__all__ = ["DEFAULT_CHECK_RATE", "Event", "EventEvaluator", "Firing"]

DEFAULT_CHECK_RATE = 10.0
"""Hz at which a callable condition is polled when ``check_rate`` is not given."""

_EPS = 1e-3


class Firing:
    """One firing of an event: what the actions and the trace need.

    Attributes:
        event: the Event that fired.
        time: monotonic time of the decision.
        entries: ``{topic_name: EventBlackboardEntry}`` of the event's topics at firing.
    """

    __slots__ = ("event", "time", "entries")

    def __init__(self, event: Event, time: float, entries: dict[str, Any]) -> None:
        self.event = event
        self.time = time
        self.entries = entries

    @property
    def msgs(self) -> dict[str, Any]:
        """``{topic_name: msg}``: what live values of the actions read."""
        return {name: entry.msg for name, entry in self.entries.items()}

    @property
    def values(self) -> dict[str, Any]:
        """``{"topic.path": value}`` of the condition's fields (for traces)."""
        cond = self.event.condition
        return cond.values(self.entries) if cond is not None else {}

    def __repr__(self) -> str:
        return f"Firing({self.event.name!r}, t={self.time:.6f}, topics={list(self.entries)})"


class _FreshView:
    """``name in view``: the topic's current message was not used by a firing yet."""

    __slots__ = ("bb", "used")

    def __init__(self, used: dict[str, int]) -> None:
        self.bb: Mapping[str, Any] = {}
        self.used = used

    def __contains__(self, name: object) -> bool:
        entry = self.bb.get(name)  # type: ignore[call-overload]
        return entry is not None and self.used.get(name) != entry.id  # type: ignore[call-overload]


class Event:
    """A condition on topic data, or a polled callable, that triggers actions.

    Args:
        event_condition: a :class:`~sugarcoat.core.condition.Condition`, a ``Topic``
            (fires on every message), a boolean ``topic.msg.<field>`` or a callable
            returning bool (polled at ``check_rate``).
        on_change: fire only on a false→true transition (the first true is one).
        handle_once: fire at most once.
        keep_event_delay: seconds after a firing during which the event does not fire.
        check_rate: Hz at which a callable condition is polled (default 10). Topic
            conditions are evaluated on every message and ignore it.
        for_duration: seconds the condition must stay true before the event fires.
        name: the event's name (logs, traces); derived from the condition if omitted.

    Raises:
        EventError: bad numbers or an unusable condition.
    """

    def __init__(
        self,
        event_condition: Any,
        on_change: bool = False,
        handle_once: bool = False,
        keep_event_delay: float = 0.0,
        check_rate: float | None = None,
        for_duration: float = 0.0,
        name: str | None = None,
    ) -> None:
        self.condition: Condition | None = None
        self.callable: Callable[[], Any] | None = None
        if isinstance(event_condition, Condition | MsgField):
            self.condition = Condition.coerce(event_condition)
        elif callable(event_condition) and not hasattr(event_condition, "ros_msg_type"):
            self.callable = event_condition
        else:
            try:
                self.condition = Condition.coerce(event_condition)
            except ConditionError as err:
                raise EventError(
                    "an event needs a Condition, a Topic or a callable",
                    expected="Condition | Topic | callable",
                    got=event_condition,
                ) from err
        for label, value in (("keep_event_delay", keep_event_delay),
                             ("for_duration", for_duration)):
            if isinstance(value, bool) or not isinstance(value, int | float) or value < 0:
                raise EventError(f"{label} must be a number ≥ 0", path=label,
                                 expected="float >= 0", got=value)
        if check_rate is not None and (
            isinstance(check_rate, bool) or not isinstance(check_rate, int | float)
            or check_rate <= 0
        ):
            raise EventError("check_rate must be > 0 Hz", path="check_rate",
                             expected="float > 0", got=check_rate)
        self.on_change = bool(on_change)
        self.handle_once = bool(handle_once)
        self.keep_event_delay = float(keep_event_delay)
        self.check_rate = None if check_rate is None else float(check_rate)
        self.for_duration = float(for_duration)
        if name is None:
            name = str(self.condition) if self.condition is not None else getattr(
                self.callable, "__qualname__", repr(self.callable))
        self.name = str(name)

    # ------------------------------------------------------------------ inspection
    @property
    def is_polled(self) -> bool:
        """True for a callable condition (evaluated by a timer, not by messages)."""
        return self.callable is not None

    @property
    def poll_period(self) -> float | None:
        """Seconds between polls of a callable condition, else None."""
        if self.callable is None:
            return None
        return 1.0 / (self.check_rate or DEFAULT_CHECK_RATE)

    def topics(self) -> list[Any]:
        """The topics the condition reads (empty for a callable)."""
        return self.condition.topics() if self.condition is not None else []

    def topic_names(self) -> list[str]:
        """Names of :meth:`topics`."""
        return [t.name for t in self.topics()]

    def evaluator(self) -> EventEvaluator:
        """A fresh state machine for this event."""
        return EventEvaluator(self)

    def check_condition(self, blackboard: Mapping[str, Any], now: float | None = None) -> bool:
        """The bare condition on ``blackboard`` (no edge, delay or once rules)."""
        if self.callable is not None:
            return bool(self.callable())
        assert self.condition is not None
        return self.condition.evaluate(blackboard, now)

    def __repr__(self) -> str:
        return f"Event({self.name!r})"

    # --------------------------------------------------------------- serialisation
    def to_dict(self) -> dict[str, Any]:
        """Everything but a callable condition, JSON-friendly.

        Raises:
            EventError: the condition is a callable.
        """
        if self.condition is None:
            raise EventError("an event on a callable cannot be serialised", path=self.name)
        return {
            "name": self.name,
            "condition": self.condition.to_dict(),
            "on_change": self.on_change,
            "handle_once": self.handle_once,
            "keep_event_delay": self.keep_event_delay,
            "check_rate": self.check_rate,
            "for_duration": self.for_duration,
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], topics: Mapping[str, Any] | None = None
                  ) -> Event:
        """Rebuild from :meth:`to_dict` output (``topics`` resolves topics by name)."""
        known = {"name", "condition", "on_change", "handle_once", "keep_event_delay",
                 "check_rate", "for_duration"}
        unknown = set(data) - known
        if unknown:
            raise EventError("unknown event keys", expected=sorted(known), got=sorted(unknown))
        if "condition" not in data:
            raise EventError("an event needs a condition", path="condition")
        return cls(
            Condition.from_dict(data["condition"], topics),
            on_change=data.get("on_change", False),
            handle_once=data.get("handle_once", False),
            keep_event_delay=data.get("keep_event_delay", 0.0),
            check_rate=data.get("check_rate"),
            for_duration=data.get("for_duration", 0.0),
            name=data.get("name"),
        )

    def to_json(self) -> str:
        """:meth:`to_dict` as a JSON string."""
        return json.dumps(self.to_dict(), sort_keys=True)

    @classmethod
    def from_json(cls, text: str, topics: Mapping[str, Any] | None = None) -> Event:
        """Rebuild from :meth:`to_json` output."""
        try:
            data = json.loads(text)
        except (TypeError, ValueError) as err:
            raise EventError(f"not an event JSON document: {err}", got=text) from None
        if not isinstance(data, dict):
            raise EventError("an event JSON document is an object", got=data)
        return cls.from_dict(data, topics)


class EventEvaluator:
    """The firing state machine of one event (see the module docstring for the rules).

    Not thread-safe on its own: the caller serialises :meth:`tick` (the EventWatcher
    holds a per-event lock).
    """

    __slots__ = ("event", "fired_count", "deadline", "_prev", "_armed", "_true_since",
                 "_stretch_fired", "_last_fire", "_used", "_view", "_topic_names",
                 "_data_names", "_has_topic_leaf", "_done")

    def __init__(self, event: Event) -> None:
        self.event = event
        self.fired_count = 0
        self.deadline: float | None = None
        self._prev = False
        self._armed = False
        self._true_since: float | None = None
        self._stretch_fired = False
        self._last_fire: float | None = None
        self._used: dict[str, int] = {}
        self._view = _FreshView(self._used)
        cond = event.condition
        self._topic_names = tuple(cond.topic_names()) if cond is not None else ()
        self._data_names = tuple(t.name for t in cond.data_topics()) if cond is not None else ()
        self._has_topic_leaf = cond is not None and any(
            isinstance(leaf, TopicCondition) for leaf in cond.leaves())
        self._done = False

    def _condition(self, bb: Mapping[str, Any], now: float) -> bool:
        ev = self.event
        if ev.callable is not None:
            try:
                return bool(ev.callable())
            except Exception:
                return False
        self._view.bb = bb
        return ev.condition.evaluate(bb, now, self._view)  # type: ignore[union-attr]

    def _reset_stretch(self) -> None:
        self._prev = False
        self._armed = False
        self._true_since = None
        self._stretch_fired = False
        self.deadline = None

    def tick(self, blackboard: Mapping[str, Any], now: float) -> Firing | None:
        """Evaluate once; return a :class:`Firing` when the event fires now, else None.

        Args:
            blackboard: ``{topic_name: EventBlackboardEntry}`` (ignored for callables).
            now: current monotonic time in seconds.
        """
        if self._done:
            return None
        ev = self.event
        if not self._condition(blackboard, now):
            self._reset_stretch()
            return None
        if not self._prev:
            self._prev = True
            self._true_since = now
            self._armed = True
        if ev.for_duration > 0:
            if self._stretch_fired:
                return None
            due = self._true_since + ev.for_duration  # type: ignore[operator]
            if now + _EPS < due:
                self.deadline = due
                return None
            self.deadline = None
        if ev.on_change and not self._armed:
            return None
        if ev.keep_event_delay > 0 and self._last_fire is not None \
                and now - self._last_fire < ev.keep_event_delay:
            self._armed = False
            return None
        used = self._used
        for name in self._data_names:  # never twice on the same message
            if used.get(name) == blackboard[name].id:
                return None
        # fire
        entries = {n: blackboard[n] for n in self._topic_names if n in blackboard}
        for name, entry in entries.items():
            used[name] = entry.id
        self._armed = False
        self._stretch_fired = True
        self._last_fire = now
        self.fired_count += 1
        if ev.handle_once:
            self._done = True
        if self._has_topic_leaf:  # the used message no longer makes a topic leaf true
            self._prev = self._condition(blackboard, now)
            if not self._prev:
                self._true_since = None
                self._stretch_fired = False
        return Firing(ev, now, entries)

    def reset(self) -> None:
        """Forget everything (as if never evaluated)."""
        self._reset_stretch()
        self._last_fire = None
        self._used.clear()
        self._done = False
        self.fired_count = 0

    @property
    def done(self) -> bool:
        """True once a ``handle_once`` event has fired."""
        return self._done
