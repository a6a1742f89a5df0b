"""SIGINT/SIGTERM handling of a blocking ``bringup``: shut down, then escalate."""

from __future__ import annotations

import logging
import os
import signal
import threading
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from sugarcoat.launch.backend import LauncherBackend

__all__ = ["SignalHandling"]

_log = logging.getLogger("sugarcoat.launch")


class SignalHandling:
    """First signal: orderly shutdown; second: kill every component; third: exit."""

    # the Launcher's state this part uses
    _backend: LauncherBackend | None
    _stop_requested: threading.Event
    _escalated: threading.Event
    request_shutdown: Callable[..., None]

    def _on_signal(self, signum: int, _frame: Any) -> None:
        if not self._stop_requested.is_set():
            _log.info("signal %d: shutting down (again to force)", signum)
            self.request_shutdown(signum)
            return
        if not self._escalated.is_set():
            _log.warning("signal %d again: killing every component", signum)
            self._escalated.set()
            if self._backend is not None:
                self._backend.kill_now()
            return
        os._exit(130)

    def _install_signals(self) -> dict[int, Any]:
        if threading.current_thread() is not threading.main_thread():
            return {}
        try:
            from rclpy.signals import uninstall_signal_handlers

            uninstall_signal_handlers()
        except Exception:  # noqa: S110 - rclpy without signal handlers
            pass
        previous = {}
        for sig in (signal.SIGINT, signal.SIGTERM):
            previous[sig] = signal.signal(sig, self._on_signal)
        return previous

    @staticmethod
    def _restore_signals(previous: dict[int, Any]) -> None:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
