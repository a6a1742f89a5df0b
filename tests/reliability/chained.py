"""``Link``: a quiet component that records its lifecycle hooks, for the shutdown-chain test
(system files name it ``tests.reliability.chained:Link``).

Each hook appends one JSON line ``{"name", "hook", "t"}`` (``t``: CLOCK_MONOTONIC, shared
by every process of the machine) to ``config.record``.
"""

from __future__ import annotations

import json
import time
from collections.abc import Sequence
from typing import Any

from attrs import define, field

from sugarcoat.config import BaseComponentConfig
from sugarcoat.core.component import BaseComponent

__all__ = ["LinkConfig", "Link"]


@define(kw_only=True)
class LinkConfig(BaseComponentConfig):
    """Where to record."""

    record: str = field(default="", metadata={"description": "JSON lines file ('' = none)"})


class Link(BaseComponent):
    """Steps at ``loop_rate`` doing nothing; records activate/deactivate/shutdown."""

    def __init__(self, component_name: str, inputs: Sequence[Any] | None = None,
                 outputs: Sequence[Any] | None = None, config: LinkConfig | None = None,
                 **kwargs: Any) -> None:
        super().__init__(component_name, inputs=inputs, outputs=outputs, config=config,
                         **kwargs)

    def _record(self, hook: str) -> None:
        if self.config.record:
            line = json.dumps({"name": self.get_name(), "hook": hook, "t": time.monotonic()})
            with open(self.config.record, "a", encoding="utf-8") as fh:
                fh.write(line + "\n")

    def custom_on_activate(self) -> None:
        self._record("activate")

    def custom_on_deactivate(self) -> None:
        self._record("deactivate")

    def custom_on_shutdown(self) -> None:
        self._record("shutdown")

    def _execution_step(self) -> None:
        pass
