"""The bounds on every number a system file, a config file or a ROS peer can give.

One table, used by the system-file checks (a value outside is a located validation
error) and at run time (a peer's request outside is refused). Pure Python, no ROS.

A duration is finite, not NaN and not negative; a rate is finite, positive and inside
its range. ``SECURITY.md`` states the same figures.
"""

from __future__ import annotations

import math
from typing import Any

from sugarcoat.errors import SugarcoatError

__all__ = [
    "LimitError",
    "MAX_WAIT_S",
    "MAX_TIMEOUT_S",
    "MAX_PERIOD_S",
    "MIN_RATE_HZ",
    "MAX_LOOP_RATE_HZ",
    "MAX_HEARTBEAT_RATE_HZ",
    "MAX_FALLBACK_RATE_HZ",
    "MAX_PUBLISH_RATE_HZ",
    "MAX_LOG_LINES",
    "check_seconds",
    "check_rate",
]

#: a wait or delay: a restart's ``wait_time``, ``keep_event_delay``, ``for``, restart backoff
MAX_WAIT_S = 3600.0
#: a timeout: activation timeout, service/goal timeouts, a topic's ``data_timeout``
MAX_TIMEOUT_S = 3600.0
#: a period: ``publish_message``'s ``duration``, the restart policy's ``window``
MAX_PERIOD_S = 86400.0
#: the slowest rate anything may run at (one tick every 1000 s)
MIN_RATE_HZ = 1e-3
#: a component's ``loop_rate``
MAX_LOOP_RATE_HZ = 1000.0
#: a component's ``heartbeat_rate``
MAX_HEARTBEAT_RATE_HZ = 100.0
#: a component's ``fallback_rate``
MAX_FALLBACK_RATE_HZ = 100.0
#: ``publish_message``'s ``rate``
MAX_PUBLISH_RATE_HZ = 1000.0
#: log lines the dashboard keeps per component (``Hub(log_lines=)``)
MAX_LOG_LINES = 1000


class LimitError(SugarcoatError, ValueError):
    """A number is NaN, infinite, negative or outside its documented bounds."""


def _number(value: Any, what: str, path: str | None) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise LimitError(
            f"{what} must be a number", path=path, expected="a number", got=value
        )
    try:
        number = float(value)
    except OverflowError as exc:  # an int too large for a float
        raise LimitError(
            f"{what} is too large", path=path, expected="a finite number", got=value
        ) from exc
    if math.isnan(number):
        raise LimitError(f"{what} is NaN", path=path, expected="a finite number", got=value,
                         hint="NaN is not a valid duration or rate")
    if math.isinf(number):
        raise LimitError(f"{what} is infinite", path=path, expected="a finite number",
                         got=value)
    return number


def check_seconds(
    value: Any, *, what: str, maximum: float, path: str | None = None, positive: bool = False
) -> float:
    """Return ``value`` as float seconds, or raise :class:`LimitError`.

    Args:
        value: the number given.
        what: its name in the message (``"restart wait_time"``).
        maximum: the largest value allowed (inclusive), one of the ``MAX_*_S`` constants.
        path: where it was given (``events.e.do[0].wait_time``).
        positive: refuse 0 too.
    """
    number = _number(value, what, path)
    bound = f"0 < {what} <= {maximum:g} s" if positive else f"0 <= {what} <= {maximum:g} s"
    if number < 0 or (positive and number == 0) or number > maximum:
        raise LimitError(
            f"{what} out of bounds", path=path, expected=bound, got=value,
            hint=f"durations are at most {maximum:g} s (see SECURITY.md)",
        )
    return number


def check_rate(value: Any, *, what: str, maximum: float, path: str | None = None) -> float:
    """Return ``value`` as a float rate in Hz, or raise :class:`LimitError`.

    A rate is inside ``[MIN_RATE_HZ, maximum]``.
    """
    number = _number(value, what, path)
    if not (MIN_RATE_HZ <= number <= maximum):
        raise LimitError(
            f"{what} out of bounds", path=path,
            expected=f"{MIN_RATE_HZ:g} <= {what} <= {maximum:g} Hz", got=value,
            hint=f"rates are between {MIN_RATE_HZ:g} and {maximum:g} Hz (see SECURITY.md)",
        )
    return number
