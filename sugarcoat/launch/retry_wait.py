"""What the bring-up knows of a component's own retries of a failed configure/activate.

A component whose ``configure``/``activate`` raises retries the transition by itself
(:mod:`sugarcoat.core.transition_retry`: ``transition_retries`` times, one every
``1 / fallback_rate`` s). The bring-up (:func:`sugarcoat.launch.sequencing.bring_up`) asks
a :class:`RetryWatch` after a failed transition whether to wait for those retries:

- ``"retrying"``: the component will try again by itself: wait (its lifecycle state says
  when it made it);
- ``"gave_up"``: every retry failed: the bring-up fails;
- ``None``: the component never retries (a plain LifecycleNode): fail at once.

:class:`LocalRetries` (threads mode) asks the in-process component. :class:`RemoteRetries`
(processes mode) counts the failed attempts it sees on ``<node>/transition_event``
(configuring → unconfigured, activating → inactive, through the driver's state listener)
against the retry count of the component's class, resolved in the launcher only when a
transition failed (the normal path imports nothing).
"""

from __future__ import annotations

import logging
import threading
from collections.abc import Callable
from typing import Any

import attrs

from sugarcoat.limits import MIN_RATE_HZ
from sugarcoat.protocol.lifecycle import TRANSITION_GOAL, TRANSITION_START, TRANSITION_THROUGH

__all__ = ["RetryWatch", "LocalRetries", "RemoteRetries", "class_retries", "spec_retry_period"]

_log = logging.getLogger("sugarcoat.launch.retry_wait")
_DEFAULT_FALLBACK_RATE = 10.0  # BaseComponentConfig's
# the transitional state of a transition, and where a failure of it lands
_THROUGH = {t: (TRANSITION_THROUGH[t], TRANSITION_START[t]) for t in ("configure", "activate")}


class RetryWatch:
    """Interface: the outcome of a component's own retries of ``label``."""

    def outcome(self, name: str, label: str) -> str | None:
        """``"retrying"``, ``"gave_up"`` or ``None`` (no retries) after a failed ``label``."""
        return None

    def attempts(self, name: str, label: str) -> int:
        """Failed attempts of ``label`` seen so far (for the error message)."""
        return 0

    def budget(self, name: str) -> float:
        """Seconds the component's retries are spread over (retries × retry period)."""
        return 0.0


class LocalRetries(RetryWatch):
    """Threads mode: the component object answers (``BaseComponent.transition_retry``).

    Args:
        node_of: the in-process node of a component name.
    """

    def __init__(self, node_of: Callable[[str], Any]) -> None:
        self._node_of = node_of

    def _retry(self, name: str) -> Any:
        try:
            return getattr(self._node_of(name), "transition_retry", None)
        except KeyError:
            return None

    def outcome(self, name: str, label: str) -> str | None:
        retry = self._retry(name)
        return retry.outcome(label) if retry is not None else None

    def attempts(self, name: str, label: str) -> int:
        retry = self._retry(name)
        return retry.failures(label) if retry is not None else 0

    def budget(self, name: str) -> float:
        node = self._node_of(name)
        retries = int(getattr(node, "transition_retries", 0) or 0)
        config = getattr(node, "config", None)
        return retries * _period(getattr(config, "fallback_rate", None))


def _period(rate: object) -> float:
    """Seconds between two retries at ``rate`` Hz (the component's fallback_rate)."""
    try:
        return 1.0 / max(float(rate), MIN_RATE_HZ)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return 1.0 / _DEFAULT_FALLBACK_RATE


def spec_retry_period(spec: Any) -> float:
    """The retry period of a described component: its config's ``fallback_rate``, else
    its config class's default (resolved in the launcher, on a failure only)."""
    rate = (spec.config or {}).get("fallback_rate")
    if rate is None:
        from sugarcoat.launch.description import resolve_class

        try:
            config_class = resolve_class(spec.component_type).config_class()
            rate = attrs.fields_dict(config_class)["fallback_rate"].default
        except Exception as exc:  # noqa: BLE001 - the default rate then
            _log.debug("fallback_rate of %s unknown: %s", spec.name, exc)
    return _period(rate)


def class_retries(component_type: str) -> int:
    """``transition_retries`` of the class named ``component_type`` (0 if it cannot tell)."""
    from sugarcoat.launch.description import resolve_class

    try:
        cls = resolve_class(component_type)
    except Exception as exc:  # noqa: BLE001 - no retries known: the bring-up fails fast
        _log.debug("retry count of %s unknown: %s", component_type, exc)
        return 0
    try:
        return max(0, int(getattr(cls, "transition_retries", 0) or 0))
    except (TypeError, ValueError):
        return 0


class RemoteRetries(RetryWatch):
    """Processes mode: failed attempts counted from the driver's state changes.

    Args:
        driver: the :class:`~sugarcoat.launch.lifecycle_driver.RemoteDriver`; a listener is
            added to it (state changes from ``<node>/transition_event``).
        limit_of: the retry count of a component (called once, on its first failure).
        period_of: seconds between two of its retries (called on its first failure).
    """

    def __init__(self, driver: Any, limit_of: Callable[[str], int],
                 period_of: Callable[[str], float] | None = None) -> None:
        self._limit_of = limit_of
        self._period_of = period_of
        self._limits: dict[str, int] = {}
        self._last: dict[str, str] = {}
        self._failed: dict[tuple[str, str], int] = {}
        self._lock = threading.Lock()
        driver.listeners.append(self._on_state)

    def _on_state(self, name: str, label: str) -> None:
        with self._lock:
            before = self._last.get(name)
            self._last[name] = label
            for transition, (through, back) in _THROUGH.items():
                if before == through and label == back:
                    key = (name, transition)
                    self._failed[key] = self._failed.get(key, 0) + 1
                elif label == TRANSITION_GOAL[transition]:
                    self._failed.pop((name, transition), None)

    def _limit(self, name: str) -> int:
        if name not in self._limits:
            self._limits[name] = self._limit_of(name)
        return self._limits[name]

    def attempts(self, name: str, label: str) -> int:
        with self._lock:
            return self._failed.get((name, label), 0)

    def budget(self, name: str) -> float:
        limit = self._limit(name)
        if limit <= 0 or self._period_of is None:
            return 0.0
        return limit * self._period_of(name)

    def outcome(self, name: str, label: str) -> str | None:
        if label not in _THROUGH:
            return None
        limit = self._limit(name)
        if limit <= 0:
            return None
        # the failure that made the bring-up ask may not have been seen yet: it counts
        return "retrying" if max(1, self.attempts(name, label)) <= limit else "gave_up"

