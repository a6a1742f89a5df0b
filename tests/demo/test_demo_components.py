"""The demo components on real rclpy: what the example systems rely on."""

from __future__ import annotations

import threading
import time
from importlib.metadata import entry_points
from typing import Any

import pytest

from sugarcoat.demo.battery import BatteryConfig, BatterySimulator
from sugarcoat.demo.camera import BrightnessConfig, BrightnessMeter, CameraConfig, CameraSimulator
from sugarcoat.demo.driver import DriverConfig, MotionController
from sugarcoat.demo.flaky import FlakyComponent, FlakyConfig
from sugarcoat.demo.odometry import OdometryConfig, OdometrySimulator
from sugarcoat.demo.watcher import ThresholdWatcher, WatcherConfig
from sugarcoat.errors import ComponentError, ConfigError
from sugarcoat.io.topic import Topic
from tests.core.component_harness import Spinner, wait_for


class Inbox:
    """Collects messages of one topic (thread-safe)."""

    def __init__(self, node: Any, msg_type: type, name: str) -> None:
        self.msgs: list[Any] = []
        self._lock = threading.Lock()
        self.sub = node.create_subscription(msg_type, name, self._on, 10)

    def _on(self, msg: Any) -> None:
        with self._lock:
            self.msgs.append(msg)

    def last(self) -> Any:
        with self._lock:
            return self.msgs[-1] if self.msgs else None


def test_entry_points_and_config_classes() -> None:
    eps = {e.name: e for e in entry_points(group="sugarcoat.components")}
    expected = {"demo.battery": (BatterySimulator, BatteryConfig),
                "demo.driver": (MotionController, DriverConfig),
                "demo.odometry": (OdometrySimulator, OdometryConfig),
                "demo.watcher": (ThresholdWatcher, WatcherConfig),
                "demo.flaky": (FlakyComponent, FlakyConfig),
                "demo.camera": (CameraSimulator, CameraConfig),
                "demo.brightness": (BrightnessMeter, BrightnessConfig)}
    for name, (cls, cfg) in expected.items():
        assert eps[name].load() is cls
        assert cls.config_class() is cfg
    assert {"recharge", "set_drain"} <= set(BatterySimulator.get_actions())
    assert {"halt", "resume", "set_speed"} <= set(MotionController.get_actions())
    assert "reset_pose" in OdometrySimulator.get_actions()
    assert "set_threshold" in ThresholdWatcher.get_actions()
    assert "set_gain" in CameraSimulator.get_actions()
    fl = FlakyComponent.get_actions()
    assert fl["fix"].kind == "fallback" and fl["fail_now"].kind == "action"
    c = BatteryConfig()
    assert (c.loop_rate, c.initial_level, c.drain_per_second, c.min_level) == (10.0, 100.0,
                                                                               1.5, 0.0)
    assert (DriverConfig().speed, DriverConfig().turn_rate) == (0.3, 0.0)
    assert OdometryConfig().loop_rate == 20.0
    assert (WatcherConfig().threshold, WatcherConfig().above) == (20.0, False)
    f = FlakyConfig()
    assert (f.fail_after, f.raise_in_step, f.crash_after, f.hang_after) == (2.0, False, 0, 0)
    with pytest.raises(ConfigError):
        BatteryConfig.from_dict({"initial_level": 120.0})
    with pytest.raises(ConfigError):
        DriverConfig.from_dict({"speed": 3.0})


@pytest.mark.ros
def test_missing_output_is_a_clear_error(ros_context) -> None:
    with pytest.raises(ComponentError, match="needs at least one output"):
        BatterySimulator("no_out", context=ros_context)


@pytest.mark.ros
def test_battery_drains_and_recharges(ros_context) -> None:
    import rclpy
    from std_msgs.msg import Float32

    bat = BatterySimulator("d_battery", outputs=[Topic(name="/d_level", msg_type="Float32")],
                           config={"loop_rate": 50.0, "drain_per_second": 20.0},
                           context=ros_context)
    obs = rclpy.create_node("d_obs", context=ros_context)
    inbox = Inbox(obs, Float32, "/d_level")
    with Spinner(ros_context, bat, obs):
        assert bat.start()
        assert wait_for(lambda: len(inbox.msgs) >= 10, 5)
        assert wait_for(lambda: inbox.last().data < 95.0, 3)
        levels = [m.data for m in inbox.msgs]
        assert levels == sorted(levels, reverse=True)  # draining
        seen = len(inbox.msgs)
        assert bat.recharge(100.0) and not bat.recharge(150.0)
        # any level published after the recharge (it drains again at once: under load the
        # latest one may already be below 97 when this thread looks)
        assert wait_for(lambda: any(m.data > 97.0 for m in inbox.msgs[seen:]), 2)
        assert bat.set_drain(0.0) and not bat.set_drain(-1.0)
        assert bat.config.drain_per_second == 0.0


@pytest.mark.ros
def test_driver_halts_and_resumes_and_reads_battery(ros_context) -> None:
    import rclpy
    from geometry_msgs.msg import Twist
    from std_msgs.msg import Float32

    drv = MotionController("d_driver", inputs=[Topic(name="/d_bat", msg_type="Float32")],
                           outputs=[Topic(name="/d_cmd", msg_type="Twist")],
                           config={"loop_rate": 50.0, "speed": 0.5}, context=ros_context)
    obs = rclpy.create_node("d_obs2", context=ros_context)
    inbox = Inbox(obs, Twist, "/d_cmd")
    bat_pub = obs.create_publisher(Float32, "/d_bat", 10)
    with Spinner(ros_context, drv, obs):
        assert drv.start()
        assert wait_for(lambda: inbox.last() is not None and inbox.last().linear.x == 0.5, 5)
        assert drv.halt()
        assert wait_for(lambda: inbox.last().linear.x == 0.0, 2)
        assert drv.resume() and drv.set_speed(1.0)
        assert wait_for(lambda: inbox.last().linear.x == 1.0, 2)
        assert not drv.set_speed(5.0) and drv.config.speed == 1.0
        assert wait_for(lambda: bat_pub.get_subscription_count() > 0, 5)
        bat_pub.publish(Float32(data=0.0))  # empty battery: stop
        assert wait_for(lambda: inbox.last().linear.x == 0.0, 2)
        assert drv.battery_level() == 0.0


@pytest.mark.ros
def test_odometry_integrates_cmd_vel(ros_context) -> None:
    import rclpy
    from geometry_msgs.msg import Twist
    from nav_msgs.msg import Odometry

    odo = OdometrySimulator("d_odom", inputs=[Topic(name="/d_vel", msg_type="Twist")],
                            outputs=[Topic(name="/d_odom", msg_type="Odometry")],
                            config={"loop_rate": 50.0, "start_x": 1.0}, context=ros_context)
    obs = rclpy.create_node("d_obs3", context=ros_context)
    inbox = Inbox(obs, Odometry, "/d_odom")
    pub = obs.create_publisher(Twist, "/d_vel", 10)
    with Spinner(ros_context, odo, obs):
        assert odo.start()
        assert wait_for(lambda: inbox.last() is not None, 5)
        assert inbox.last().pose.pose.position.x == 1.0
        assert wait_for(lambda: pub.get_subscription_count() > 0, 5)
        cmd = Twist()
        cmd.linear.x = 2.0
        pub.publish(cmd)
        t0 = time.monotonic()
        assert wait_for(lambda: inbox.last().pose.pose.position.x > 1.5, 3)
        assert time.monotonic() - t0 < 1.0
        assert inbox.last().twist.twist.linear.x == 2.0
        assert abs(inbox.last().pose.pose.position.y) < 1e-9
        pub.publish(Twist())
        assert odo.reset_pose()
        assert wait_for(lambda: inbox.last().pose.pose.position.x == 1.0, 2)


@pytest.mark.ros
def test_watcher_reports_crossings(ros_context) -> None:
    import rclpy
    from std_msgs.msg import Float32, String

    w = ThresholdWatcher("d_watch", inputs=[Topic(name="/d_val", msg_type="Float32")],
                         outputs=[Topic(name="/d_alert", msg_type="String")],
                         context=ros_context)
    assert w.run_type.value == "event"
    obs = rclpy.create_node("d_obs4", context=ros_context)
    inbox = Inbox(obs, String, "/d_alert")
    pub = obs.create_publisher(Float32, "/d_val", 10)
    with Spinner(ros_context, w, obs):
        assert w.start()
        assert wait_for(lambda: pub.get_subscription_count() > 0, 5)
        assert wait_for(lambda: w.publishers_dict["/d_alert"].publisher
                        .get_subscription_count() > 0, 5)
        for v in (50.0, 30.0):  # above the threshold: nothing
            pub.publish(Float32(data=v))
        assert wait_for(lambda: w.in_alert is False, 2)
        pub.publish(Float32(data=10.0))
        assert wait_for(lambda: len(inbox.msgs) == 1, 2)
        assert inbox.msgs[0].data == "alert: 10 below 20"
        pub.publish(Float32(data=5.0))  # still below: no new message
        pub.publish(Float32(data=25.0))
        assert wait_for(lambda: len(inbox.msgs) == 2, 2)
        assert inbox.msgs[1].data.startswith("clear: 25")
        assert w.set_threshold(30.0) and w.config.threshold == 30.0
        pub.publish(Float32(data=26.0))
        assert wait_for(lambda: len(inbox.msgs) == 3, 2)
        assert w.crossings == 3


@pytest.mark.ros
def test_flaky_fails_after_and_fix_heals(ros_context) -> None:
    from sugarcoat.core.fallbacks import ComponentFallbacks, Fallback

    f = FlakyComponent("d_flaky", config={"fail_after": 0.2, "loop_rate": 50.0},
                       context=ros_context)
    f.fallbacks = ComponentFallbacks(on_component_fail=Fallback(f.fix))
    seen: list[int] = []
    f.health_status.on_change(lambda s: seen.append(s.value))
    with Spinner(ros_context, f):
        assert f.start()
        assert wait_for(lambda: f.fixes == 1, 3)
        assert wait_for(lambda: f.health_status.is_healthy, 1)
        assert seen[:2] == [2, 0]
        n = f.count
        assert wait_for(lambda: f.count > n + 5, 2)  # keeps stepping, fault came once
        assert f.fixes == 1
        assert f.fail_now() and wait_for(lambda: f.fixes == 2, 2)


@pytest.mark.ros
def test_battery_output_replaced_live(ros_context) -> None:
    import rclpy
    from std_msgs.msg import Float32

    bat = BatterySimulator("d_battery2", outputs=[Topic(name="/d_old", msg_type="Float32")],
                           config={"loop_rate": 50.0}, context=ros_context)
    obs = rclpy.create_node("d_obs5", context=ros_context)
    inbox = Inbox(obs, Float32, "/d_new")
    with Spinner(ros_context, bat, obs):
        assert bat.start()
        assert bat.replace_topic("output", "/d_old", "/d_new")
        assert list(bat.publishers_dict) == ["/d_new"]
        assert wait_for(lambda: len(inbox.msgs) >= 3, 5)
        assert bat.health_status.is_healthy
        assert bat.replace_topic("output", "/d_new", "/d_newer", keep_alive=False)
        assert bat.lifecycle_state == "active" and bat.outputs[0].name == "/d_newer"


@pytest.mark.ros
def test_camera_darkens_and_the_meter_follows_its_gain(ros_context) -> None:
    import rclpy
    from std_msgs.msg import Float32

    cam = CameraSimulator("d_camera", outputs=[Topic(name="/d_image", msg_type="Image")],
                          config={"loop_rate": 30.0, "width": 64, "height": 48,
                                  "initial_light": 40.0, "dusk_per_second": 40.0,
                                  "min_light": 10.0}, context=ros_context)
    meter = BrightnessMeter("d_meter", inputs=[Topic(name="/d_image", msg_type="Image")],
                            outputs=[Topic(name="/d_brightness", msg_type="Float32")],
                            context=ros_context)
    obs = rclpy.create_node("d_obs_cam", context=ros_context)
    inbox = Inbox(obs, Float32, "/d_brightness")
    with Spinner(ros_context, cam, meter, obs):
        assert meter.start() and cam.start()
        # light 40 % → its floor of 10 % within 0.75 s: the brightness is light × gain
        assert wait_for(lambda: inbox.last() is not None and abs(inbox.last().data - 10.0) < 1.0,
                        5), inbox.last()
        levels = [m.data for m in inbox.msgs]
        assert levels == sorted(levels, reverse=True) and levels[0] <= 40.5  # darkening
        assert cam.set_gain(4.0) and not cam.set_gain(100.0) and not cam.set_gain(True)
        assert wait_for(lambda: abs(inbox.last().data - 40.0) < 1.0, 3), inbox.last()
        assert cam.config.gain == 4.0 and meter.images >= len(levels)
