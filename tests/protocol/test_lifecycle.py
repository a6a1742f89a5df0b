"""The lifecycle vocabulary and the start/stop/restart planner (pure: no ROS)."""

from __future__ import annotations

import pytest

from sugarcoat.protocol.lifecycle import (
    GOALS,
    STATE_LABELS,
    TRANSITION_GOAL,
    TRANSITION_START,
    WAIT,
    execute,
    plan,
    state_label,
)

# state, goal -> the plan (None: cannot be reached)
PLANS = [
    ("unconfigured", "start", ("configure", "activate")),
    ("inactive", "start", ("activate",)),
    ("active", "start", ()),
    ("finalized", "start", None),
    ("unknown", "start", ("activate",)),
    ("activating", "start", ("activate",)),
    ("unconfigured", "stop", ()),
    ("inactive", "stop", ()),
    ("active", "stop", ("deactivate",)),
    ("finalized", "stop", ()),
    ("unknown", "stop", ()),
    ("unconfigured", "restart", (WAIT, "configure", "activate")),
    ("inactive", "restart", (WAIT, "activate")),
    ("active", "restart", ("deactivate", WAIT, "activate")),
    ("finalized", "restart", None),
    ("unknown", "restart", (WAIT, "activate")),
]


@pytest.mark.parametrize(("state", "goal", "steps"), PLANS)
def test_plan_table(state: str, goal: str, steps: tuple[str, ...] | None) -> None:
    assert plan(state, goal) == steps


def test_every_state_and_goal_is_planned() -> None:
    assert {(s, g) for s, g, _ in PLANS} >= {
        (s, g) for s in ("unconfigured", "inactive", "active", "finalized", "unknown")
        for g in GOALS}


def test_unknown_goal_is_refused() -> None:
    with pytest.raises(ValueError, match="unknown lifecycle goal 'pause'"):
        plan("active", "pause")


@pytest.mark.parametrize(("state", "goal", "steps"), [p for p in PLANS if p[2]])
def test_each_planned_transition_leaves_the_state_it_is_run_from(
        state: str, goal: str, steps: tuple[str, ...]) -> None:
    current = state
    for step in steps:
        if step == WAIT:
            continue
        if current in TRANSITION_START:  # known primary state: the step must be legal
            assert TRANSITION_START[step] == current, (state, goal, step)
        current = TRANSITION_GOAL[step]
    assert current == ("inactive" if goal == "stop" else "active")


class Machine:
    """A fake component: legal transitions only, every call recorded."""

    def __init__(self, state: str, refuse: str = "") -> None:
        self.state = state
        self.refuse = refuse
        self.log: list[str] = []

    def transition(self, label: str) -> bool:
        self.log.append(label)
        if label == self.refuse or TRANSITION_START.get(label) != self.state:
            return False
        self.state = TRANSITION_GOAL[label]
        return True


# start state, goal, refused transition -> result, calls, end state
RUNS = [
    ("unconfigured", "start", "", True, ["configure", "activate"], "active"),
    ("unconfigured", "start", "configure", False, ["configure"], "unconfigured"),
    ("active", "start", "", True, [], "active"),
    ("finalized", "start", "", False, [], "finalized"),
    ("active", "stop", "", True, ["deactivate"], "inactive"),
    ("inactive", "stop", "", True, [], "inactive"),
    ("active", "restart", "", True, ["deactivate", "wait", "activate"], "active"),
    ("active", "restart", "deactivate", False, ["deactivate"], "active"),
    ("inactive", "restart", "", True, ["wait", "activate"], "active"),
    ("unconfigured", "restart", "", True, ["wait", "configure", "activate"], "active"),
]


@pytest.mark.parametrize(("start", "goal", "refuse", "ok", "calls", "end"), RUNS)
def test_execute_table(start: str, goal: str, refuse: str, ok: bool, calls: list[str],
                       end: str) -> None:
    m = Machine(start, refuse)
    assert execute(goal, lambda: m.state, m.transition, lambda: m.log.append("wait") or False) \
        is ok
    assert m.log == calls
    assert m.state == end


def test_an_interrupted_wait_does_not_activate() -> None:
    m = Machine("active")
    assert execute("restart", lambda: m.state, m.transition, lambda: True) is False
    assert (m.log, m.state) == (["deactivate"], "inactive")


def test_after_the_wait_the_plan_starts_from_the_state_then() -> None:
    m = Machine("active")

    def wait() -> bool:
        m.state = "active"  # someone started it meanwhile: nothing left to do
        return False

    assert execute("restart", lambda: m.state, m.transition, wait) is True
    assert m.log == ["deactivate"]


@pytest.mark.parametrize(("sid", "label", "primary"), [
    (None, "unknown", "unknown"), (0, "unknown", "unknown"), (1, "unconfigured", "unconfigured"),
    (2, "inactive", "inactive"), (3, "active", "active"), (4, "finalized", "finalized"),
    (13, "activating", "unknown"), (99, "unknown", "unknown"),
])
def test_state_label_table(sid: int | None, label: str, primary: str) -> None:
    assert state_label(sid) == label
    assert state_label(sid, primary_only=True) == primary


def test_labels_match_lifecycle_msgs() -> None:
    """The table agrees with the ROS message constants (the one place ROS is consulted)."""
    state = pytest.importorskip("lifecycle_msgs.msg").State
    for name in dir(state):
        if name.startswith(("PRIMARY_STATE_", "TRANSITION_STATE_")):
            label = name.split("_STATE_", 1)[1].lower()
            assert STATE_LABELS[getattr(state, name)] == label, name


def test_transient_states() -> None:
    from sugarcoat.protocol.lifecycle import TRANSIENT_STATES, TRANSITION_THROUGH, TRANSITIONS

    assert TRANSIENT_STATES == {"configuring", "cleaningup", "shuttingdown", "activating",
                                "deactivating", "errorprocessing"}
    assert set(TRANSITION_THROUGH) == set(TRANSITIONS)
    assert set(TRANSITION_THROUGH.values()) < TRANSIENT_STATES
