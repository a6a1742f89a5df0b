"""Restart policy of supervised component processes (pure Python, no ROS)."""

from __future__ import annotations

import time
from collections import deque
from dataclasses import dataclass, field
from typing import Any

from sugarcoat.errors import LaunchError

__all__ = ["RestartPolicy", "RestartTracker", "POLICIES"]

POLICIES = ("never", "on-failure", "always")


@dataclass(frozen=True)
class RestartPolicy:
    """What happens when a component process dies or hangs.

    Args:
        policy: ``never`` | ``on-failure`` (exit code != 0, a signal, or a hang) |
            ``always`` (also a clean exit 0 while the system runs).
        max_restarts: restarts allowed within ``window`` seconds; one more failure gives up.
        window: sliding window, seconds.
        backoff: delay before the first restart in the window, doubled for each further
            restart up to ``max_backoff``. ``0`` restarts at once every time.
        max_backoff: upper bound of the delay, seconds.
    """

    policy: str = "on-failure"
    max_restarts: int = 3
    window: float = 60.0
    backoff: float = 0.5
    max_backoff: float = 8.0

    def __post_init__(self) -> None:
        if self.policy not in POLICIES:
            raise LaunchError(
                f"unknown restart policy {self.policy!r}",
                path="launch.restart.policy",
                expected=" | ".join(POLICIES),
                got=self.policy,
            )
        for name in ("window", "backoff", "max_backoff"):
            if getattr(self, name) < 0:
                raise LaunchError(
                    f"restart {name} must be >= 0",
                    path=f"launch.restart.{name}",
                    expected=">= 0",
                    got=getattr(self, name),
                )
        if self.max_restarts < 0:
            raise LaunchError(
                "max_restarts must be >= 0",
                path="launch.restart.max_restarts",
                expected=">= 0",
                got=self.max_restarts,
            )

    @classmethod
    def from_dict(cls, data: dict[str, Any] | None) -> RestartPolicy:
        """Build from the system file's ``launch.restart`` table."""
        return cls(**(data or {}))

    def to_dict(self) -> dict[str, Any]:
        """The ``launch.restart`` table form."""
        return {
            "policy": self.policy,
            "max_restarts": self.max_restarts,
            "window": self.window,
            "backoff": self.backoff,
            "max_backoff": self.max_backoff,
        }

    def should_restart(self, exit_code: int | None, hung: bool = False) -> bool:
        """Whether this kind of end asks for a restart (ignoring the budget)."""
        if self.policy == "never":
            return False
        if self.policy == "always":
            return True
        return hung or exit_code is None or exit_code != 0

    def delay(self, nth: int) -> float:
        """Delay before the ``nth`` restart (1-based) within the window."""
        if nth <= 0:
            return 0.0
        return min(self.backoff * (2 ** (nth - 1)), self.max_backoff)


@dataclass
class RestartTracker:
    """Counts one component's restarts in the sliding window and says what to do next."""

    policy: RestartPolicy
    times: deque[float] = field(default_factory=deque)
    total: int = 0
    gave_up: bool = False

    def next_restart(
        self, exit_code: int | None, hung: bool = False, now: float | None = None
    ) -> float | None:
        """Record a failure; return the delay before restarting, or None (don't / give up).

        Sets ``gave_up`` when the budget of ``max_restarts`` in ``window`` is spent.
        """
        if not self.policy.should_restart(exit_code, hung):
            return None
        now = time.monotonic() if now is None else now
        while self.times and now - self.times[0] > self.policy.window:
            self.times.popleft()
        if len(self.times) >= self.policy.max_restarts:
            self.gave_up = True
            return None
        self.times.append(now)
        self.total += 1
        return self.policy.delay(len(self.times))
