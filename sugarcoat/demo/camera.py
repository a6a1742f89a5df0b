"""demo.camera and demo.brightness: a camera whose scene darkens (dusk), and a component
that measures the brightness of its images.

``demo.camera`` publishes an RGB ``sensor_msgs/Image`` on ``outputs[0]``: a gradient whose
scene light falls by ``dusk_per_second`` (% per second) from ``initial_light`` down to
``min_light``; its mean pixel value is the light times the camera's ``gain`` (clipped).
``demo.brightness`` publishes the mean pixel value of each image on ``outputs[0]``
(Float32, % of full scale). In processes mode the images go from one component process
to the other through shared memory (``launch.shm_delivery``).
"""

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

__all__ = ["BrightnessConfig", "BrightnessMeter", "CameraConfig", "CameraSimulator"]


@define(kw_only=True)
class CameraConfig(BaseComponentConfig):
    """Camera simulation settings."""

    loop_rate: float = field(default=15.0, validator=validators.in_range(0.1, 60.0),
                             metadata={"description": "frames per second"})
    width: int = field(default=320, validator=validators.in_range(8, 1920),
                       metadata={"description": "image width (px)"})
    height: int = field(default=240, validator=validators.in_range(8, 1080),
                        metadata={"description": "image height (px)"})
    initial_light: float = field(default=80.0, validator=validators.in_range(0.0, 100.0),
                                 metadata={"description": "scene light at activation (%)"})
    dusk_per_second: float = field(default=5.0, validator=validators.ge(0.0),
                                   metadata={"description": "light lost (% per second)"})
    min_light: float = field(default=0.0, validator=validators.in_range(0.0, 100.0),
                             metadata={"description": "the light never falls below this"})
    gain: float = field(default=1.0, validator=validators.in_range(0.1, 16.0),
                        metadata={"description": "sensor gain (pixel = light × gain)"})


class CameraSimulator(BaseComponent):
    """Publishes ``width`` × ``height`` rgb8 images of a darkening scene on ``outputs[0]``."""

    allowed_outputs = [AllowedTopics("image", ["Image"], number_required=0, number_optional=4)]

    def __init__(
        self,
        component_name: str,
        inputs: Sequence[Any] | None = None,
        outputs: Sequence[Any] | None = None,
        config: CameraConfig | None = None,
        **kwargs: Any,
    ) -> None:
        require_topic(component_name, outputs, "output", "Image")
        super().__init__(component_name, inputs=inputs, outputs=outputs, config=config, **kwargs)
        import numpy as np

        self.light = self.config.initial_light
        self._steps = StepClock()
        w, h = self.config.width, self.config.height
        # a fixed gradient of mean 0.5, scaled by light and gain at each frame
        ramp = np.linspace(0.0, 1.0, w, dtype=np.float32)[None, :, None]
        self._pattern = np.broadcast_to(ramp, (h, w, 3)).copy()

    def custom_on_activate(self) -> None:
        self._steps.restart()

    def _execution_step(self) -> None:
        import numpy as np
        from sensor_msgs.msg import Image

        dt = self._steps.elapsed()
        self.light = max(self.config.min_light, self.light - self.config.dusk_per_second * dt)
        scale = 2.55 * self.light * self.config.gain  # mean pixel = light × gain (% of 255)
        frame = np.clip(self._pattern * (2.0 * scale), 0.0, 255.0).astype(np.uint8)
        img = Image(height=self.config.height, width=self.config.width, encoding="rgb8",
                    step=self.config.width * 3)
        img.data = frame.tobytes()
        self.publishers_dict[self.outputs[0].name].publish(img, frame_id="camera")

    @component_action(description={
        "type": "function",
        "function": {"name": "set_gain", "description": "Set the sensor gain (0.1..16)."},
    })
    def set_gain(self, gain: float) -> bool:
        """Change the gain (0.1..16); False if invalid."""
        ok = isinstance(gain, int | float) and not isinstance(gain, bool)
        return self.set_param("gain", float(gain) if ok else gain)


@define(kw_only=True)
class BrightnessConfig(BaseComponentConfig):
    """Brightness meter settings (none but the base ones)."""


class BrightnessMeter(BaseComponent):
    """Publishes the mean pixel value (% of 255) of each image of ``inputs[0]`` on
    ``outputs[0]`` (Float32); runs on each image (event-driven)."""

    allowed_inputs = [AllowedTopics("image", ["Image"], number_required=0, number_optional=1)]
    allowed_outputs = [AllowedTopics("brightness", ["Float32"], number_required=0,
                                     number_optional=1)]

    def __init__(
        self,
        component_name: str,
        inputs: Sequence[Any] | None = None,
        outputs: Sequence[Any] | None = None,
        config: BrightnessConfig | None = None,
        **kwargs: Any,
    ) -> None:
        require_topic(component_name, inputs, "input", "Image")
        require_topic(component_name, outputs, "output", "Float32 brightness")
        super().__init__(component_name, inputs=inputs, outputs=outputs,
                         config=config or BrightnessConfig(), **kwargs)
        self.images = 0

    def custom_on_configure(self) -> None:
        self.callbacks[self.inputs[0].name].on_callback_execute(self._measure)

    def _measure(self, msg: Any) -> None:
        import numpy as np

        self.images += 1
        pixels = np.frombuffer(msg.data, dtype=np.uint8)
        mean = float(pixels.mean()) * 100.0 / 255.0 if pixels.size else 0.0
        self.publishers_dict[self.outputs[0].name].publish(Float32(data=mean))

    def _execution_step(self) -> None:
        """Nothing on the timer: the work is done on each image."""
