"""demo.battery: a battery whose level drains over time (Float32 on outputs[0])."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from attrs import define, field
from std_msgs.msg import Float32

from sugarcoat.config import BaseComponentConfig, validators
from sugarcoat.core.component import BaseComponent
from sugarcoat.core.ports import AllowedTopics
from sugarcoat.utils import component_action

from ._common import StepClock, require_topic

__all__ = ["BatteryConfig", "BatterySimulator"]


@define(kw_only=True)
class BatteryConfig(BaseComponentConfig):
    """Battery simulation settings."""

    loop_rate: float = field(default=10.0, validator=validators.gt(0.0),
                             metadata={"description": "publish rate (Hz)"})
    initial_level: float = field(default=100.0, validator=validators.in_range(0.0, 100.0),
                                 metadata={"description": "level at activation (%)"})
    drain_per_second: float = field(default=1.5, validator=validators.ge(0.0),
                                    metadata={"description": "drain (% per second)"})
    min_level: float = field(default=0.0, validator=validators.in_range(0.0, 100.0),
                             metadata={"description": "the level never goes below this"})


class BatterySimulator(BaseComponent):
    """Publishes a draining battery level (%) on ``outputs[0]`` (Float32)."""

    allowed_outputs = [AllowedTopics("level", ["Float32"], number_required=0, number_optional=8)]

    def __init__(
        self,
        component_name: str,
        inputs: Sequence[Any] | None = None,
        outputs: Sequence[Any] | None = None,
        config: BatteryConfig | None = None,
        **kwargs: Any,
    ) -> None:
        require_topic(component_name, outputs, "output", "Float32 battery level")
        super().__init__(component_name, inputs=inputs, outputs=outputs, config=config, **kwargs)
        self.level = self.config.initial_level
        self._steps = StepClock()

    def custom_on_activate(self) -> None:
        self._steps.restart()

    def _execution_step(self) -> None:
        dt = self._steps.elapsed()
        self.level = max(self.config.min_level, self.level - self.config.drain_per_second * dt)
        self.publishers_dict[self.outputs[0].name].publish(Float32(data=float(self.level)))

    @component_action(description={
        "type": "function",
        "function": {"name": "recharge", "description": "Set the battery level (0..100)."},
    })
    def recharge(self, level: float = 100.0) -> bool:
        """Set the level (0..100); False for a value out of range."""
        if isinstance(level, bool) or not isinstance(level, int | float) or not 0 <= level <= 100:
            self.get_logger().warning(f"recharge: level {level!r} not in 0..100")
            return False
        self.level = float(level)
        return True

    @component_action
    def set_drain(self, rate: float) -> bool:
        """Change the drain rate (% per second, >= 0); False if invalid."""
        return self.set_param("drain_per_second", float(rate) if _is_num(rate) else rate)


def _is_num(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)
