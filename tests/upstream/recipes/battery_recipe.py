"""An upstream Sugarcoat recipe, ported by renaming ``ros_sugar`` to ``sugarcoat`` only.

Like upstream's event examples it never calls ``rclpy.init()``: it builds its components
(classes defined here, in the script), then a Launcher, ``add_pkg(components=...,
events_actions=..., multiprocessing=...)`` and ``bringup()``; the Launcher brings ROS up.

    python battery_recipe.py [threads|processes] [seconds]

Events (as upstream documents them):
* simple: the battery drops below 20 → ``driver.halt`` (once, ``on_change``);
* composed: battery below 15 *and* the driver reports ``halted`` → log (once);
* action with topic data: battery below 10 → ``driver.report(level)`` with the live value
  (``handle_once``), its result is any JSON-able value.
"""

from __future__ import annotations

import sys
from typing import Any

from attrs import define, field

from sugarcoat import actions
from sugarcoat.config import BaseComponentConfig
from sugarcoat.core import Action, BaseComponent, Event
from sugarcoat.io import Topic
from sugarcoat.launch import Launcher
from sugarcoat.utils import component_action


@define(kw_only=True)
class BatteryConfig(BaseComponentConfig):
    start_level: float = field(default=30.0)
    drain: float = field(default=1.0)


class Battery(BaseComponent):
    """Publishes a draining battery level on its one output."""

    def __init__(self, component_name: str, config: BatteryConfig | None = None,
                 **kwargs: Any) -> None:
        super().__init__(component_name, config=config, **kwargs)
        self.level = self.config.start_level

    def _execution_step(self) -> None:
        self.level = max(0.0, self.level - self.config.drain)
        self.publishers_dict[self.outputs[0].name].publish(self.level)


class Driver(BaseComponent):
    """Reports its mode ("auto" until halted) on its one output."""

    def __init__(self, component_name: str, **kwargs: Any) -> None:
        super().__init__(component_name, **kwargs)
        self.halted = False

    @component_action
    def halt(self) -> bool:
        self.halted = True
        self.get_logger().info("RECIPE driver halted")
        return True

    @component_action
    def report(self, level: float) -> dict:
        self.get_logger().info(f"RECIPE report level={level:.1f}")
        return {"level": level, "halted": self.halted}

    def _execution_step(self) -> None:
        self.publishers_dict[self.outputs[0].name].publish("halted" if self.halted else "auto")


battery_topic = Topic(name="battery", msg_type="Float32")
mode_topic = Topic(name="driver_mode", msg_type="String")

battery = Battery("battery", outputs=[battery_topic],
                  config=BatteryConfig(loop_rate=10.0, start_level=30.0, drain=1.0))
driver = Driver("driver", inputs=[battery_topic], outputs=[mode_topic],
                config=BaseComponentConfig(loop_rate=10.0))

low = Event(battery_topic.msg.data < 20.0, on_change=True)
composed = Event((battery_topic.msg.data < 15.0) & (mode_topic.msg.data == "halted"),
                 on_change=True)
critical = Event(battery_topic.msg.data < 10.0, handle_once=True)


def main(mode: str, seconds: float) -> int:
    processes = mode == "processes"
    launcher = Launcher(activation_timeout=30.0)
    # upstream runs a component process from a ROS package's executable: its recipes name
    # them (here they are accepted; a component process needs no package)
    package = {"package_name": "automatika_ros_sugar",
               "executable_entry_point": "executable"} if processes else {}
    launcher.add_pkg(
        components=[battery, driver],
        events_actions={
            low: Action(method=driver.halt),
            composed: actions.log(msg="RECIPE composed fired at ${battery.data}"),
            critical: Action(method=driver.report, args=(battery_topic.msg.data,)),
        },
        multiprocessing=processes,
        **package,
    )
    if processes:
        launcher.on_process_fail(max_retries=3)
    launcher.fallback_rate = 5.0
    result = launcher.bringup(duration=seconds)
    print(f"RECIPE stopped ({result.reason}) exit={result.exit_code}", flush=True)
    return result.exit_code


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1] if len(sys.argv) > 1 else "threads",
                          float(sys.argv[2]) if len(sys.argv) > 2 else 6.0))
