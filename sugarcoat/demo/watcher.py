"""demo.watcher: an event-driven component that reports threshold crossings as Strings."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from attrs import define, field
from std_msgs.msg import String

from sugarcoat.config import BaseComponentConfig
from sugarcoat.core.component import BaseComponent
from sugarcoat.core.run_types import ComponentRunType
from sugarcoat.utils import component_action

from ._common import require_topic

__all__ = ["WatcherConfig", "ThresholdWatcher"]


@define(kw_only=True)
class WatcherConfig(BaseComponentConfig):
    """Threshold settings."""

    threshold: float = field(default=20.0, metadata={"description": "the threshold"})
    above: bool = field(
        default=False,
        metadata={"description": "alert when the value is above (else below) the threshold"},
    )


class ThresholdWatcher(BaseComponent):
    """On each Float32 on ``inputs[0]``: when the value enters or leaves the alert zone
    (below the threshold, or above it with ``above``), publish a String on ``outputs[0]``:
    ``"alert: <value> below <threshold>"`` / ``"clear: <value> not below <threshold>"``.
    The first message publishes only if it is already in the alert zone."""

    default_run_type = ComponentRunType.EVENT

    def __init__(
        self,
        component_name: str,
        inputs: Sequence[Any] | None = None,
        outputs: Sequence[Any] | None = None,
        config: WatcherConfig | None = None,
        **kwargs: Any,
    ) -> None:
        require_topic(component_name, inputs, "input", "Float32 value")
        require_topic(component_name, outputs, "output", "String alert")
        super().__init__(component_name, inputs=inputs, outputs=outputs, config=config, **kwargs)
        self.in_alert: bool | None = None
        self.crossings = 0

    def custom_on_activate(self) -> None:
        self.in_alert = None

    def _execution_step(self) -> None:
        msg = self.callbacks[self.inputs[0].name].msg
        if msg is None:
            return
        value, th = float(msg.data), self.config.threshold
        alert = value > th if self.config.above else value < th
        if self.in_alert is None and not alert:
            self.in_alert = False
            return
        if alert == self.in_alert:
            return
        self.in_alert = alert
        self.crossings += 1
        word = "above" if self.config.above else "below"
        text = f"alert: {value:g} {word} {th:g}" if alert else f"clear: {value:g} not {word} {th:g}"
        self.publishers_dict[self.outputs[0].name].publish(String(data=text))

    @component_action
    def set_threshold(self, value: float) -> bool:
        """Change the threshold; False if not a number."""
        if isinstance(value, bool) or not isinstance(value, int | float):
            return False
        return self.set_param("threshold", float(value))
