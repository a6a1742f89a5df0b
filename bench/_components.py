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

__all__ = ["IdleConfig", "IdleComponent", "LatencySink", "ImageConfig", "ImageSource", "ImageSink"]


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


@define(kw_only=True)
class ImageConfig(BaseComponentConfig):
    """P7: the image source's rate and the sink's result file."""

    loop_rate: float = field(default=30.0, validator=validators.gt(0.0))
    out_file: str = field(default="")


class ImageSource(BaseComponent):
    """P7: publishes a 640×480 RGB ``sensor_msgs/Image`` on ``outputs[0]`` at ``loop_rate``,
    its header stamp the wall clock at publish."""

    def __init__(self, component_name: str, inputs: Sequence[Any] | None = None,
                 outputs: Sequence[Any] | None = None, config: ImageConfig | None = None,
                 **kwargs: Any) -> None:
        super().__init__(component_name, inputs=inputs, outputs=outputs, config=config, **kwargs)
        from sensor_msgs.msg import Image

        self._img = Image(height=480, width=640, encoding="rgb8", step=640 * 3)
        self._img.data = bytes(640 * 480 * 3)

    def _execution_step(self) -> None:
        t = time.time_ns()
        self._img.header.stamp.sec, self._img.header.stamp.nanosec = divmod(t, 1_000_000_000)
        self.publishers_dict[self.outputs[0].name].publish(self._img)

    def custom_on_deactivate(self) -> None:
        local = self.publishers_dict[self.outputs[0].name].local
        if self.config.out_file and local is not None:  # how its publishes went
            import json

            counts = {k: getattr(local, k) for k in ("in_process", "shared_memory", "via_dds")
                      if hasattr(local, k)}
            with open(self.config.out_file, "w", encoding="utf-8") as fh:
                json.dump(counts, fh)


class ImageSink(IdleComponent):
    """P7: records publish → callback latency (ms, from the header stamp) of ``inputs[0]``
    and writes them as JSON to ``config.out_file`` on deactivate."""

    def __init__(self, component_name: str, config: ImageConfig | None = None,
                 **kwargs: Any) -> None:
        super().__init__(component_name, config=config, **kwargs)
        self.latencies: list[float] = []

    def custom_on_configure(self) -> None:
        self.callbacks[self.inputs[0].name].on_callback_execute(self._got)

    def _got(self, msg: Any) -> None:
        sent = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        self.latencies.append((time.time_ns() - sent) / 1e6)

    def custom_on_deactivate(self) -> None:
        if self.config.out_file:
            import json

            from sugarcoat.io.shm_delivery import registered

            shm = registered(self.subscription(self.inputs[0].name))
            counts = {k: getattr(shm, k) for k in ("delivered", "dropped", "overrun",
                                                    "refused")} if shm is not None else {}
            with open(self.config.out_file, "w", encoding="utf-8") as fh:
                json.dump({"latencies": self.latencies, "shm": counts}, fh)
