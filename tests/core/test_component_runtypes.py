"""Run types on real rclpy: timed, event, server (Trigger), action server (Fibonacci)."""

from __future__ import annotations

import threading
import time
from typing import Any

import pytest

from sugarcoat.core.component import BaseComponent
from sugarcoat.core.run_types import ComponentRunType, snake_case
from sugarcoat.errors import ComponentError
from tests.core.component_harness import Spinner, call_service, wait_for

pytestmark = pytest.mark.ros


class Counting(BaseComponent):
    def __init__(self, *a: Any, **kw: Any) -> None:
        super().__init__(*a, **kw)
        self.steps: list[float] = []

    def _execution_step(self) -> None:
        self.steps.append(time.monotonic())


def test_snake_case() -> None:
    assert snake_case("SetMap") == "set_map"
    assert snake_case("Trigger") == "trigger"
    assert snake_case("Fibonacci") == "fibonacci"
    assert snake_case("GetURLFast") == "get_url_fast"
    with pytest.raises(ComponentError):
        ComponentRunType.from_value("sometimes")


def test_timed_runs_at_loop_rate_only_while_active(ros_context) -> None:
    comp = Counting("timed_comp", config={"loop_rate": 50.0}, context=ros_context)
    with Spinner(ros_context, comp):
        comp.trigger_configure()
        time.sleep(0.2)
        assert comp.steps == []  # inactive: no steps
        comp.trigger_activate()
        assert wait_for(lambda: len(comp.steps) >= 26, 3.0)
        span = comp.steps[25] - comp.steps[0]
        assert 0.35 < span < 1.0, span  # 25 periods of 20 ms
        comp.trigger_deactivate()
        n = len(comp.steps)
        time.sleep(0.2)
        assert len(comp.steps) == n


def test_event_steps_on_each_input_message(ros_context) -> None:
    import rclpy
    from std_msgs.msg import Float32

    from sugarcoat.io.topic import Topic

    comp = Counting("event_comp", inputs=[Topic(name="/ev_in", msg_type="Float32")],
                    run_type="event", context=ros_context)
    other = rclpy.create_node("ev_pub", context=ros_context)
    pub = other.create_publisher(Float32, "/ev_in", 10)
    with Spinner(ros_context, comp, other):
        comp.trigger_configure()
        assert wait_for(lambda: pub.get_subscription_count() > 0, 5)
        pub.publish(Float32(data=1.0))
        time.sleep(0.2)
        assert comp.steps == []  # not active yet
        comp.trigger_activate()
        for i in range(5):
            pub.publish(Float32(data=float(i)))
        assert wait_for(lambda: len(comp.steps) == 5, 3)
        assert comp.triggering_topic == "/ev_in"
        assert comp.callbacks["/ev_in"].msg.data == 4.0


class TriggerServer(BaseComponent):
    def main_service_callback(self, request: Any, response: Any) -> Any:
        if getattr(self, "explode", False):
            raise RuntimeError("server exploded")
        response.success, response.message = True, f"served by {self.get_name()}"
        return response


def test_server_run_type(ros_context) -> None:
    import rclpy
    from std_srvs.srv import Trigger

    comp = TriggerServer("srv_comp", main_srv_type=Trigger, run_type="server",
                         context=ros_context)
    other = rclpy.create_node("srv_client", context=ros_context)
    cli = other.create_client(Trigger, "/srv_comp/trigger")
    with Spinner(ros_context, comp, other):
        comp.trigger_configure()
        assert not cli.wait_for_service(timeout_sec=0.3)  # only served while active
        comp.trigger_activate()
        r = call_service(cli, Trigger.Request())
        assert r.success and r.message == "served by srv_comp"
        comp.explode = True
        r = call_service(cli, Trigger.Request())  # answered with the default response
        assert not r.success
        assert comp.health_status.is_component_fail
        assert "server exploded" in comp.health_status.message


def test_server_needs_srv_type(ros_context) -> None:
    comp = TriggerServer("srv_missing", run_type="server", context=ros_context)
    try:
        comp.trigger_configure()
        assert comp.trigger_activate().name == "FAILURE"
        assert comp.lifecycle_state == "inactive"
    finally:
        comp.destroy_node()


class FibServer(BaseComponent):
    def main_action_callback(self, goal_handle: Any) -> Any:
        from test_msgs.action import Fibonacci

        seq = [0, 1]
        for _ in range(goal_handle.request.order - 1):
            seq.append(seq[-1] + seq[-2])
            fb = Fibonacci.Feedback()
            fb.sequence = seq
            goal_handle.publish_feedback(fb)
        goal_handle.succeed()
        result = Fibonacci.Result()
        result.sequence = seq
        return result


def test_action_server_run_type(ros_context) -> None:
    import rclpy
    from rclpy.action import ActionClient
    from test_msgs.action import Fibonacci

    comp = FibServer("act_comp", main_action_type=Fibonacci, run_type="action_server",
                     context=ros_context)
    other = rclpy.create_node("act_client", context=ros_context)
    client = ActionClient(other, Fibonacci, "/act_comp/fibonacci")
    with Spinner(ros_context, comp, other):
        comp.trigger_configure()
        comp.trigger_activate()
        assert client.wait_for_server(timeout_sec=5)
        feedback: list[Any] = []
        done = threading.Event()
        result: dict[str, Any] = {}

        def on_goal(fut: Any) -> None:
            gh = fut.result()
            assert gh.accepted
            gh.get_result_async().add_done_callback(
                lambda f: (result.update(r=f.result().result), done.set()))

        goal = Fibonacci.Goal()
        goal.order = 6
        client.send_goal_async(goal, feedback_callback=feedback.append).add_done_callback(
            on_goal)
        assert done.wait(5)
        assert list(result["r"].sequence) == [0, 1, 1, 2, 3, 5, 8]
        assert feedback
        comp.trigger_deactivate()
        client.destroy()


class Exploding(Counting):
    def _execution_step(self) -> None:
        super()._execution_step()
        raise ValueError("bad input")


def test_exception_in_event_step_sets_failure_and_spin_goes_on(ros_context) -> None:
    import rclpy
    from std_msgs.msg import Float32

    from sugarcoat.io.topic import Topic

    comp = Exploding("boom_comp", inputs=[Topic(name="/boom_in", msg_type="Float32")],
                     run_type="event", context=ros_context)
    other = rclpy.create_node("boom_pub", context=ros_context)
    pub = other.create_publisher(Float32, "/boom_in", 10)
    with Spinner(ros_context, comp, other):
        assert comp.start()
        assert wait_for(lambda: pub.get_subscription_count() > 0, 5)
        pub.publish(Float32(data=1.0))
        assert wait_for(lambda: comp.health_status.is_component_fail, 3)
        assert "input /boom_in: ValueError: bad input" == comp.health_status.message
        pub.publish(Float32(data=2.0))
        assert wait_for(lambda: len(comp.steps) == 2, 3)  # still processing messages
        assert comp.callbacks["/boom_in"].msg.data == 2.0
