"""Events hosted by a component: watched while active (through the EventWatcher)."""

from __future__ import annotations

import pytest

from tests.core.component_harness import Spinner, wait_for

pytestmark = pytest.mark.ros


def test_hosted_event_fires_only_while_active(ros_context) -> None:
    import rclpy
    from std_msgs.msg import Float32

    from sugarcoat.core.action import Action
    from sugarcoat.core.event import Event
    from sugarcoat.demo.driver import MotionController
    from sugarcoat.io.topic import Topic

    battery = Topic(name="/ev_battery", msg_type="Float32")
    drv = MotionController("ev_driver", outputs=[Topic(name="/ev_cmd", msg_type="Twist")],
                           context=ros_context)
    drv.add_event_actions(Event(battery.msg.data < 20.0, name="low"), Action(drv.halt))
    other = rclpy.create_node("ev_battery_pub", context=ros_context)
    pub = other.create_publisher(Float32, "/ev_battery", 10)
    with Spinner(ros_context, drv, other):
        drv.trigger_configure()
        drv.trigger_activate()
        assert wait_for(lambda: pub.get_subscription_count() > 0, 5)
        pub.publish(Float32(data=50.0))
        pub.publish(Float32(data=10.0))
        assert wait_for(lambda: drv.halted, 3)
        drv.trigger_deactivate()
        assert drv._event_watcher is None
        drv.resume()
        assert wait_for(lambda: pub.get_subscription_count() == 0, 5)
        pub.publish(Float32(data=5.0))
        assert not wait_for(lambda: drv.halted, 0.3)  # not watched while inactive
