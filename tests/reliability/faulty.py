"""Components that misbehave on request, for the fault tests (system files name them as
``tests.reliability.faulty:Sink`` and ``tests.reliability.faulty:Fragile``).

``Sink`` (event run type): for every input message it decodes the data and publishes a
String ``"<topic>|<summary>"`` on ``outputs[0]`` (summary: ``shape=HxW`` for arrays, the
repr of floats/strings cut to 40 chars, ``len=N`` for bytes). A String input equal to
``config.raise_on`` makes the input callback raise (→ component failure).
Actions: ``explode()`` raises, ``ping()`` returns True, ``fix()`` (fallback) clears the
failure.

``Stepper`` (timed): counts steps (Float32 on ``outputs[0]``); after ``arm()`` every
``_execution_step`` raises until the fallback ``fix()`` disarms it.

``Hanger`` (timed): after ``hang_now()`` its next step blocks its executor thread until
it is deactivated or destroyed — never, with ``config.stubborn`` (its heartbeat stops; in
processes mode the supervisor sees the hang). ``ping()`` returns True.

``Fragile`` (timed): ``fail_now()`` sets a component failure; its fallback
``bad_fix()`` raises every time (→ retries, then give-up).
"""

from __future__ import annotations

import threading
from collections.abc import Sequence
from typing import Any

import numpy as np
from attrs import define, field
from std_msgs.msg import Float32, String

from sugarcoat.config import BaseComponentConfig
from sugarcoat.core.component import BaseComponent
from sugarcoat.core.run_types import ComponentRunType
from sugarcoat.utils import component_action, component_fallback

__all__ = ["SinkConfig", "Sink", "Fragile", "HangerConfig", "Hanger", "Stepper"]


@define(kw_only=True)
class SinkConfig(BaseComponentConfig):
    """``raise_on``: a String input equal to this raises in the input callback."""

    raise_on: str = field(default="boom", metadata={"description": "poison string"})


def _summary(value: Any) -> str:
    if isinstance(value, np.ndarray):
        return "shape=" + "x".join(str(d) for d in value.shape)
    if isinstance(value, bytes | bytearray):
        return f"len={len(value)}"
    return repr(value)[:40]


class Sink(BaseComponent):
    """See the module doc."""

    default_run_type = ComponentRunType.EVENT

    def __init__(self, component_name: str, inputs: Sequence[Any] | None = None,
                 outputs: Sequence[Any] | None = None, config: SinkConfig | None = None,
                 **kwargs: Any) -> None:
        super().__init__(component_name, inputs=inputs, outputs=outputs, config=config, **kwargs)
        self.seen = 0
        self.fixes = 0

    def _execution_step(self) -> None:
        topic = self.triggering_topic
        cb = self.callbacks[topic]
        raw = cb.msg
        if isinstance(raw, String) and raw.data == self.config.raise_on:
            raise RuntimeError(f"poison message on {topic}")
        value = cb.get_output()
        self.seen += 1
        if self.outputs:
            self.publishers_dict[self.outputs[0].name].publish(f"{topic}|{_summary(value)}")

    @component_action
    def explode(self) -> bool:
        """Raise, always."""
        raise RuntimeError("explode() on purpose")

    @component_action
    def ping(self) -> bool:
        """Answer True."""
        return True

    @component_fallback
    def fix(self) -> bool:
        """Clear the failure."""
        self.fixes += 1
        self.get_logger().info(f"sink: fixed ({self.fixes})")
        return True


class Fragile(BaseComponent):
    """See the module doc."""

    def __init__(self, component_name: str, config: BaseComponentConfig | None = None,
                 **kwargs: Any) -> None:
        super().__init__(component_name, config=config, **kwargs)
        self.attempts = 0

    def _execution_step(self) -> None:
        pass

    @component_action
    def fail_now(self) -> bool:
        """Set a component failure."""
        self.health_status.set_fail_component([self.get_name()], msg="fragile: fail_now")
        return True

    @component_fallback
    def bad_fix(self) -> bool:
        """Raise, always."""
        self.attempts += 1
        self.get_logger().warning(f"fragile: bad_fix attempt {self.attempts}")
        raise RuntimeError(f"bad_fix attempt {self.attempts} failed")


@define(kw_only=True)
class HangerConfig(BaseComponentConfig):
    """``stubborn``: the hung step ignores deactivation, destruction and shutdown;
    ``block_deactivate``: after ``hang_now()`` the deactivation itself never returns."""

    stubborn: bool = field(default=False, metadata={"description": "never return"})
    block_deactivate: bool = field(default=False,
                                   metadata={"description": "deactivate never returns"})


class Hanger(BaseComponent):
    """See the module doc."""

    def __init__(self, component_name: str, config: HangerConfig | None = None,
                 **kwargs: Any) -> None:
        super().__init__(component_name, config=config, **kwargs)
        self._hang = threading.Event()
        self._release = threading.Event()

    def _execution_step(self) -> None:
        if self._hang.is_set() and not self.config.block_deactivate:
            self.get_logger().error("hanger: blocking the executor on purpose")
            if self.config.stubborn:
                threading.Event().wait()  # forever: only the process's end stops it
            while not self._release.wait(0.2):
                if not self.context.ok():
                    break

    def custom_on_deactivate(self) -> None:
        if self.config.block_deactivate and self._hang.is_set():
            self.get_logger().error("hanger: blocking the deactivation on purpose")
            threading.Event().wait()  # forever
        self._release.set()

    @component_action
    def hang_now(self) -> bool:
        """Block the executor from the next step on."""
        self._hang.set()
        return True

    @component_action
    def ping(self) -> bool:
        """Answer True."""
        return True

    def destroy_node(self) -> None:
        """Release a hung step, then destroy."""
        self._release.set()
        super().destroy_node()


class Stepper(BaseComponent):
    """See the module doc."""

    def __init__(self, component_name: str, outputs: Sequence[Any] | None = None,
                 config: BaseComponentConfig | None = None, **kwargs: Any) -> None:
        super().__init__(component_name, outputs=outputs, config=config, **kwargs)
        self.count = 0
        self.armed = False
        self.fixes = 0

    def _execution_step(self) -> None:
        if self.armed:
            raise RuntimeError("stepper: fault in step")
        self.count += 1
        if self.outputs:
            self.publishers_dict[self.outputs[0].name].publish(Float32(data=float(self.count)))

    @component_action
    def arm(self) -> bool:
        """Make the steps raise."""
        self.armed = True
        return True

    @component_fallback
    def fix(self) -> bool:
        """Disarm."""
        self.armed = False
        self.fixes += 1
        self.get_logger().info(f"stepper: fixed ({self.fixes})")
        return True
