"""Fallbacks: what a component does, by itself, when its status is a failure.

:class:`Fallback` and :class:`ComponentFallbacks` are declarative; :class:`FallbackRunner`
holds the counters and runs them, one attempt per :meth:`FallbackRunner.tick`.

Data form (processes mode, system files): ``to_dict()`` / ``from_dict(d)`` use
``{level: {"do": item | [items], "max_retries": n}}``; an item is an own action name
(``"restart"``), ``{"method": name, "kwargs": {...}}`` or a system action map
(``{"action": "log", "msg": "..."}``; ``start/stop/restart/reconfigure/set_param`` without
``component`` mean the component itself). They become :class:`MethodRef` /
:class:`SpecRef`, resolved by :meth:`ComponentFallbacks.bind` (BaseComponent does it).
System actions run inline in the component's executor thread: ``log``/``publish_message``
are fine; ones that wait for a reply need a multi-threaded executor.

Semantics (tick by tick):

* A tick while the status is HEALTHY does nothing (``healthy``) and resets the counters.
* Resolution order: ``on_giveup`` if the runner has given up; else the fallback for the
  status level (``on_algorithm_fail`` / ``on_component_fail`` / ``on_system_fail``), else
  ``on_any_fail``. A general failure (level 4) only has ``on_any_fail``.
* A fallback with one action makes up to ``max_retries`` attempts (``None``: forever). With
  a list, each action gets up to ``max_retries`` attempts in turn (``None``: one each), then
  the next. ``max_retries=0`` gives up at once.
* An attempt whose result is truthy sets the status HEALTHY (``recovered``); falsy or an
  exception counts as a failed attempt (``failed``).
* When the selected fallback has no attempt left the runner *gives up*; ``on_giveup`` (a
  Fallback itself, with its own retries) then runs, starting in the same tick. Giving up
  is final: an ``on_giveup`` action whose result is truthy is ``done`` (the next one runs)
  and does not set HEALTHY — the failure stays reported until the component reports
  healthy itself; a falsy result or an exception is retried like any fallback. Without
  ``on_giveup``, or when it is exhausted too, ticks return ``exhausted`` and nothing runs.
* **Counter reset**: every counter and the given-up flag are reset when the status is
  observed HEALTHY again — on the status change to HEALTHY (the runner listens to the
  Status) or, without listeners, at the next tick that sees HEALTHY.

With a node, the runner ticks from a timer at ``fallback_rate`` that runs only while the
status is a failure and something is left to try (no timer spinning while healthy).
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any, NamedTuple

import attrs

from sugarcoat.errors import FallbackError
from sugarcoat.logs import log_at
from sugarcoat.protocol.health import FALLBACK_BY_LEVEL

from .status import Status

__all__ = [
    "Fallback",
    "ComponentFallbacks",
    "FallbackRunner",
    "TickResult",
    "MethodRef",
    "SpecRef",
    "describe_action",
]


# system actions that, in a fallback without ``component``, mean the component's own method
# (with the system-file parameter names mapped to the method's)
_SELF_KWARGS: dict[str, dict[str, str]] = {
    "start": {}, "stop": {}, "restart": {}, "set_param": {},
    "reconfigure": {"config": "new_config", "config_file": "new_config"},
}


class MethodRef:
    """A component method by name (with keyword arguments), bound later to the component.

    Args:
        name: the action name (``restart``, ``fix``, ``set_param``...).
        kwargs: keyword arguments for the call.
    """

    def __init__(self, name: str, kwargs: dict[str, Any] | None = None) -> None:
        self.name = name
        self.kwargs = dict(kwargs or {})
        self._bound: Callable[..., Any] | None = None

    def bind(self, component: Any) -> None:
        """Resolve against ``component`` (its registered actions only)."""
        actions = component.get_actions() if hasattr(component, "get_actions") else {}
        if self.name not in actions:
            raise FallbackError(
                f"component has no action named {self.name!r}",
                path=self.name, expected=sorted(actions), got=self.name,
            )
        self._bound = getattr(component, self.name)

    def __call__(self) -> Any:
        if self._bound is None:
            raise FallbackError(f"fallback action {self.name!r} is not bound to a component")
        from .action import Action  # live values ${topic.field}: the component's latest msgs

        return Action(self._bound, kwargs=self.kwargs)()

    def describe(self) -> Any:
        return {"method": self.name, "kwargs": dict(self.kwargs)} if self.kwargs else self.name

    def __repr__(self) -> str:
        return f"MethodRef({self.name!r}, {self.kwargs!r})"

class SpecRef:
    """A system action written as a spec (``{"action": "log", "msg": "..."}``), built with
    :func:`sugarcoat.actions.build_action` and bound to the component's node by ``bind``."""

    def __init__(self, spec: dict[str, Any]) -> None:
        if not isinstance(spec.get("action"), str):
            raise FallbackError("a fallback action spec needs 'action'", got=spec)
        self.spec = dict(spec)
        self._action: Any = None

    def bind(self, component: Any) -> None:
        from sugarcoat.actions import build_action

        params = {k: v for k, v in self.spec.items() if k != "action"}
        self._action = build_action(self.spec["action"], params)
        _bind_system_action(self._action, component)

    def __call__(self) -> Any:
        if self._action is None:
            raise FallbackError(f"fallback action {self.spec['action']!r} is not bound")
        return self._action()

    def describe(self) -> Any:
        return dict(self.spec)

    def __repr__(self) -> str:
        return f"SpecRef({self.spec!r})"

def _bind_system_action(action: Any, component: Any) -> None:
    if getattr(action, "is_system_action", False) and getattr(action, "context", 1) is None:
        from sugarcoat.core.action import ActionContext

        action.bind(ActionContext(component))


def _item_from_data(item: Any, owner: str | None = None) -> Callable[[], Any]:
    if isinstance(item, str):
        prefix, dot, method = item.rpartition(".")
        if dot and owner is not None and prefix != owner:
            raise FallbackError(
                "a fallback calls its own component's actions or system actions",
                path=item, got=item, hint=f"write {method!r} or a system action map",
            )
        return MethodRef(method if dot else item)
    if isinstance(item, dict):
        if "method" in item:
            return MethodRef(str(item["method"]), item.get("kwargs") or {})
        name = item.get("action")
        params = {k: v for k, v in item.items() if k != "action"}
        if "component" in params or name not in _SELF_KWARGS:
            return SpecRef(item)
        renames = _SELF_KWARGS[str(name)]
        return MethodRef(str(name), {renames.get(k, k): v for k, v in params.items()})
    raise FallbackError("a fallback action is a name or a map", got=item)


def describe_action(action: Any) -> Any:
    """The data form of a fallback action (see the module docstring).

    Raises:
        FallbackError: the callable cannot be described (e.g. a lambda).
    """
    if isinstance(action, MethodRef | SpecRef):
        return action.describe()
    spec = getattr(action, "spec", None)
    if isinstance(spec, dict) and "action" in spec:
        return dict(spec)
    owner = getattr(action, "__self__", None)
    name = getattr(action, "__name__", None)
    if owner is not None and name and callable(getattr(owner, "get_actions", None)):
        return name
    method = getattr(action, "method", None)  # an Action wrapping a component method
    if method is not None and not getattr(action, "system_name", None) and \
            getattr(method, "__self__", None) is not None and not getattr(action, "args", ()):
        kwargs = dict(getattr(action, "kwargs", {}) or {})
        return {"method": method.__name__, "kwargs": kwargs} if kwargs else method.__name__
    raise FallbackError("this fallback action cannot be described as data", got=action,
                        hint="use a component method or a system action spec")


def _check_action(_inst: Any, _attr: Any, value: Any) -> None:
    actions = value if isinstance(value, list | tuple) else [value]
    if not actions:
        raise FallbackError("a fallback needs at least one action", expected="callable(s)")
    for a in actions:
        if not callable(a):
            raise FallbackError("a fallback action must be callable", expected="callable", got=a)


def _check_retries(_inst: Any, _attr: Any, value: Any) -> None:
    if value is not None and (isinstance(value, bool) or not isinstance(value, int) or value < 0):
        raise FallbackError("max_retries must be None or an int >= 0", got=value)


@attrs.define
class Fallback:
    """One fallback: an action (a callable with no arguments) or a list of them.

    Args:
        action: a callable (bound method, ``Action``) or a list of callables.
        max_retries: attempts per action; ``None``: forever (single) / once each (list).
    """

    action: Callable[[], Any] | list[Callable[[], Any]] = attrs.field(validator=_check_action)
    max_retries: int | None = attrs.field(default=None, validator=_check_retries)

    @property
    def actions(self) -> list[Callable[[], Any]]:
        """The actions as a list."""
        return list(self.action) if isinstance(self.action, list | tuple) else [self.action]

    def to_dict(self) -> dict[str, Any]:
        """``{"do": item | [items], "max_retries": n}`` (raises FallbackError if a callable
        cannot be described)."""
        items = [describe_action(a) for a in self.actions]
        do = items if isinstance(self.action, list | tuple) else items[0]
        return {"do": do, "max_retries": self.max_retries}

    @classmethod
    def from_dict(cls, data: Any, owner: str | None = None) -> Fallback:
        """From ``{"do": ..., "max_retries": n}`` (or a bare item); items become refs."""
        if not isinstance(data, dict) or "do" not in data:
            data = {"do": data}
        extra = set(data) - {"do", "max_retries"}
        if extra:
            raise FallbackError(f"unknown fallback key(s) {sorted(extra)}", got=sorted(extra))
        do = data["do"]
        action: Any = (
            [_item_from_data(i, owner) for i in do] if isinstance(do, list)
            else _item_from_data(do, owner)
        )
        return cls(action=action, max_retries=data.get("max_retries"))

    def bind(self, component: Any) -> None:
        """Resolve references and bind system actions to ``component``."""
        for a in self.actions:
            if isinstance(a, MethodRef | SpecRef):
                a.bind(component)
            else:
                _bind_system_action(a, component)

    def attempts_per_action(self) -> int | None:
        """Attempts each action gets (None: unlimited)."""
        if self.max_retries is None:
            return None if len(self.actions) == 1 else 1
        return self.max_retries


def _opt_fallback(_inst: Any, attr: Any, value: Any) -> None:
    if value is not None and not isinstance(value, Fallback):
        raise FallbackError(f"{attr.name} must be a Fallback", expected="Fallback", got=value)


@attrs.define
class ComponentFallbacks:
    """The fallbacks of one component, by failure level."""

    on_any_fail: Fallback | None = attrs.field(default=None, validator=_opt_fallback)
    on_component_fail: Fallback | None = attrs.field(default=None, validator=_opt_fallback)
    on_algorithm_fail: Fallback | None = attrs.field(default=None, validator=_opt_fallback)
    on_system_fail: Fallback | None = attrs.field(default=None, validator=_opt_fallback)
    on_giveup: Fallback | None = attrs.field(default=None, validator=_opt_fallback)

    def is_empty(self) -> bool:
        """True when no fallback is set."""
        return not self.items()

    def items(self) -> list[tuple[str, Fallback]]:
        """``[(level, Fallback)]`` of the fallbacks that are set."""
        return [(f.name, getattr(self, f.name)) for f in attrs.fields(type(self))
                if getattr(self, f.name) is not None]

    def to_dict(self) -> dict[str, Any]:
        """The system-file form (see the module docstring)."""
        return {level: fb.to_dict() for level, fb in self.items()}

    @classmethod
    def from_dict(cls, data: Any, owner: str | None = None) -> ComponentFallbacks:
        """From the system-file form; bind with :meth:`bind` (BaseComponent does it)."""
        if data is None:
            return cls()
        if not isinstance(data, dict):
            raise FallbackError("fallbacks must be a mapping of level → fallback", got=data)
        names = {f.name for f in attrs.fields(cls)}
        unknown = set(data) - names
        if unknown:
            raise FallbackError(f"unknown fallback level(s) {sorted(unknown)}",
                                expected=sorted(names), got=sorted(unknown))
        return cls(**{k: Fallback.from_dict(v, owner) for k, v in data.items()
                      if v is not None})

    def bind(self, component: Any) -> None:
        """Resolve every reference against ``component`` (FallbackError if unknown)."""
        for _level, fb in self.items():
            fb.bind(component)


class TickResult(NamedTuple):
    """What one tick did: ``outcome`` with the fallback ``level`` and action ``index`` used.

    ``outcome`` is one of ``healthy``, ``no_fallback``, ``recovered``, ``failed``,
    ``done`` (an ``on_giveup`` action succeeded), ``exhausted``.
    """

    outcome: str
    level: str | None = None
    index: int | None = None


class _Progress:
    """Counters of one fallback: current action index and attempts made on it."""

    def __init__(self) -> None:
        self.index = 0
        self.attempts = 0
        self.total = 0


class FallbackRunner:
    """Runs a component's fallbacks against its Status.

    Args:
        fallbacks: the ComponentFallbacks.
        status: the component's Status (the runner listens to its changes).
        logger: optional rclpy-style logger (``.info/.warning/.error``).
        node: optional rclpy node; with it, :meth:`start` creates the tick timer.
        rate: ticks per second (``config.fallback_rate``) for the timer.
        callback_group: for the timer.
    """

    LEVEL_BY_STATUS = FALLBACK_BY_LEVEL

    def __init__(
        self,
        fallbacks: ComponentFallbacks | None,
        status: Status,
        logger: Any = None,
        node: Any = None,
        rate: float = 10.0,
        callback_group: Any = None,
    ) -> None:
        self.fallbacks = fallbacks or ComponentFallbacks()
        self.status = status
        self._log = logger
        self._node = node
        self._rate = rate
        self._group = callback_group
        self._timer: Any = None
        self._lock = threading.RLock()
        self._progress: dict[str, _Progress] = {}
        self.given_up = False
        self._exhausted = False
        self._reset_pending = False
        self._listener = self._on_status_change
        status.on_change(self._listener)

    # --- counters ------------------------------------------------------------------------
    def reset(self) -> None:
        """Forget every attempt and the given-up flag."""
        with self._lock:
            self._progress.clear()
            self.given_up = False
            self._exhausted = False
            self._reset_pending = False

    def set_fallbacks(self, fallbacks: ComponentFallbacks) -> None:
        """Use new fallbacks: counters reset, the timer re-armed if the status is failing."""
        with self._lock:
            self.fallbacks = fallbacks
            self.reset()
        self._on_status_change(self.status)

    def attempts(self, level: str) -> int:
        """Attempts made so far by the fallback ``level`` (e.g. ``on_component_fail``)."""
        p = self._progress.get(level)
        return p.total if p else 0

    # --- resolution ----------------------------------------------------------------------
    def _select(self) -> tuple[str, Fallback] | None:
        fbs = self.fallbacks
        if self.given_up:
            return ("on_giveup", fbs.on_giveup) if fbs.on_giveup is not None else None
        level = self.LEVEL_BY_STATUS.get(self.status.value)
        if level is not None and getattr(fbs, level) is not None:
            return level, getattr(fbs, level)
        if fbs.on_any_fail is not None:
            return "on_any_fail", fbs.on_any_fail
        return None

    def _attempt(self, level: str, fb: Fallback) -> TickResult | None:
        """One attempt of ``fb``; None when it has nothing left (exhausted)."""
        p = self._progress.setdefault(level, _Progress())
        per = fb.attempts_per_action()
        actions = fb.actions
        while p.index < len(actions) and per is not None and p.attempts >= per:
            p.index += 1
            p.attempts = 0
        if p.index >= len(actions):
            return None
        p.attempts += 1
        p.total += 1
        idx = p.index
        try:
            result = actions[idx]()
        except Exception as exc:  # noqa: BLE001 - a failed attempt, never a crash
            self._say("warning", f"fallback {level}[{idx}] raised {type(exc).__name__}: {exc}")
            result = False
        if result and level == "on_giveup":
            # giving up is final: a give-up action that succeeded is done (the next one
            # runs), and the failure stays reported until the component reports healthy
            self._say("info", f"fallback on_giveup[{idx}] done")
            p.index += 1
            p.attempts = 0
            if p.index >= len(actions):
                self._exhausted = True  # all done: the timer stops at the next tick
            return TickResult("done", level, idx)
        if result:
            self._say("info", f"fallback {level}[{idx}] recovered the component")
            self.status.set_healthy()
            return TickResult("recovered", level, idx)
        return TickResult("failed", level, idx)

    def tick(self) -> TickResult:
        """Make at most one attempt (see the module docstring for the rules)."""
        with self._lock:
            if self._reset_pending:
                self.reset()
            if self.status.is_healthy:
                if self._progress or self.given_up:
                    self.reset()
                return TickResult("healthy")
            if self._exhausted:
                return TickResult("exhausted", "on_giveup" if self.given_up else None)
            chosen = self._select()
            if chosen is None:
                if self.given_up:
                    self._exhausted = True
                    return TickResult("exhausted")
                return TickResult("no_fallback")
            level, fb = chosen
            res = self._attempt(level, fb)
            if res is not None:
                return res
            if level == "on_giveup":
                self._exhausted = True
                self._say("error", "on_giveup exhausted: no fallback left")
                return TickResult("exhausted", level)
            self.given_up = True
            self._say("error", f"fallback {level} exhausted: giving up")
            if self.fallbacks.on_giveup is None:
                self._exhausted = True
                return TickResult("exhausted", level)
            res = self._attempt("on_giveup", self.fallbacks.on_giveup)
            if res is None:
                self._exhausted = True
                return TickResult("exhausted", "on_giveup")
            return res

    # --- timer ---------------------------------------------------------------------------
    def start(self) -> None:
        """Create the (cancelled) tick timer; it runs while the status is a failure."""
        if self._node is None or self._timer is not None:
            return
        self._timer = self._node.create_timer(
            1.0 / self._rate, self._on_timer, callback_group=self._group
        )
        if self.status.is_healthy or self.fallbacks.is_empty():
            self._timer.cancel()

    def stop(self) -> None:
        """Destroy the tick timer."""
        if self._timer is not None and self._node is not None:
            self._node.destroy_timer(self._timer)
        self._timer = None

    def close(self) -> None:
        """Stop and detach from the Status."""
        self.stop()
        self.status.remove_listener(self._listener)

    @property
    def timer_running(self) -> bool:
        """True while the tick timer is armed."""
        return self._timer is not None and not self._timer.is_canceled()

    def _on_timer(self) -> None:
        res = self.tick()
        if res.outcome in ("healthy", "no_fallback", "exhausted") and self._timer is not None:
            self._timer.cancel()

    def _on_status_change(self, status: Status) -> None:
        if status.is_healthy:
            # never block here (the change may come from a thread holding the component's
            # transition lock while a tick waits for it): reset now or at the next tick
            if self._lock.acquire(blocking=False):
                try:
                    self.reset()
                finally:
                    self._lock.release()
            else:
                self._reset_pending = True
            if self._timer is not None:
                self._timer.cancel()
        elif self._timer is not None and not self.fallbacks.is_empty():
            if self._timer.is_canceled() and not self._exhausted:
                self._timer.reset()

    def _say(self, level: str, text: str) -> None:
        if self._log is not None:
            log_at(self._log, level, text)
