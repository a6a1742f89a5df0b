"""A failed configure/activate heals like any failure (upstream's behaviour).

When ``configure`` or ``activate`` raises, the component

1. reports a component failure (``set_fail_component([node], msg="configure failed: …")``),
   published on ``<node>/status`` at once (the status publisher and the fallback runner
   survive a failed configure, the other entities are torn down);
2. runs its fallbacks (the runner ticks at ``fallback_rate`` while the status is a failure:
   ``restart`` / ``start`` retry the transition themselves);
3. retries the failed transition itself, ``transition_retries`` times (a class attribute
   of the component, default 3), one every ``1 / fallback_rate`` seconds, while the
   component is still in the state the transition starts from.

A successful transition resets the count and clears the failure it reported.
"""

from __future__ import annotations

import threading
from typing import Any

from sugarcoat.protocol.lifecycle import TRANSITION_IDS, TRANSITION_START

__all__ = ["TransitionRetry"]


class TransitionRetry:
    """Failure reporting and bounded retries of one component's configure/activate.

    Args:
        component: the BaseComponent.
    """

    def __init__(self, component: Any) -> None:
        self._c = component
        self._failures: dict[str, int] = {}
        self._timer: Any = None
        self._pending: str | None = None
        self._lock = threading.Lock()
        self._message: str | None = None

    def failed(self, name: str, exc: BaseException) -> None:
        """``name`` (configure|activate) raised ``exc``: report, and retry if allowed."""
        c = self._c
        text = f"{name} failed: {type(exc).__name__}: {exc}"
        self._message = text
        c.health_status.set_fail_component([c.get_name()], msg=text)
        count = self._failures.get(name, 0) + 1
        self._failures[name] = count
        if count > self._limit():
            c.get_logger().error(f"{name} failed {count} times: no more retries")
            return
        period = 1.0 / max(float(c.config.fallback_rate), 1e-3)
        with self._lock:
            self._cancel()
            self._pending = name
            self._timer = c.create_timer(period, self._retry, callback_group=c.callback_group)

    def failures(self, name: str) -> int:
        """Failed attempts of ``name`` since its last success."""
        return self._failures.get(name, 0)

    def outcome(self, name: str) -> str | None:
        """After a failed ``name``: ``"retrying"`` (a retry will come) or ``"gave_up"``.

        None when ``name`` has not failed since its last success, or is never retried.
        """
        count = self._failures.get(name, 0)
        limit = self._limit()
        if count == 0 or limit <= 0:
            return None
        return "retrying" if count <= limit else "gave_up"

    def _limit(self) -> int:
        return int(getattr(self._c, "transition_retries", 0) or 0)

    def succeeded(self, name: str) -> None:
        """``name`` succeeded: reset its count, clear the failure it reported."""
        self._failures.pop(name, None)
        status = self._c.health_status
        if self._message is not None and status.message == self._message:
            status.set_healthy()
        self._message = None

    def _cancel(self) -> None:
        if self._timer is not None:
            try:
                self._timer.cancel()
                self._c.destroy_timer(self._timer)
            except Exception:  # noqa: S110, BLE001 - the node is going away
                pass
            self._timer = None

    def close(self) -> None:
        """Cancel a pending retry (shutdown, destroy)."""
        with self._lock:
            self._cancel()
            self._pending = None

    def _retry(self) -> None:
        with self._lock:
            name, self._pending = self._pending, None
            self._cancel()
        c = self._c
        if name is None or c.lifecycle_state != TRANSITION_START[name]:
            return  # healed meanwhile (a fallback, an operator), or shut down
        c.get_logger().info(f"retrying {name} ({self._failures.get(name, 0)} failed)")
        c._trigger(TRANSITION_IDS[name])
