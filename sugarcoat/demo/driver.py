"""demo.driver: publishes velocity commands (Twist on outputs[0]); can be halted."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from attrs import define, field
from geometry_msgs.msg import Twist

from sugarcoat.config import BaseComponentConfig, validators
from sugarcoat.core.component import BaseComponent
from sugarcoat.utils import component_action

from ._common import require_topic

__all__ = ["DriverConfig", "MotionController"]


@define(kw_only=True)
class DriverConfig(BaseComponentConfig):
    """Motion settings."""

    loop_rate: float = field(default=10.0, validator=validators.gt(0.0),
                             metadata={"description": "command rate (Hz)"})
    speed: float = field(default=0.3, validator=validators.in_range(0.0, 2.0),
                         metadata={"description": "forward speed (m/s)"})
    turn_rate: float = field(default=0.0, metadata={"description": "angular speed (rad/s)"})


class MotionController(BaseComponent):
    """Publishes ``speed``/``turn_rate`` while running, zero while halted or the battery
    (``inputs[0]``, Float32, optional) is empty."""

    def __init__(
        self,
        component_name: str,
        inputs: Sequence[Any] | None = None,
        outputs: Sequence[Any] | None = None,
        config: DriverConfig | None = None,
        **kwargs: Any,
    ) -> None:
        require_topic(component_name, outputs, "output", "Twist command")
        super().__init__(component_name, inputs=inputs, outputs=outputs, config=config, **kwargs)
        self.halted = False

    def battery_level(self) -> float | None:
        """The last battery level received, if any."""
        if not self.inputs or not self.callbacks:
            return None
        cb = self.callbacks.get(self.inputs[0].name)
        msg = cb.msg if cb is not None else None
        return None if msg is None else float(msg.data)

    def _execution_step(self) -> None:
        cmd = Twist()
        level = self.battery_level()
        if not self.halted and (level is None or level > 0.0):
            cmd.linear.x = float(self.config.speed)
            cmd.angular.z = float(self.config.turn_rate)
        self.publishers_dict[self.outputs[0].name].publish(cmd)

    @component_action(description={
        "type": "function",
        "function": {"name": "halt", "description": "Stop moving (publish zero velocity)."},
    })
    def halt(self) -> bool:
        """Stop moving."""
        self.halted = True
        return True

    @component_action
    def resume(self) -> bool:
        """Move again."""
        self.halted = False
        return True

    @component_action
    def set_speed(self, speed: float) -> bool:
        """Change the speed (0..2 m/s); False if invalid."""
        return self.set_param("speed", float(speed) if _is_num(speed) else speed)


def _is_num(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)
