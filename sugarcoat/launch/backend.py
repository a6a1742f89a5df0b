"""What the Launcher needs of a backend: :class:`LauncherBackend`.

:class:`~sugarcoat.launch.threads_backend.ThreadsBackend` (components in this process) and
:class:`~sugarcoat.launch.processes_backend.ProcessesBackend` (one process per component)
implement it; the Launcher, its control-plane and give-up collaborators use nothing else.
"""

from __future__ import annotations

import threading
from concurrent.futures import Future
from typing import TYPE_CHECKING, Any, Protocol

if TYPE_CHECKING:
    from sugarcoat.launch.ordering import DependencyGraph
    from sugarcoat.launch.results import ComponentInfo

__all__ = ["LauncherBackend"]


class LauncherBackend(Protocol):
    """A way to run the components of a launcher.

    Attributes:
        mode: ``threads`` or ``processes``.
        context: the rclpy context the Monitor and the control plane use.
        node: the launcher's own node (processes mode), None without one.
        gave_up: components that gave up for good (their restarts exhausted).
    """

    mode: str
    context: Any
    node: Any
    gave_up: list[str]

    def add_node(self, node: Any) -> None:
        """Spin an extra node (the Monitor) alongside the components."""
        ...

    def start(self, graph: DependencyGraph, to_activate: list[str], timeout: float,
              abort: Any = None) -> dict[str, float]:
        """Bring the components up in order; ``{name: time it became ready}``."""
        ...

    def stop(self, graph: DependencyGraph, grace: float,
             escalated: threading.Event | None = None) -> list[str]:
        """Take everything down in reverse order; the components not stopped cleanly."""
        ...

    def kill_now(self) -> None:
        """The second signal: end every component now."""
        ...

    def close(self) -> None:
        """Release every thread, node and context the backend made."""
        ...

    def request(self, name: str, kind: str, wait_time: float = 0.0) -> Future[bool]:
        """``start`` | ``stop`` | ``restart`` one component."""
        ...

    def status(self) -> dict[str, ComponentInfo]:
        """One row per component."""
        ...
