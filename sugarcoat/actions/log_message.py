"""The ``log`` system action."""

from __future__ import annotations

from typing import Any

from sugarcoat.core.action import Action, ActionContext, system_action
from sugarcoat.core.trace import MAX_LOG_CHARS, truncate_text
from sugarcoat.errors import ActionError
from sugarcoat.logs import log_at

from ._common import _LEVELS, _factory

__all__ = ["log"]


@system_action("log")
def _log(ctx: ActionContext, msg: Any, level: str = "info", logger_name: str | None = None
         ) -> str:
    logger = ctx.logger if logger_name is None else ctx.logger.get_child(logger_name)
    text = truncate_text(str(msg), MAX_LOG_CHARS)  # a live value may be a 20 MB string
    log_at(logger, level, text)
    return text


@_factory(_log)
def log(msg: Any, level: str = "info", logger_name: str | None = None) -> Action:
    """Log ``msg`` (``${...}`` live values interpolated) at ``level``
    (debug | info | warn | error) on the owner's logger or its child ``logger_name``; a
    message longer than ``MAX_LOG_CHARS`` (4096) is cut, with ``…[truncated: N chars]``."""
    if level not in _LEVELS:
        raise ActionError("unknown log level", path="level", expected=sorted(_LEVELS), got=level)
    return Action(_log, (msg,), {"level": level, "logger_name": logger_name}, name="log")
