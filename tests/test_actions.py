"""System actions (sugarcoat.actions), each observed from outside on real rclpy."""

from __future__ import annotations

import time
from importlib.metadata import EntryPoint

import pytest
from geometry_msgs.msg import PoseStamped, TwistStamped
from lifecycle_msgs.msg import State
from rcl_interfaces.msg import Log
from rclpy.action import ActionServer
from std_msgs.msg import Float32, String
from std_srvs.srv import SetBool, Trigger
from sugarcoat_interfaces.srv import ConfigureFromFile
from test_msgs.action import Fibonacci

from sugarcoat import actions
from sugarcoat.core.action import Action, ActionContext
from sugarcoat.errors import ActionError
from sugarcoat.io.topic import Topic
from tests.core.test_event_watcher import RosHarness, wait_until
from tests.core.test_monitor import Lc, lc_state, serve_execute

pytestmark = pytest.mark.ros


@pytest.fixture
def ros(ros_context):
    h = RosHarness(ros_context)
    yield h
    h.close()


@pytest.fixture
def ctx(ros):
    node = ros.node("actions_owner")
    context = ActionContext(node, service_timeout=5.0)
    yield context
    context.close()


def run(action: Action, ctx: ActionContext, msgs=None):
    return action.bind(ctx)(msgs)


def test_publish_message_once_is_delivered_even_right_after_creation(ros, ctx):
    t = Topic("/a_once", "String")
    got = []
    ros.node("a_sub").create_subscription(String, "/a_once", lambda m: got.append(m.data), 10)
    assert run(actions.publish_message(t, {"data": "hi ${/x.data}"}), ctx,
               {"/x": Float32(data=2.0)}) is True
    assert wait_until(lambda: got == ["hi 2.0"])
    assert run(actions.publish_message(t, String(data="again")), ctx)
    assert run(actions.publish_message(t, "converted"), ctx)
    assert wait_until(lambda: got == ["hi 2.0", "again", "converted"])
    assert ctx.publisher(t) is ctx.publisher(t)  # kept, not destroyed after publishing


def test_publish_message_at_a_rate_for_a_period(ros, ctx):
    t = Topic("/a_rate", "Float32")
    got = []
    ros.node("a_rsub").create_subscription(Float32, "/a_rate", lambda m: got.append(m.data), 50)
    assert ctx.wait_matched(t, 5)
    t0 = time.monotonic()
    assert run(actions.publish_message(t, {"data": 1.0}, publish_rate=20.0,
                                       publish_period=0.5), ctx)
    assert time.monotonic() - t0 < 0.1  # does not hold the worker
    assert wait_until(lambda: len(got) >= 5, timeout=3)
    settled = time.monotonic() + 0.7
    assert wait_until(lambda: time.monotonic() > settled, timeout=2)
    n = len(got)
    assert 5 <= n <= 13, n
    assert ctx._timers == []  # the timer was cancelled at the end of the period
    with pytest.raises(ActionError):
        actions.publish_message(t, {"data": 1.0}, publish_period=1.0)
    with pytest.raises(ActionError):
        actions.publish_message("not a topic", {})


def _stamp_s(msg) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def test_publish_message_stamps_and_sets_frame_id_like_a_component_output(ros, ctx):
    pose_t, twist_t = Topic("/a_pose", "PoseStamped"), Topic("/a_twist", "TwistStamped")
    poses, twists = [], []
    sub = ros.node("a_stamped_sub")
    sub.create_subscription(PoseStamped, "/a_pose", poses.append, 10)
    sub.create_subscription(TwistStamped, "/a_twist", twists.append, 10)
    before = time.time()
    assert run(actions.publish_message(pose_t, {"pose": {"position": {"x": 1.5}}},
                                       frame_id="map"), ctx)
    assert run(actions.publish_message(twist_t, {"twist": {"linear": {"x": 0.5}}}), ctx)
    assert run(actions.publish_message(twist_t, {"twist": {"angular": {"z": 0.25}}},
                                       frame_id="${/frame.data}"), ctx,
               {"/frame": String(data="base_link")})  # a live frame_id
    assert wait_until(lambda: len(poses) == 1 and len(twists) == 2)
    pose = poses[0]
    assert pose.header.frame_id == "map" and pose.pose.position.x == 1.5
    assert before - 1.0 <= _stamp_s(pose) <= time.time() + 1.0  # stamped from the node clock
    assert twists[0].header.frame_id == "" and twists[0].twist.linear.x == 0.5
    assert twists[1].header.frame_id == "base_link" and twists[1].twist.angular.z == 0.25
    assert all(_stamp_s(m) > 0 for m in twists)
    with pytest.raises(ActionError):
        actions.publish_message(pose_t, {}, frame_id=3)


def test_publish_message_restamps_a_ready_message_each_time(ros, ctx):
    t = Topic("/a_ready_pose", "PoseStamped")
    got = []
    ros.node("a_ready_sub").create_subscription(PoseStamped, "/a_ready_pose", got.append, 10)
    ready = PoseStamped()
    ready.pose.position.y = 2.0
    action = actions.publish_message(t, ready, frame_id="odom")
    assert run(action, ctx)
    assert wait_until(lambda: len(got) == 1)
    time.sleep(0.05)
    assert action(None)
    assert wait_until(lambda: len(got) == 2)
    assert [m.header.frame_id for m in got] == ["odom", "odom"]
    assert 0 < _stamp_s(got[0]) < _stamp_s(got[1])  # each publication gets its own stamp
    assert ready.header.stamp.sec == 0 and ready.header.frame_id == ""  # not mutated


def test_publish_message_at_a_rate_stamps_each_message(ros, ctx):
    t = Topic("/a_rate_twist", "TwistStamped")
    got = []
    ros.node("a_rate_twist_sub").create_subscription(TwistStamped, "/a_rate_twist",
                                                     got.append, 50)
    assert ctx.wait_matched(t, 5)
    assert run(actions.publish_message(t, [0.2, 0.0, 0.1], publish_rate=20.0,
                                       publish_period=0.3, frame_id="base_link"), ctx)
    assert wait_until(lambda: len(got) >= 3, timeout=3)
    stamps = [_stamp_s(m) for m in got]
    assert all(s > 0 for s in stamps) and stamps == sorted(stamps)
    assert len(set(stamps)) == len(stamps)
    assert {m.header.frame_id for m in got} == {"base_link"}
    assert got[0].twist.linear.x == pytest.approx(0.2)


def test_send_srv_request_with_dict_and_type_name(ros, ctx):
    seen = []

    def handle(req, res):
        seen.append(req.data)
        res.success, res.message = True, "done"
        return res

    ros.node("a_srv").create_service(SetBool, "/a_setbool", handle)
    res = run(actions.send_srv_request("/a_setbool", "std_srvs/srv/SetBool", {"data": True}),
              ctx)
    assert seen == [True] and res.success and res.message == "done"
    res = run(actions.send_srv_request("/a_setbool", SetBool, SetBool.Request(data=False)), ctx)
    assert seen == [True, False]
    with pytest.raises(ActionError):
        actions.send_srv_request("/x", "std_srvs/srv/NoSuchThing", {})


def test_unavailable_service_times_out_fast(ctx):
    t0 = time.monotonic()
    with pytest.raises(ActionError, match="not available"):
        run(actions.send_srv_request("/a_nobody", SetBool, {"data": True}, timeout=0.2), ctx)
    assert time.monotonic() - t0 < 1.5


def test_service_that_never_answers_times_out(ros, ctx):
    node = ros.node("a_slow")
    gate = []

    def never(req, res):  # answers only after the test gave up
        gate.append(1)
        t_end = time.monotonic() + 0.6
        while time.monotonic() < t_end:
            pass
        return res

    from rclpy.callback_groups import ReentrantCallbackGroup

    node.create_service(Trigger, "/a_slow_srv", never, callback_group=ReentrantCallbackGroup())
    t0 = time.monotonic()
    with pytest.raises(ActionError, match="no answer"):
        run(actions.trigger_service("/a_slow_srv", timeout=0.3), ctx)
    assert time.monotonic() - t0 < 1.5 and gate == [1]


def test_trigger_service(ros, ctx):
    answers = [True, False]

    def handle(req, res):
        res.success = answers.pop(0)
        res.message = "nope" if not res.success else ""
        return res

    ros.node("a_trig").create_service(Trigger, "/a_trigger", handle)
    assert run(actions.trigger_service("/a_trigger"), ctx) is True
    with pytest.raises(ActionError, match="nope"):
        run(actions.trigger_service("/a_trigger"), ctx)


def test_send_action_goal(ros, ctx):
    node = ros.node("a_action")
    goals = []

    def execute(handle):
        goals.append(handle.request.order)
        handle.succeed()
        result = Fibonacci.Result()
        result.sequence = [0, 1, 1, 2, 3]
        return result

    server = ActionServer(node, Fibonacci, "/a_fib", execute)
    res = run(actions.send_action_goal("/a_fib", "test_msgs/action/Fibonacci", {"order": 5},
                                       wait_result=True), ctx)
    assert goals == [5] and list(res.sequence) == [0, 1, 1, 2, 3]
    handle = run(actions.send_action_goal("/a_fib", Fibonacci, Fibonacci.Goal(order=2)), ctx)
    assert handle.accepted
    assert wait_until(lambda: goals == [5, 2])
    with pytest.raises(ActionError, match="not available"):
        run(actions.send_action_goal("/a_nofib", Fibonacci, {"order": 1}, timeout=0.2), ctx)
    server.destroy()


def test_start_stop_restart_without_launcher(ros, ctx):
    comp = ros.add(Lc("a_comp", context=ros.context))
    assert run(actions.start("a_comp"), ctx)
    assert lc_state(comp) == State.PRIMARY_STATE_ACTIVE
    assert run(actions.stop("a_comp"), ctx)
    assert lc_state(comp) == State.PRIMARY_STATE_INACTIVE
    assert run(actions.stop("a_comp"), ctx)  # already inactive: nothing to do
    assert run(actions.restart("a_comp"), ctx)
    assert lc_state(comp) == State.PRIMARY_STATE_ACTIVE
    with pytest.raises(ActionError):
        actions.start("")


def test_reconfigure_from_map_and_from_file(ros, ctx, tmp_path):
    comp = ros.node("a_recfg")
    calls = serve_execute(comp, {"reconfigure": True})
    assert run(actions.reconfigure("a_recfg", {"speed": 0.5}), ctx)
    assert calls == [("reconfigure", {"new_config": {"speed": 0.5}})]
    files = []

    def handle(req, res):
        files.append((req.path, req.keep_alive))
        res.success = True
        return res

    comp.create_service(ConfigureFromFile, "a_recfg/configure_from_file", handle)
    cfg = tmp_path / "c.yaml"
    cfg.write_text("a_recfg: {speed: 1.0}\n")
    assert run(actions.reconfigure("a_recfg", config_file=str(cfg), keep_alive=True), ctx)
    assert files == [(str(cfg), True)]
    with pytest.raises(ActionError):
        actions.reconfigure("a_recfg")


def test_update_parameter_and_parameters(ros, ctx):
    comp = ros.node("a_params")
    comp.declare_parameter("speed", 1.0)
    comp.declare_parameter("enabled", True)
    comp.declare_parameter("mode", "slow")
    assert run(actions.update_parameter("a_params", "speed", 2.5), ctx)
    assert comp.get_parameter("speed").value == 2.5
    assert run(actions.update_parameters("a_params", ["enabled", "mode"], [False, "fast"]), ctx)
    assert comp.get_parameter("enabled").value is False
    assert comp.get_parameter("mode").value == "fast"
    with pytest.raises(ActionError, match="refused"):
        run(actions.update_parameter("a_params", "speed", "not a float"), ctx)
    with pytest.raises(ActionError):
        actions.update_parameters("a_params", ["a"], [1, 2])


def test_log_reaches_rosout(ros, ctx):
    got = []
    ros.node("a_rosout").create_subscription(Log, "/rosout", lambda m: got.append(m), 50)

    def probe_seen() -> bool:  # /rosout discovery done once a probe line arrives
        ctx.logger.info("probe")
        return any(m.msg == "probe" for m in got)

    assert wait_until(probe_seen, interval=0.05)
    text = run(actions.log("battery at ${/b.data}", level="warn"), ctx,
               {"/b": Float32(data=3.0)})
    assert text == "battery at 3.0"
    assert wait_until(lambda: any(m.msg == "battery at 3.0" for m in got))
    line = next(m for m in got if m.msg == "battery at 3.0")
    assert line.name == "actions_owner" and line.level == Log.WARN
    run(actions.log("child line", logger_name="sub"), ctx)
    assert wait_until(lambda: any(m.msg == "child line" for m in got))
    with pytest.raises(ActionError):
        actions.log("x", level="loud")


def test_log_at_several_levels_on_one_logger(ros, ctx):
    """rclpy binds a call site to one severity: each level must work after another one."""
    got = []
    ros.node("a_rosout_levels").create_subscription(Log, "/rosout", lambda m: got.append(m), 50)

    def probe_seen() -> bool:
        ctx.logger.info("probe levels")
        return any(m.msg == "probe levels" for m in got)

    assert wait_until(probe_seen, interval=0.05)
    for level, expected in [("warn", Log.WARN), ("info", Log.INFO), ("error", Log.ERROR),
                            ("info", Log.INFO), ("warn", Log.WARN)]:
        text = f"level {level} {len(got)}"
        assert run(actions.log(text, level=level), ctx) == text
        assert wait_until(lambda t=text: any(m.msg == t for m in got))
        assert next(m for m in got if m.msg == text).level == expected


def test_system_action_unbound_raises():
    with pytest.raises(ActionError, match="not bound"):
        actions.log("x")()


def test_action_wrapping_a_factory_is_the_factory_action(ctx):
    a = Action(actions.log, kwargs={"msg": "via factory"})
    assert a.is_system_action and run(a, ctx) == "via factory"


def test_build_action_from_system_file_spellings(ros, ctx):
    comp = ros.node("a_spec")
    comp.declare_parameter("gain", 1)
    act = actions.build_action("set_param", {"component": "a_spec", "name": "gain", "value": 4})
    assert run(act, ctx) and comp.get_parameter("gain").value == 4
    t = Topic("/a_spec_topic", "Float32")
    act = actions.build_action("publish_message", {"topic": t, "msg": {"data": 1.0},
                                                   "rate": 10.0, "duration": 0.2})
    assert act.kwargs["publish_rate"] == 10.0 and act.kwargs["publish_period"] == 0.2
    with pytest.raises(ActionError, match="did you mean 'restart'"):
        actions.build_action("restrt", {"component": "x"})
    with pytest.raises(ActionError, match="bad parameters"):
        actions.build_action("log", {"mesage": "x"})


def my_third_party_action(text: str = "") -> str:
    """A plain callable registered as a third-party action."""
    return text.upper()


def test_third_party_actions_from_entry_points(monkeypatch):
    eps = [EntryPoint("shout", "tests.test_actions:my_third_party_action", "sugarcoat.actions"),
           EntryPoint("broken", "tests.no_such_module:x", "sugarcoat.actions")]
    monkeypatch.setattr(actions.registry, "entry_points", lambda group: [e for e in eps
                                                                 if e.group == group])
    loaded = actions.load_entry_point_actions()
    assert set(loaded) == {"shout"}
    act = actions.build_action("shout", {"text": "hey ${/t.data}"})
    assert act({"/t": String(data="you")}) == "HEY YOU"
    assert actions.get_action_factory("log") is actions.log


def test_build_action_resolves_topic_keys_and_aliases():
    alerts = Topic("/sys_alerts", "String")
    act = actions.build_action("publish_message", {"topic": "alerts", "msg": {"data": "x"}},
                               topics={"alerts": alerts, "bat": Topic("/b9", "Float32")})
    assert act.args[0] is alerts and act.topic_aliases["bat"] == "/b9"
    with pytest.raises(ActionError, match="did you mean 'alerts'"):
        actions.build_action("publish_message", {"topic": "alert", "msg": {}},
                             topics={"alerts": alerts})
    live = actions.build_action("log", {"msg": "at ${bat.data}"},
                                topics={"bat": Topic("/b9", "Float32")})
    assert live.resolved_arguments({"/b9": Float32(data=4.0)})[0] == ("at 4.0",)


def test_every_builtin_of_the_grammar_has_a_factory_taking_its_parameters() -> None:
    """The grammar table (protocol.actions) and the runtime factories agree."""
    import inspect

    from sugarcoat.actions import SYSTEM_ACTIONS, registry
    from sugarcoat.protocol.actions import BUILTIN_ACTIONS

    for name, (_doc, params) in BUILTIN_ACTIONS.items():
        factory = SYSTEM_ACTIONS[name]
        accepted = set(inspect.signature(factory).parameters)
        mapping = registry._SPEC_KEYS.get(name, {})
        for p in params:
            assert mapping.get(p.name, p.name) in accepted, (name, p.name)
