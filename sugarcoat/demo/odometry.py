"""demo.odometry: integrates velocity commands (Twist, inputs[0]) into Odometry (outputs[0])."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from attrs import define, field
from nav_msgs.msg import Odometry

from sugarcoat.config import BaseComponentConfig, validators
from sugarcoat.core.component import BaseComponent
from sugarcoat.utils import component_action

from ._common import StepClock, require_topic

__all__ = ["OdometryConfig", "OdometrySimulator"]


@define(kw_only=True)
class OdometryConfig(BaseComponentConfig):
    """Odometry simulation settings."""

    loop_rate: float = field(default=20.0, validator=validators.gt(0.0),
                             metadata={"description": "integration/publish rate (Hz)"})
    start_x: float = field(default=0.0, metadata={"description": "initial x (m)"})
    start_y: float = field(default=0.0, metadata={"description": "initial y (m)"})


class OdometrySimulator(BaseComponent):
    """Integrates the last command of ``inputs[0]`` and publishes the pose on ``outputs[0]``."""

    def __init__(
        self,
        component_name: str,
        inputs: Sequence[Any] | None = None,
        outputs: Sequence[Any] | None = None,
        config: OdometryConfig | None = None,
        **kwargs: Any,
    ) -> None:
        require_topic(component_name, inputs, "input", "Twist command")
        require_topic(component_name, outputs, "output", "Odometry")
        super().__init__(component_name, inputs=inputs, outputs=outputs, config=config, **kwargs)
        self.x, self.y, self.yaw = self.config.start_x, self.config.start_y, 0.0
        self._steps = StepClock()

    def custom_on_activate(self) -> None:
        self._steps.restart()

    def _execution_step(self) -> None:
        dt = self._steps.elapsed()
        cmd = self.callbacks[self.inputs[0].name].msg
        v = float(cmd.linear.x) if cmd is not None else 0.0
        w = float(cmd.angular.z) if cmd is not None else 0.0
        self.x += v * math.cos(self.yaw) * dt
        self.y += v * math.sin(self.yaw) * dt
        self.yaw = math.atan2(math.sin(self.yaw + w * dt), math.cos(self.yaw + w * dt))
        odom = Odometry()
        odom.header.frame_id = "odom"
        odom.child_frame_id = "base_link"
        odom.pose.pose.position.x = self.x
        odom.pose.pose.position.y = self.y
        odom.pose.pose.orientation.z = math.sin(self.yaw / 2.0)
        odom.pose.pose.orientation.w = math.cos(self.yaw / 2.0)
        odom.twist.twist.linear.x = v
        odom.twist.twist.angular.z = w
        self.publishers_dict[self.outputs[0].name].publish(odom)

    @component_action
    def reset_pose(self) -> bool:
        """Back to (start_x, start_y), heading 0."""
        self.x, self.y, self.yaw = self.config.start_x, self.config.start_y, 0.0
        return True
