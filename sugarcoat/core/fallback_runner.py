"""FallbackRunner: runs a component's :mod:`~sugarcoat.core.fallbacks` against its Status.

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

**System actions run off the executor thread.** The timer's callback runs on the
component's executor, and a system action (``start``/``stop``/``restart``/``set_param(s)``/
``reconfigure`` of any component, ``component.method``, ``call_service``...) waits for a
service reply that this same thread would have to process: run inline it could only time
out. So with a node, an attempt of a system action (:func:`needs_worker`) runs in a worker
thread: the tick that starts it returns ``running``, the ticks while it runs return
``running`` and start nothing (one attempt at a time), and its result is applied by the
worker as an inline result is (recovered / failed / done, giving up), so the counters,
the order and the wait between attempts are those above. An attempt still running after
:data:`ATTEMPT_TIMEOUT_S` counts as failed (the thread is left to end by its own timeouts;
nothing else starts until it does). The component's own actions (``MethodRef``: a bare
``restart``, ``fix``...) run inline, on the executor thread, as before.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from typing import Any, NamedTuple

from sugarcoat.logs import log_at
from sugarcoat.protocol.health import FALLBACK_BY_LEVEL

from .fallbacks import ComponentFallbacks, Fallback, MethodRef, SpecRef
from .status import Status

__all__ = ["ATTEMPT_TIMEOUT_S", "FallbackRunner", "TickResult", "needs_worker"]

#: an attempt run in a worker thread that has not ended after this long counts as failed
ATTEMPT_TIMEOUT_S = 60.0


def needs_worker(action: Callable[[], Any]) -> bool:
    """True for a system action (it may wait for a ROS reply: never on the executor)."""
    if isinstance(action, SpecRef):
        return True
    if isinstance(action, MethodRef):
        return False
    return bool(getattr(action, "is_system_action", False))


class TickResult(NamedTuple):
    """What one tick did: ``outcome`` with the fallback ``level`` and action ``index`` used.

    ``outcome`` is one of ``healthy``, ``no_fallback``, ``recovered``, ``failed``,
    ``done`` (an ``on_giveup`` action succeeded), ``exhausted``, ``running`` (an attempt
    runs in a worker thread: see the module docstring).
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


class _InFlight:
    """An attempt running in a worker thread."""

    def __init__(self, level: str, index: int, generation: int) -> None:
        self.level = level
        self.index = index
        self.generation = generation
        self.started = time.monotonic()
        self.done = threading.Event()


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
        self._inflight: _InFlight | None = None
        self._generation = 0  # bumped by reset: a worker's late result is then dropped
        self._listener = self._on_status_change
        status.on_change(self._listener)

    # --- counters ------------------------------------------------------------------------
    def reset(self) -> None:
        """Forget every attempt and the given-up flag."""
        with self._lock:
            self._progress.clear()
            self._generation += 1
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
        if self._node is not None and needs_worker(actions[idx]):
            return self._launch(level, idx, actions[idx], len(actions))
        return self._outcome(level, idx, len(actions), self._call(level, idx, actions[idx]))

    def _call(self, level: str, idx: int, action: Callable[[], Any]) -> Any:
        try:
            return action()
        except Exception as exc:  # noqa: BLE001 - a failed attempt, never a crash
            self._say("warning", f"fallback {level}[{idx}] raised {type(exc).__name__}: {exc}")
            return False

    def _launch(self, level: str, idx: int, action: Callable[[], Any], count: int
                ) -> TickResult:
        """Run one attempt in a worker thread; its result is applied when it ends."""
        flight = _InFlight(level, idx, self._generation)
        self._inflight = flight

        def work() -> None:
            result = self._call(level, idx, action)
            with self._lock:
                if self._inflight is flight:
                    self._inflight = None
                    if flight.generation == self._generation and not self.status.is_healthy:
                        self._outcome(level, idx, count, result)
                flight.done.set()

        threading.Thread(target=work, name=f"fallback-{id(self):x}-{level}", daemon=True).start()
        return TickResult("running", level, idx)

    def _running(self) -> TickResult | None:
        """``running`` while a worker's attempt runs; a late one counts as failed."""
        flight = self._inflight
        if flight is None:
            return None
        if time.monotonic() - flight.started < ATTEMPT_TIMEOUT_S:
            return TickResult("running", flight.level, flight.index)
        self._inflight = None  # its result, if it ever comes, is dropped
        self._say("warning", f"fallback {flight.level}[{flight.index}] did not end within "
                  f"{ATTEMPT_TIMEOUT_S:g} s: a failed attempt")
        return TickResult("failed", flight.level, flight.index)

    @property
    def attempt_running(self) -> bool:
        """True while an attempt runs in a worker thread."""
        return self._inflight is not None

    def _outcome(self, level: str, idx: int, count: int, result: Any) -> TickResult:
        """Apply the ``result`` of attempt ``idx`` (of ``count`` actions) of ``level``."""
        p = self._progress.setdefault(level, _Progress())
        if result and level == "on_giveup":
            # giving up is final: a give-up action that succeeded is done (the next one
            # runs), and the failure stays reported until the component reports healthy
            self._say("info", f"fallback on_giveup[{idx}] done")
            p.index += 1
            p.attempts = 0
            if p.index >= count:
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
            running = self._running()
            if running is not None:
                return running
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
        """Stop and detach from the Status (a worker's attempt still running is dropped)."""
        self.stop()
        self.status.remove_listener(self._listener)
        with self._lock:
            self._generation += 1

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
