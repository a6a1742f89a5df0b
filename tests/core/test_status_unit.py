"""Status without ROS: levels, sources, change notification, message."""

from __future__ import annotations

from sugarcoat_interfaces.msg import ComponentStatus

from sugarcoat.core.status import Status


def test_levels_and_message() -> None:
    seen: list[int] = []
    s = Status(lambda: 3)
    s.on_change(lambda st: seen.append(st.value))
    assert s.is_healthy and not s.is_failure
    s.set_fail_algorithm(["planner"], msg="diverged")
    assert s.is_algorithm_fail and s.name == "algorithm_fail"
    m = s.to_msg()
    assert (m.status, list(m.src_algorithms), m.msg, m.lifecycle_state) == (
        ComponentStatus.FAILURE_ALGORITHM_LEVEL, ["planner"], "diverged", 3)
    s.set_fail_algorithm(["planner"], msg="diverged")  # same: no change notified
    s.set_fail_component(["driver"])
    assert s.is_component_fail and list(s.to_msg().src_components) == ["driver"]
    s.set_fail_system(["/scan"])
    assert s.is_system_fail and list(s.to_msg().src_topics) == ["/scan"]
    s.set_failure()
    assert s.is_general_fail
    s.set_healthy()
    assert s.is_healthy and list(s.to_msg().src_topics) == []
    assert seen == [1, 2, 3, 4, 0]


def test_listener_removal() -> None:
    seen: list[int] = []
    s = Status()

    def fn(st: Status) -> None:
        seen.append(st.value)

    s.on_change(fn)
    s.set_failure()
    s.remove_listener(fn)
    s.set_healthy()
    assert seen == [4]
