"""The launcher's side of the control plane: the system's run lock and the server."""

from __future__ import annotations

import logging
from typing import Any

from sugarcoat.launch.backend import LauncherBackend
from sugarcoat.launch.description import ComponentSpec

__all__ = ["ControlServing"]

_log = logging.getLogger("sugarcoat.launch")


class ControlServing:
    """Claims the run lock of this system part and serves the control plane."""

    # the Launcher's state this part uses
    name: str
    host: str
    _components: list[Any]
    _control: Any
    _control_enabled: bool
    _exclusive: bool
    _multiprocessing: bool | None
    _run_lock: Any

    def _claim_system(self) -> None:
        """Take this system part's run lock (see :mod:`sugarcoat.control.lock`)."""
        if self._control_enabled and self._run_lock is None:
            from sugarcoat.control.lock import claim

            self._run_lock = claim(self.name, self.host, self._exclusive)

    def _start_control(self, backend: LauncherBackend) -> None:
        """Serve the control plane (only when this launcher holds the system's lock)."""
        if self._run_lock is not None:
            from sugarcoat.control.server import ControlServer

            hosted = {s.name: s.fqn for s in self._components
                      if isinstance(s, ComponentSpec)} if self._multiprocessing else {}
            try:
                self._control = ControlServer.serve(self, backend, hosted)
            except ImportError as exc:  # interfaces wheel older than the package
                _log.warning("control plane not served (%s): run make setup", exc)
