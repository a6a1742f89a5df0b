"""What the launcher reports: per-component status rows and the final outcome."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

__all__ = ["ComponentInfo", "LaunchResult"]


@dataclass(frozen=True)
class ComponentInfo:
    """One row of :meth:`Launcher.status` (the CLI's live table).

    Attributes:
        name: component (node) name.
        lifecycle_state: ``unconfigured|inactive|active|finalized``, a transition state
            (``configuring``...), ``unknown`` (not reachable yet) or ``down``.
        health: ``healthy|algorithm_fail|component_fail|system_fail|general_fail`` from the
            last status message, or ``unknown``.
        restarts: process restarts so far (processes mode).
        pid: the process running the component (the launcher's own pid in threads mode),
            None while it is not running.
        phase: supervisor phase: ``running``, ``restarting``, ``gave_up``, ``exited``,
            ``stopping``... (``running`` in threads mode).
        mode: ``threads`` or ``processes``.
        errors: exceptions that escaped the component's callbacks (threads mode).
        heartbeat_age: seconds since the last status message (None: never seen).
    """

    name: str
    lifecycle_state: str
    health: str = "unknown"
    restarts: int = 0
    pid: int | None = None
    phase: str = "running"
    mode: str = "threads"
    errors: int = 0
    heartbeat_age: float | None = None

    def to_dict(self) -> dict[str, Any]:
        """JSON-friendly form."""
        return asdict(self)


@dataclass
class LaunchResult:
    """How :meth:`Launcher.bringup` ended (a failed bring-up raises instead).

    Attributes:
        exit_code: what the process should exit with (0: clean shutdown).
        reason: ``signal`` (SIGINT/SIGTERM), ``stopped`` (stop() called), ``escalated``
            (second signal: children SIGKILLed).
        signal: the signal number that ended the run, if any.
        gave_up: components whose restart budget was spent.
        unclean: components that had to be SIGTERMed/SIGKILLed at shutdown.
        restarts: ``{name: restarts}``.
    """

    exit_code: int = 0
    reason: str = "stopped"
    signal: int | None = None
    gave_up: list[str] = field(default_factory=list)
    unclean: list[str] = field(default_factory=list)
    restarts: dict[str, int] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        """True for a clean end."""
        return self.exit_code == 0
