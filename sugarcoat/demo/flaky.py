"""demo.flaky: a component that fails on purpose — for fallbacks, restarts and supervision."""

from __future__ import annotations

import os
import threading
import time
from collections.abc import Sequence
from typing import Any

from attrs import define, field
from std_msgs.msg import Float32

from sugarcoat.config import BaseComponentConfig, validators
from sugarcoat.core.component import BaseComponent
from sugarcoat.utils import component_action, component_fallback

__all__ = ["FlakyConfig", "FlakyComponent"]


@define(kw_only=True)
class FlakyConfig(BaseComponentConfig):
    """When and how to fail (times in seconds after activation; 0 = never)."""

    loop_rate: float = field(default=10.0, validator=validators.gt(0.0),
                             metadata={"description": "step rate (Hz)"})
    fail_after: float = field(default=2.0, validator=validators.ge(0.0), metadata={
        "description": "s after activation it sets a component failure (0 = never)"})
    raise_in_step: bool = field(default=False, metadata={
        "description": "raise an exception from _execution_step instead of setting the status"})
    crash_after: float = field(default=0.0, validator=validators.ge(0.0), metadata={
        "description": "s after activation the process exits with code 3 (0 = never)"})
    hang_after: float = field(default=0.0, validator=validators.ge(0.0), metadata={
        "description": "s after activation the step blocks forever (0 = never)"})
    fix_works: bool = field(default=True, metadata={
        "description": "fix() clears the fault (false: it tries, fails and returns False)"})
    wear_out: int = field(default=0, validator=validators.ge(0), metadata={
        "description": "from this activation on (1 = the first) the fault is there at once "
                       "and survives a restart: restart() returns False (0 = never)"})


class FlakyComponent(BaseComponent):
    """Counts steps (Float32 on ``outputs[0]`` if given) and fails as configured.

    The fault comes once per activation, ``fail_after`` s after it; ``fix()`` (a fallback)
    clears it, counts ``fixes`` and returns True (with ``fix_works: false`` it fails and
    returns False); a restart re-arms it. From activation ``wear_out`` on, the fault is
    there as soon as it is active and a restart does not clear it (``restart()`` returns
    False), so the fallbacks end up giving up. ``activations`` counts activations.
    """

    def __init__(
        self,
        component_name: str,
        inputs: Sequence[Any] | None = None,
        outputs: Sequence[Any] | None = None,
        config: FlakyConfig | None = None,
        **kwargs: Any,
    ) -> None:
        super().__init__(component_name, inputs=inputs, outputs=outputs, config=config, **kwargs)
        self.count = 0
        self.fixes = 0
        self.activations = 0
        self.faulted = False
        self._fault_done = False
        self._t0 = time.monotonic()
        self._release = threading.Event()

    @property
    def worn_out(self) -> bool:
        """True from activation ``config.wear_out`` on (never with 0)."""
        return 0 < self.config.wear_out <= self.activations

    def custom_on_activate(self) -> None:
        self.activations += 1
        self._t0 = time.monotonic()
        self._fault_done = self.worn_out
        self.faulted = self.worn_out

    def _elapsed_past(self, seconds: float) -> bool:
        return seconds > 0 and time.monotonic() - self._t0 >= seconds

    def _execution_step(self) -> None:
        cfg = self.config
        if self._elapsed_past(cfg.crash_after):
            self.get_logger().error("flaky: crashing on purpose (exit 3)")
            os._exit(3)
        if self._elapsed_past(cfg.hang_after):
            self.get_logger().error("flaky: hanging on purpose")
            # blocks this executor thread until destroy_node() or rclpy shuts down
            while not self._release.wait(0.5):
                if not self.context.ok():
                    break
            return
        self.count += 1
        if self.outputs:
            self.publishers_dict[self.outputs[0].name].publish(Float32(data=float(self.count)))
        if not self._fault_done and self._elapsed_past(cfg.fail_after):
            self._fault_done = True
            self.faulted = True
        if self.faulted:
            if cfg.raise_in_step:
                raise RuntimeError("flaky: fault in step")
            self.health_status.set_fail_component([self.get_name()], msg="flaky: fault")

    @component_fallback
    def fix(self) -> bool:
        """Clear the fault (fails when ``config.fix_works`` is false)."""
        if not self.config.fix_works:
            self.get_logger().warning("flaky: fix() did not help")
            return False
        self.faulted = False
        self.fixes += 1
        self.get_logger().info(f"flaky: fixed ({self.fixes})")
        return True

    @component_action
    def restart(self, wait_time: float | None = None) -> bool:
        """Deactivate and activate again (see BaseComponent.restart); once worn out the
        fault survives it and this returns False."""
        ok = super().restart(wait_time)
        if ok and self.worn_out:
            self.get_logger().warning("flaky: restarted, but the fault is still there")
            return False
        return ok

    @component_action
    def fail_now(self) -> bool:
        """Set a component failure at once."""
        self.faulted = True
        self._fault_done = True
        self.health_status.set_fail_component([self.get_name()], msg="flaky: fail_now")
        return True

    def destroy_node(self) -> None:
        """Release a hung step, then destroy."""
        self._release.set()
        super().destroy_node()
