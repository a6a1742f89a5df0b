"""A test component whose activation takes ``activate_delay`` seconds (activation timeout)."""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

from attrs import define, field

from sugarcoat.config import BaseComponentConfig
from sugarcoat.core.component import BaseComponent

__all__ = ["SlowActivation", "SlowConfig"]


@define(kw_only=True)
class SlowConfig(BaseComponentConfig):
    """How long activation blocks."""

    activate_delay: float = field(default=5.0)


class SlowActivation(BaseComponent):
    """Blocks in ``custom_on_activate`` (stands for a driver waiting on hardware)."""

    def __init__(self, component_name: str, inputs: Sequence[Any] | None = None,
                 outputs: Sequence[Any] | None = None, config: SlowConfig | None = None,
                 **kwargs: Any) -> None:
        super().__init__(component_name, inputs=inputs, outputs=outputs, config=config, **kwargs)

    def custom_on_activate(self) -> None:
        time.sleep(self.config.activate_delay)  # the slow hardware this component stands for
