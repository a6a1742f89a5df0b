"""battery_patrol written with the Python API instead of a system file.

The same system as ``examples/systems/battery_patrol.yaml``: the calls below are the ones
``sugar run`` makes from the file (``sugarcoat.system.build``). Run it with
``.venv/bin/python examples/python/battery_patrol.py [seconds]``; Ctrl-C ends it cleanly.
"""

from __future__ import annotations

import sys

import rclpy
from rclpy.context import Context
from rclpy.signals import SignalHandlerOptions

from sugarcoat import actions
from sugarcoat.core import Action, Event
from sugarcoat.demo.battery import BatteryConfig, BatterySimulator
from sugarcoat.demo.driver import DriverConfig, MotionController
from sugarcoat.io import Topic
from sugarcoat.launch import Launcher


def main(seconds: float | None = None) -> int:
    battery_level = Topic("/battery_level", "Float32")
    cmd_vel = Topic("/cmd_vel", "Twist")
    alerts = Topic("/alerts", "String")

    ctx = Context()
    rclpy.init(context=ctx, signal_handler_options=SignalHandlerOptions.NO)
    battery = BatterySimulator(
        "battery", outputs=[battery_level], context=ctx,
        config=BatteryConfig(loop_rate=10.0, initial_level=27.0, drain_per_second=1.5))
    driver = MotionController(
        "driver", inputs=[battery_level], outputs=[cmd_vel], context=ctx,
        config=DriverConfig(speed=0.3))

    low_battery = Event(battery_level.msg.data < 20.0, on_change=True, name="low_battery")
    recovered = Event((battery_level.msg.data >= 80.0) & ~alerts, on_change=True,
                      name="recovered")

    launcher = Launcher(activation_timeout=10.0, name="battery_patrol")
    launcher.add_pkg(
        [battery, driver],
        events_actions={
            low_battery: [
                Action(driver.halt),
                actions.publish_message(alerts, {"data": "battery low"}),
                actions.log("battery at ${/battery_level.data}"),
            ],
            recovered: Action(driver.resume),
        },
        depends_on={"driver": ["battery"]},
    )
    result = launcher.bringup(duration=seconds)
    print(f"battery_patrol: stopped ({result.reason})")
    return result.exit_code


if __name__ == "__main__":
    raise SystemExit(main(float(sys.argv[1]) if len(sys.argv) > 1 else None))
