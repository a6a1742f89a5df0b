"""Action-server run type as upstream: one goal at a time, preemption, cancel, name."""

from __future__ import annotations

import threading
import time
from typing import Any

import pytest

from sugarcoat.core import BaseComponent

pytestmark = pytest.mark.ros


class SlowFib(BaseComponent):
    """Publishes feedback until preempted or cancelled (or 10 s)."""

    def main_action_callback(self, goal_handle: Any) -> Any:
        from test_msgs.action import Fibonacci

        end = time.monotonic() + 10.0
        seq = [0, 1]
        while time.monotonic() < end:
            if goal_handle.is_cancel_requested or self.goal_preempted(goal_handle):
                break
            if len(seq) <= goal_handle.request.order:
                seq.append(seq[-1] + seq[-2])
            fb = Fibonacci.Feedback()
            fb.sequence = seq[-3:]
            goal_handle.publish_feedback(fb)
            time.sleep(0.02)
        result = Fibonacci.Result()
        result.sequence = seq
        return result


class NoPreempt(SlowFib):
    preempt_running_goal = False


def _spin(ctx: Any, nodes: list[Any]) -> tuple[Any, threading.Thread, threading.Event]:
    from rclpy.executors import MultiThreadedExecutor

    ex = MultiThreadedExecutor(num_threads=4, context=ctx)
    for n in nodes:
        ex.add_node(n)
    stop = threading.Event()

    def run() -> None:
        while not stop.is_set() and ctx.ok():
            ex.spin_once(timeout_sec=0.05)

    t = threading.Thread(target=run, daemon=True)
    t.start()
    return ex, t, stop


def _wait(fut: Any, timeout: float = 10.0) -> Any:
    end = time.monotonic() + timeout
    while not fut.done() and time.monotonic() < end:
        time.sleep(0.01)
    assert fut.done()
    return fut.result()


@pytest.mark.parametrize("cls", [SlowFib, NoPreempt])
def test_goal_policy_preempt_cancel_and_name(cls: type, ros_context) -> None:
    import rclpy
    from action_msgs.msg import GoalStatus
    from rclpy.action import ActionClient
    from rclpy.callback_groups import ReentrantCallbackGroup
    from test_msgs.action import Fibonacci

    name = f"/custom_{cls.__name__.lower()}"
    comp = cls(f"act_{cls.__name__.lower()}", main_action_type=Fibonacci,
               run_type="action_server", main_action_name=name,
               callback_group=ReentrantCallbackGroup(), context=ros_context)
    other = rclpy.create_node(f"act_client_{cls.__name__.lower()}", context=ros_context)
    client = ActionClient(other, Fibonacci, name)
    ex, thread, stop = _spin(ros_context, [comp, other])
    try:
        comp.trigger_configure()
        comp.trigger_activate()
        assert client.wait_for_server(timeout_sec=10)
        feedback: list[Any] = []
        goal = Fibonacci.Goal()
        goal.order = 50
        first = _wait(client.send_goal_async(goal, feedback_callback=feedback.append))
        assert first.accepted
        end = time.monotonic() + 10
        while not feedback and time.monotonic() < end:
            time.sleep(0.01)
        assert feedback  # feedback published while it runs
        second = _wait(client.send_goal_async(goal))
        if cls is SlowFib:  # the new goal preempts the running one
            assert second.accepted
            assert _wait(first.get_result_async()).status == GoalStatus.STATUS_ABORTED
            _wait(second.cancel_goal_async())  # cancel honoured by the loop
            assert _wait(second.get_result_async()).status == GoalStatus.STATUS_CANCELED
        else:  # one goal at a time: the second is rejected, the first goes on
            assert not second.accepted
            _wait(first.cancel_goal_async())
            assert _wait(first.get_result_async()).status == GoalStatus.STATUS_CANCELED
        comp.trigger_deactivate()
    finally:
        client.destroy()
        stop.set()
        thread.join(timeout=5)
        ex.shutdown(timeout_sec=1.0)
        comp.destroy_node()
        other.destroy_node()
