"""Small components for the benchmarks (importable in child processes as ``bench._components``)."""

from __future__ import annotations

import threading
import time
from collections.abc import Sequence
from typing import Any

from attrs import define, field

from sugarcoat.config import BaseComponentConfig, validators
from sugarcoat.core.component import BaseComponent
from sugarcoat.utils import component_action

__all__ = ["IdleConfig", "IdleComponent", "LatencySink"]


@define(kw_only=True)
class IdleConfig(BaseComponentConfig):
    """A component that does (almost) nothing: a slow loop."""

    loop_rate: float = field(default=1.0, validator=validators.gt(0.0))


class IdleComponent(BaseComponent):
    """Timed at ``loop_rate`` with an empty step; publishes nothing but its status."""

    def __init__(self, component_name: str, inputs: Sequence[Any] | None = None,
                 outputs: Sequence[Any] | None = None, config: IdleConfig | None = None,
                 **kwargs: Any) -> None:
        super().__init__(component_name, inputs=inputs, outputs=outputs, config=config, **kwargs)

    def _execution_step(self) -> None:
        return None


class LatencySink(IdleComponent):
    """Records ``perf_counter() - sent`` on the first line of its action ``on_sample``."""

    def __init__(self, component_name: str, **kwargs: Any) -> None:
        super().__init__(component_name, **kwargs)
        self.samples: list[float] = []
        self.cond = threading.Condition()

    @component_action
    def on_sample(self, sent: float) -> bool:
        """Record the latency of one message (its data is the perf_counter at publish)."""
        dt = time.perf_counter() - sent
        with self.cond:
            self.samples.append(dt)
            self.cond.notify_all()
        return True
