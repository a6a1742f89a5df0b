"""Lifecycle states, transitions, and the one start/stop/restart planner.

The ROS 2 managed-node vocabulary as plain data: the ``lifecycle_msgs/State`` ids and their
labels, the ``lifecycle_msgs/Transition`` ids by label, the state each transition starts
from and ends in, and :func:`plan`, which turns *(current state, goal)* into the transitions
that reach the goal. Every layer that starts, stops or restarts a component (a component's
own actions, the system actions, both launcher backends) asks :func:`plan` and runs the
steps with :func:`execute`; none re-derives the rules.

Example:
    >>> plan("unconfigured", "start")
    ('configure', 'activate')
    >>> plan("active", "restart")
    ('deactivate', 'wait', 'activate')
    >>> plan("finalized", "start") is None
    True
"""

from __future__ import annotations

from collections.abc import Callable

__all__ = [
    "GOALS",
    "PRIMARY_STATES",
    "SHUTDOWN_FROM",
    "STATE_LABELS",
    "TRANSITIONS",
    "TRANSITION_GOAL",
    "TRANSITION_IDS",
    "TRANSITION_START",
    "TRANSITION_THROUGH",
    "TRANSIENT_STATES",
    "UNKNOWN",
    "WAIT",
    "execute",
    "plan",
    "state_label",
]

UNKNOWN = "unknown"
"""The label of a state nobody reported (``lifecycle_msgs/State`` id 0)."""

STATE_LABELS: dict[int, str] = {
    0: UNKNOWN,
    1: "unconfigured",
    2: "inactive",
    3: "active",
    4: "finalized",
    10: "configuring",
    11: "cleaningup",
    12: "shuttingdown",
    13: "activating",
    14: "deactivating",
    15: "errorprocessing",
}
"""``lifecycle_msgs/State`` id → label (primary and transition states, as rclpy names them)."""

PRIMARY_STATES: frozenset[str] = frozenset({"unconfigured", "inactive", "active", "finalized"})
"""The four primary states; the others are transient (``configuring``...) or unknown."""

TRANSIENT_STATES: frozenset[str] = frozenset(STATE_LABELS.values()) - PRIMARY_STATES - {UNKNOWN}
"""The states a component is in while a transition runs (or its error is processed)."""

TRANSITION_IDS: dict[str, int] = {"configure": 1, "cleanup": 2, "activate": 3, "deactivate": 4}
"""``lifecycle_msgs/Transition`` id of each generic transition (shutdown: see below)."""

SHUTDOWN_FROM: dict[str, int] = {"unconfigured": 5, "inactive": 6, "active": 7}
"""The shutdown transition's id depends on the primary state it leaves."""

TRANSITIONS: tuple[str, ...] = (*TRANSITION_IDS, "shutdown")
"""Every transition label a driver accepts."""

TRANSITION_START: dict[str, str] = {
    "configure": "unconfigured",
    "cleanup": "inactive",
    "activate": "inactive",
    "deactivate": "active",
}
"""The state a (non-shutdown) transition leaves."""

TRANSITION_GOAL: dict[str, str] = {
    "configure": "inactive",
    "cleanup": "unconfigured",
    "activate": "active",
    "deactivate": "inactive",
    "shutdown": "finalized",
}
"""The state a successful transition ends in."""

TRANSITION_THROUGH: dict[str, str] = {
    "configure": "configuring",
    "cleanup": "cleaningup",
    "activate": "activating",
    "deactivate": "deactivating",
    "shutdown": "shuttingdown",
}
"""The transient state a transition runs in."""

GOALS: tuple[str, ...] = ("start", "stop", "restart")
"""What a caller may ask of a component's lifecycle."""

WAIT = "wait"
"""The step of a restart plan between stopping and starting (a restart's ``wait_time``)."""


def state_label(state_id: int | None, *, primary_only: bool = False) -> str:
    """The label of a ``lifecycle_msgs/State`` id (``unknown`` for None or an unknown id).

    Args:
        state_id: the id (as published in ``ComponentStatus.lifecycle_state``).
        primary_only: map the transient states (``configuring``...) to ``unknown`` too.
    """
    label = STATE_LABELS.get(int(state_id or 0), UNKNOWN)
    if primary_only and label not in PRIMARY_STATES:
        return UNKNOWN
    return label


def _start_steps(state: str) -> tuple[str, ...] | None:
    if state == "active":
        return ()
    if state == "unconfigured":
        return ("configure", "activate")
    if state == "finalized":
        return None
    # inactive, or unknown / transient: activating is the last step; the component refuses
    # it when it is not possible (its answer, not our guess, decides)
    return ("activate",)


def plan(state: str, goal: str) -> tuple[str, ...] | None:
    """The transitions that take a component from ``state`` to ``goal``.

    - ``start``: to ``active`` (``configure`` first from ``unconfigured``); from an unknown
      or transient state the plan is ``activate`` alone (the component's answer decides).
    - ``stop``: ``deactivate`` from ``active``; nothing to do from any other state.
    - ``restart``: the stop steps, then :data:`WAIT`, then the start steps from the state
      the stop steps end in (:func:`execute` plans those again after the wait).

    Args:
        state: a label of :data:`STATE_LABELS`.
        goal: one of :data:`GOALS`.

    Returns:
        The steps (transition labels and :data:`WAIT`), ``()`` when already there, or None
        when the goal cannot be reached (a ``finalized`` component never comes back).

    Raises:
        ValueError: ``goal`` is not one of :data:`GOALS`.
    """
    if goal not in GOALS:
        raise ValueError(f"unknown lifecycle goal {goal!r} (expected one of {', '.join(GOALS)})")
    if state == "finalized":
        return () if goal == "stop" else None
    if goal == "start":
        return _start_steps(state)
    down: tuple[str, ...] = ("deactivate",) if state == "active" else ()
    if goal == "stop":
        return down
    up = _start_steps(TRANSITION_GOAL["deactivate"] if down else state)
    return None if up is None else (*down, WAIT, *up)


def execute(
    goal: str,
    current: Callable[[], str],
    transition: Callable[[str], bool],
    wait: Callable[[], bool] | None = None,
) -> bool:
    """Run :func:`plan` for ``goal`` with the caller's means.

    Args:
        goal: one of :data:`GOALS`.
        current: the component's state now (asked once at the start and again after the
            wait, so whatever happened during the wait is taken into account).
        transition: run one transition by label; False stops the plan (it may also raise).
        wait: run a restart's wait; True means it was interrupted (the plan ends there,
            not activating). None: no wait.

    Returns:
        True when every step succeeded (or nothing was to be done).
    """
    steps = plan(current(), goal)
    if steps is None:
        return False
    for step in steps:
        if step != WAIT:
            if not transition(step):
                return False
            continue
        if wait is not None and wait():
            return False
        rest = plan(current(), "start")
        if rest is None:
            return False
        return all(transition(s) for s in rest)
    return True
