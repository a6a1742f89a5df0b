"""The Monitor on real rclpy: status, component services, events with system actions."""

from __future__ import annotations

import json
import time

import pytest
from lifecycle_msgs.msg import State
from rclpy.lifecycle import LifecycleNode, TransitionCallbackReturn
from std_msgs.msg import Float32, String
from sugarcoat_interfaces.msg import ComponentStatus
from sugarcoat_interfaces.srv import ExecuteMethod

from sugarcoat import actions
from sugarcoat.core.action import Action
from sugarcoat.core.event import Event
from sugarcoat.core.monitor import STATUS_QOS, Monitor
from sugarcoat.errors import ActionError
from sugarcoat.io.topic import Topic
from sugarcoat.protocol.events import InternalEvent, InternalEventQueue
from tests.core.test_event_watcher import RosHarness, wait_until

pytestmark = pytest.mark.ros


@pytest.fixture
def ros(ros_context):
    h = RosHarness(ros_context)
    yield h
    h.close()


class Lc(LifecycleNode):
    """A raw rclpy lifecycle node standing in for a component."""

    def on_configure(self, state):  # noqa: D102
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state):  # noqa: D102
        return TransitionCallbackReturn.SUCCESS

    def on_deactivate(self, state):  # noqa: D102
        return TransitionCallbackReturn.SUCCESS


def lc_state(node: LifecycleNode) -> int:
    from sugarcoat.core.rclpy_adapter import current_state

    return current_state(node)[0]


def serve_execute(node, replies):
    """An ExecuteMethod server answering from ``replies[name]`` and recording calls."""
    calls = []

    def handle(req, res):
        calls.append((req.name, json.loads(req.kwargs_json or "{}")))
        if req.name not in replies:
            res.success, res.error_msg = False, f"does not have a method {req.name!r}"
        else:
            res.success, res.response_json = True, json.dumps(replies[req.name])
        return res

    node.create_service(ExecuteMethod, f"{node.get_name()}/execute_method", handle)
    return calls


def test_status_is_followed_with_hook_and_staleness(ros):
    mon = ros.add(Monitor("mon_status", components_names=["comp_a", "comp_b"],
                          context=ros.context))
    seen = []
    mon.on_status(lambda name, st: seen.append((name, st.health, st.lifecycle_label)))
    src = ros.node("status_src")
    pub = ros.publisher(src, Topic("/comp_a/status", ComponentStatus))
    msg = ComponentStatus(status=2, msg="broken", lifecycle_state=State.PRIMARY_STATE_ACTIVE,
                          src_components=["x"])
    pub.publish(msg)
    assert mon.wait_for_status("comp_a", lambda s: s.count >= 1, timeout=5)
    st = mon.component_status["comp_a"]
    assert (st.health, st.lifecycle_label, st.src_components) == (2, "active", ["x"])
    assert not st.is_healthy and st.age() < 5
    assert seen == [("comp_a", 2, "active")]
    assert mon.stale_components(10.0) == ["comp_b"]  # never heard of
    assert STATUS_QOS.depth == 10


def test_call_component_action_and_failures(ros):
    mon = ros.add(Monitor("mon_exec", components_names=["comp_x"], context=ros.context))
    comp = ros.node("comp_x")
    calls = serve_execute(comp, {"halt": True, "speed": {"v": 1.5}})
    assert mon.call_component_action("comp_x", "halt", timeout=5) is True
    assert mon.call_component_action("comp_x", "speed", {"k": 2}, timeout=5) == {"v": 1.5}
    assert calls == [("halt", {}), ("speed", {"k": 2})]
    with pytest.raises(ActionError, match="does not have a method"):
        mon.call_component_action("comp_x", "nope", timeout=5)
    t0 = time.monotonic()
    with pytest.raises(ActionError, match="not available"):
        mon.call_component_action("ghost", "halt", timeout=0.3)
    assert time.monotonic() - t0 < 2.0


def test_lifecycle_change_and_get_state(ros):
    comp = ros.add(Lc("comp_lc", context=ros.context))
    mon = ros.add(Monitor("mon_lc", components_names=["comp_lc"], context=ros.context))
    assert mon.get_state("comp_lc", timeout=5) == "unconfigured"
    assert mon.change_state("comp_lc", "configure", timeout=5)
    assert mon.change_state("comp_lc", "activate", timeout=5)
    assert lc_state(comp) == State.PRIMARY_STATE_ACTIVE
    assert mon.get_state("comp_lc") == "active"
    fut = mon.change_state_async("comp_lc", 4)  # deactivate
    assert wait_until(fut.done) and fut.result().success
    assert lc_state(comp) == State.PRIMARY_STATE_INACTIVE


def test_event_with_system_actions_runs_in_the_monitor(ros):
    battery, alerts = Topic("/m_battery", "Float32"), Topic("/m_alerts", "String")
    low = Event(battery.msg.data < 20, on_change=True, name="low_battery")
    mon = ros.add(Monitor(
        "mon_events", context=ros.context,
        events_actions={low: [actions.publish_message(alerts, {"data": "low ${m_battery.data}"}),
                              actions.log("battery at ${/m_battery.data}", level="warn")]}))
    src = ros.node("m_src")
    got = []
    src.create_subscription(String, "/m_alerts", lambda m: got.append(m.data), 10)
    pub = ros.publisher(src, battery)
    assert wait_until(lambda: mon.action_context.publisher(alerts).get_subscription_count() > 0)
    pub.publish(Float32(data=50.0))
    pub.publish(Float32(data=12.5))
    assert wait_until(lambda: len(got) == 1)
    assert got == ["low 12.5"]
    assert mon.trace.wait_for(1, timeout=5)
    rec = mon.trace.records("low_battery")[0]
    assert rec.ok and rec.owner == "mon_events" and rec.values == {"/m_battery.data": 12.5}
    assert [a.action for a in rec.actions] == ["publish_message", "log"]
    assert mon.events == [low]
    assert [s for s in mon.subscriptions if s.topic_name == "/m_battery"].__len__() == 1


def test_lifecycle_requests_go_to_the_internal_event_queue(ros):
    q = InternalEventQueue()
    trig = Topic("/m_trig", "Float32")
    ev = Event(trig, name="kick")
    mon = ros.add(Monitor("mon_q", components_names=["driver"], internal_events=q,
                          context=ros.context,
                          events_actions={ev: [actions.restart("driver"), actions.stop("driver"),
                                               actions.start("driver")]}))
    src = ros.node("q_src")
    ros.publisher(src, trig).publish(Float32(data=1.0))
    got = [q.get(timeout=5) for _ in range(3)]
    assert got == [InternalEvent("restart", "driver", event_name="kick"),
                   InternalEvent("stop", "driver", event_name="kick"),
                   InternalEvent("start", "driver", event_name="kick")]
    assert mon.trace.wait_for(1, timeout=5) and mon.trace.records()[0].ok


def test_without_a_queue_stop_start_restart_drive_the_lifecycle(ros):
    comp = ros.add(Lc("comp_direct", context=ros.context))
    trig = Topic("/m_direct", String)
    mon = ros.add(Monitor("mon_direct", components_names=["comp_direct"], context=ros.context))
    cmds = {"start": actions.start("comp_direct", timeout=5),
            "stop": actions.stop("comp_direct", timeout=5),
            "restart": actions.restart("comp_direct", timeout=5)}
    for name, act in cmds.items():
        mon.add_event(Event(trig.msg.data == name, name=name), act)
    src = ros.node("direct_src")
    pub = ros.publisher(src, trig)
    pub.publish(String(data="start"))
    assert wait_until(lambda: lc_state(comp) == State.PRIMARY_STATE_ACTIVE)
    pub.publish(String(data="stop"))
    assert wait_until(lambda: lc_state(comp) == State.PRIMARY_STATE_INACTIVE)
    pub.publish(String(data="restart"))
    assert mon.trace.wait_for(3, timeout=5)
    assert lc_state(comp) == State.PRIMARY_STATE_ACTIVE
    assert all(r.ok for r in mon.trace.records())


def test_failing_system_action_is_logged_and_monitor_keeps_going(ros):
    trig = Topic("/m_fail", Float32)
    calls = []
    ev = Event(trig, name="fails")
    mon = ros.add(Monitor("mon_fail", context=ros.context, events_actions={
        ev: [actions.trigger_service("/nobody_home", timeout=0.2),
             Action(lambda: calls.append(1))]}))
    src = ros.node("fail_src")
    pub = ros.publisher(src, trig)
    pub.publish(Float32(data=1.0))
    assert mon.trace.wait_for(1, timeout=5)
    pub.publish(Float32(data=2.0))
    assert mon.trace.wait_for(2, timeout=5)
    recs = mon.trace.records("fails")
    assert [o.ok for o in recs[0].actions] == [False, True]
    assert "not available" in recs[0].actions[0].message
    assert calls == [1, 1]


def test_run_action_binds_system_actions_and_trace_file(ros, tmp_path):
    trig = Topic("/m_tf", "Float32")
    path = tmp_path / "trace.jsonl"
    mon = ros.add(Monitor("mon_run", context=ros.context, trace_file=str(path),
                          events_actions={Event(trig, name="tf"): actions.log("fired")}))
    assert mon.run_action(actions.log("hello")) == "hello"
    pub = ros.publisher(ros.node("tf_src"), trig)
    # the publisher has matched the Monitor's subscription; the reverse match may lag
    # behind (discovery is asymmetric), so publish again until the first firing
    for _ in range(20):
        pub.publish(Float32(data=1.0))
        if mon.trace.wait_for(1, timeout=0.5):
            break
    assert mon.trace.wait_for(1, timeout=5)
    line = json.loads(path.read_text().splitlines()[0])
    assert line["event"] == "tf" and line["actions"][0]["action"] == "log" and line["ok"]


def test_monitor_with_a_real_component(ros):
    """Status QoS, ExecuteMethod and lifecycle agree with BaseComponent's side."""
    from sugarcoat.demo.driver import MotionController

    drv = ros.add(MotionController("m_driver", outputs=[Topic("/m_cmd", "Twist")],
                                   context=ros.context))
    mon = ros.add(Monitor("mon_real", components_names=["m_driver"], context=ros.context))
    assert mon.change_state("m_driver", "configure", timeout=5)
    assert mon.change_state("m_driver", "activate", timeout=5)
    assert mon.wait_for_status("m_driver", lambda s: s.lifecycle_label == "active", timeout=5)
    assert mon.component_status["m_driver"].is_healthy
    assert mon.call_component_action("m_driver", "halt", timeout=5) is True
    assert drv.halted
    assert mon.call_component_action("m_driver", "resume", timeout=5) is True
    assert not drv.halted
    with pytest.raises(ActionError):
        mon.call_component_action("m_driver", "no_such_action", timeout=5)
    trig = Topic("/m_real_trig", "Float32")
    mon.add_event(Event(trig.msg.data < 0, name="neg"),
                  actions.call_component_action("m_driver", "halt", timeout=5))
    ros.publisher(ros.node("m_real_src"), trig).publish(Float32(data=-1.0))
    assert wait_until(lambda: drv.halted)
    assert mon.trace.wait_for(1, timeout=5) and mon.trace.records("neg")[0].ok
    assert mon.change_state("m_driver", "deactivate", timeout=5)


def test_namespaced_monitor_reaches_namespaced_components(ros):
    comp = ros.add(Lc("ns_comp", context=ros.context, namespace="/robot1"))
    mon = ros.add(Monitor("mon_ns", components_names=["ns_comp"], context=ros.context,
                          namespace="/robot1"))
    src = ros.node("ns_src", namespace="/robot1")
    pub = ros.publisher(src, Topic("/robot1/ns_comp/status", ComponentStatus))
    pub.publish(ComponentStatus(status=0, lifecycle_state=State.PRIMARY_STATE_INACTIVE))
    assert mon.wait_for_status("ns_comp", lambda s: s.lifecycle_label == "inactive", timeout=5)
    assert mon.change_state("ns_comp", "configure", timeout=5)
    assert lc_state(comp) == State.PRIMARY_STATE_INACTIVE


def test_confirm_reachable_probes_without_effect(ros):
    """The probe the processes backend runs before activating a respawned process: an
    answer from get_state and from ExecuteMethod (an empty name: answered, never run)."""
    comp = ros.add(Lc("comp_reach", context=ros.context))
    calls = serve_execute(comp, {"halt": True})
    mon = ros.add(Monitor("mon_reach", components_names=["comp_reach", "plain_lc", "ghost_r"],
                          context=ros.context))
    assert mon.confirm_reachable("comp_reach", 10.0)
    assert calls and {c[0] for c in calls} == {""}  # no action ran
    ros.add(Lc("plain_lc", context=ros.context))  # no ExecuteMethod server: not waited for
    assert mon.confirm_reachable("plain_lc", 10.0)
    t0 = time.monotonic()
    assert not mon.confirm_reachable("ghost_r", 0.3)
    assert time.monotonic() - t0 < 2.0
