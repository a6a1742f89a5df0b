"""The action-server run type's goal policy (upstream's behaviour).

* one goal executes at a time; a new goal **preempts** the running one (the running goal
  is marked preempted: ``component.goal_preempted(goal_handle)`` turns True and its
  ``main_action_callback`` is expected to return; it then ends *aborted*) — or, with the
  class attribute ``preempt_running_goal = False``, a goal arriving while one runs is
  rejected;
* cancel requests are accepted; ``goal_handle.is_cancel_requested`` (or
  ``component.goal_preempted``) tells the loop to stop, and a goal that returns after a
  cancel request ends *canceled*;
* the server name is ``main_action_name`` (constructor keyword) if given, else
  ``<node>/<snake_case action type>``; likewise ``main_srv_name`` for the server run type.
"""

from __future__ import annotations

import threading
from typing import Any

__all__ = ["GoalPolicy"]


class GoalPolicy:
    """Goal/cancel callbacks and the preemption state of one action-server component."""

    def __init__(self, component: Any) -> None:
        self._c = component
        self._lock = threading.Lock()
        self._running: Any = None
        self._preempted: set[int] = set()

    def on_goal(self, _goal_request: Any) -> Any:
        from rclpy.action import GoalResponse

        with self._lock:
            busy = self._running is not None
        if busy and not getattr(self._c, "preempt_running_goal", True):
            return GoalResponse.REJECT
        return GoalResponse.ACCEPT

    def on_cancel(self, _cancel_request: Any) -> Any:
        from rclpy.action import CancelResponse

        return CancelResponse.ACCEPT

    def on_accepted(self, goal_handle: Any) -> None:
        with self._lock:
            if self._running is not None:
                self._preempted.add(id(self._running))
        goal_handle.execute()

    def preempted(self, goal_handle: Any) -> bool:
        """True when a newer goal preempted ``goal_handle``."""
        with self._lock:
            return id(goal_handle) in self._preempted

    def execute(self, goal_handle: Any, run: Any) -> Any:
        """Run ``run(goal_handle)`` as the one executing goal; end the goal right."""
        with self._lock:
            self._running = goal_handle
        try:
            result = run(goal_handle)
        finally:
            with self._lock:
                preempted = id(goal_handle) in self._preempted
                self._preempted.discard(id(goal_handle))
                if self._running is goal_handle:
                    self._running = None
        if goal_handle.is_active:
            if preempted:
                goal_handle.abort()
            elif goal_handle.is_cancel_requested:
                goal_handle.canceled()
        return result
