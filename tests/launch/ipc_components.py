"""Two BaseComponents for the threads-mode in-process delivery tests: ``IpcSource``
publishes its step count (Int32, built from Python data) on ``outputs[0]`` and keeps each
message it published; ``IpcSink`` keeps each message of ``inputs[0]``."""

from __future__ import annotations

import threading
from collections.abc import Sequence
from typing import Any

from attrs import define, field

from sugarcoat.config import BaseComponentConfig, validators
from sugarcoat.core.component import BaseComponent

__all__ = ["IpcConfig", "IpcSink", "IpcSource"]


@define(kw_only=True)
class IpcConfig(BaseComponentConfig):
    """The source's rate."""

    loop_rate: float = field(default=100.0, validator=validators.gt(0.0))


class IpcSource(BaseComponent):
    """Publishes 0, 1, 2... on ``outputs[0]`` (Int32) at ``loop_rate``."""

    def __init__(self, component_name: str, inputs: Sequence[Any] | None = None,
                 outputs: Sequence[Any] | None = None, config: IpcConfig | None = None,
                 **kwargs: Any) -> None:
        super().__init__(component_name, inputs=inputs, outputs=outputs,
                         config=config or IpcConfig(), **kwargs)
        self.sent: list[Any] = []
        self.lock = threading.Lock()

    def _execution_step(self) -> None:
        with self.lock:
            msg = self.publishers_dict[self.outputs[0].name].publish(len(self.sent))
            self.sent.append(msg)


class IpcSink(BaseComponent):
    """Keeps every message of ``inputs[0]``."""

    def __init__(self, component_name: str, inputs: Sequence[Any] | None = None,
                 outputs: Sequence[Any] | None = None, config: IpcConfig | None = None,
                 **kwargs: Any) -> None:
        super().__init__(component_name, inputs=inputs, outputs=outputs,
                         config=config or IpcConfig(), **kwargs)
        self.got: list[Any] = []
        self.lock = threading.Lock()

    def custom_on_configure(self) -> None:
        self.callbacks[self.inputs[0].name].on_callback_execute(self._got)

    def _got(self, msg: Any) -> None:
        with self.lock:
            self.got.append(msg)

    def _execution_step(self) -> None:
        pass
