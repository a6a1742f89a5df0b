"""Logging at a level chosen at run time, safely with rclpy loggers.

rclpy binds a logging *call site* (file, line, bytecode offset) to the first severity used
there and raises ``ValueError("Logger severity cannot be changed between calls.")`` when
the same site logs at another one. So ``getattr(logger, level)(text)`` from one line breaks
as soon as two messages go through it at different levels. :func:`log_at` has one call site
per severity; every place in Sugarcoat that logs at a variable level goes through it.
"""

from __future__ import annotations

from typing import Any

from sugarcoat.errors import SugarcoatError

__all__ = ["LOG_LEVELS", "log_at", "normalize_level"]

LOG_LEVELS: dict[str, str] = {
    "debug": "debug", "info": "info", "warn": "warning", "warning": "warning",
    "error": "error", "fatal": "fatal",
}
"""Accepted level names → the logger method used."""


def normalize_level(level: str) -> str:
    """The logger method name for ``level`` (``warn`` → ``warning``).

    Raises:
        SugarcoatError: ``level`` is not one of :data:`LOG_LEVELS`.
    """
    method = LOG_LEVELS.get(level)
    if method is None:
        raise SugarcoatError("unknown log level", path="level",
                             expected=sorted(LOG_LEVELS), got=level)
    return method


def log_at(logger: Any, level: str, text: str) -> None:
    """Log ``text`` on ``logger`` (an rclpy logger or anything with the same methods) at
    ``level`` (see :data:`LOG_LEVELS`), from one call site per severity.

    Raises:
        SugarcoatError: unknown ``level``.
    """
    method = normalize_level(level)
    if method == "debug":
        logger.debug(text)
    elif method == "info":
        logger.info(text)
    elif method == "warning":
        logger.warning(text)
    elif method == "error":
        logger.error(text)
    else:
        logger.fatal(text)
