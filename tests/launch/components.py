"""Small lifecycle components for the launcher tests (raw rclpy, no BaseComponent).

``TestNode`` publishes a ComponentStatus heartbeat on ``<node>/status`` (with
``lifecycle_state``) like BaseComponent does, and misbehaves on request through its config:

- ``heartbeat_rate`` (Hz, 0: none), ``configure_delay`` / ``activate_delay`` (s, block
  inside the transition), ``fail_configure`` (return FAILURE),
- ``deactivate_delay`` (s, blocks inside on_deactivate),
- ``exit_on_configure`` (exit code: ``os._exit`` inside on_configure),
- ``crash_after`` (s after activate: ``os._exit(crash_code)``),
- ``raise_in_timer`` (a timer callback raising RuntimeError once activated),
- ``record``: a file path; each transition callback appends
  ``{"name", "cb", "phase": "begin"|"end", "t": time.monotonic(), "pid"}`` as a JSON line
  (CLOCK_MONOTONIC is system-wide on Linux: times compare across processes).
"""

from __future__ import annotations

import json
import os
import time
from typing import Any

from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn

from sugarcoat.core.rclpy_adapter import state_label

__all__ = ["TestNode"]

_IDS = {"unconfigured": 1, "inactive": 2, "active": 3, "finalized": 4}


class TestNode(LifecycleNode):
    """A lifecycle node with a heartbeat and configurable failures."""

    __test__ = False  # not a pytest class

    def __init__(self, component_name: str, config: dict[str, Any] | None = None,
                 **kwargs: Any) -> None:
        super().__init__(component_name, **kwargs)
        from sugarcoat_interfaces.msg import ComponentStatus

        self.cfg: dict[str, Any] = dict(config or {})
        self._status_cls = ComponentStatus
        self._status_pub = self.create_publisher(ComponentStatus, f"{component_name}/status", 1)
        rate = float(self.cfg.get("heartbeat_rate", 4.0))
        self._hb = self.create_timer(1.0 / rate, self._beat) if rate > 0 else None
        self._extra_timers: list[Any] = []
        self.timer_calls = 0

    def _record(self, cb: str, phase: str) -> None:
        path = self.cfg.get("record")
        if path:
            line = {"name": self.get_name(), "cb": cb, "phase": phase, "t": time.monotonic(),
                    "pid": os.getpid()}
            with open(path, "a", encoding="utf-8") as fh:
                fh.write(json.dumps(line) + "\n")

    def _beat(self) -> None:
        msg = self._status_cls()
        msg.status = 0
        msg.lifecycle_state = _IDS.get(state_label(self), 0)
        self._status_pub.publish(msg)

    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._record("configure", "begin")
        if "exit_on_configure" in self.cfg:
            os._exit(int(self.cfg["exit_on_configure"]))
        time.sleep(float(self.cfg.get("configure_delay", 0.0)))
        if self.cfg.get("fail_configure"):
            return TransitionCallbackReturn.FAILURE
        self._record("configure", "end")
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._record("activate", "begin")
        time.sleep(float(self.cfg.get("activate_delay", 0.0)))
        if "crash_after" in self.cfg:
            code = int(self.cfg.get("crash_code", 3))
            self._extra_timers.append(
                self.create_timer(float(self.cfg["crash_after"]) or 0.001, lambda: os._exit(code))
            )
        if self.cfg.get("raise_in_timer"):
            self._extra_timers.append(self.create_timer(0.02, self._raise))
        self._record("activate", "end")
        return TransitionCallbackReturn.SUCCESS

    def _raise(self) -> None:
        self.timer_calls += 1
        raise RuntimeError("boom from a timer")

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._record("deactivate", "begin")
        time.sleep(float(self.cfg.get("deactivate_delay", 0.0)))
        for timer in self._extra_timers:
            self.destroy_timer(timer)
        self._extra_timers.clear()
        self._record("deactivate", "end")
        return TransitionCallbackReturn.SUCCESS

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._record("shutdown", "end")
        return TransitionCallbackReturn.SUCCESS
