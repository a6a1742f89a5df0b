"""The ``start`` / ``stop`` / ``restart`` system actions.

They go to the Launcher through the internal event queue when the context has one;
otherwise they drive the component's lifecycle services directly.
"""

from __future__ import annotations

import time
from typing import Any

from sugarcoat.core.action import Action, ActionContext, system_action
from sugarcoat.errors import ActionError
from sugarcoat.limits import MAX_WAIT_S, check_seconds
from sugarcoat.protocol import lifecycle

from ._common import _check_component, _check_timeout, _factory, _limited

__all__ = ["restart", "start", "stop"]


def _run_lifecycle(ctx: ActionContext, goal: str, component: str, timeout: float | None,
                   wait_time: float | None = None) -> bool:
    """Plan ``goal`` (start|stop|restart) from the component's state and run it over its
    lifecycle services; a refused transition raises."""
    def step(label: str) -> bool:
        if not ctx.change_state(component, label, timeout):
            raise ActionError(f"{component} refused to {label}", path=component)
        return True

    def wait() -> bool:
        if wait_time:
            time.sleep(wait_time)  # asked for by the user, in an action worker thread
        return False

    if not lifecycle.execute(goal, lambda: ctx.get_state(component, timeout), step, wait):
        raise ActionError(f"{component} cannot {goal} (it is finalized)", path=component)
    return True


@system_action("start")
def _start(ctx: ActionContext, component: str, timeout: float | None = None) -> bool:
    if ctx.emit("start", component):
        return True
    return _run_lifecycle(ctx, "start", component, timeout)


@system_action("stop")
def _stop(ctx: ActionContext, component: str, timeout: float | None = None) -> bool:
    if ctx.emit("stop", component):
        return True
    return _run_lifecycle(ctx, "stop", component, timeout)


@system_action("restart")
def _restart(ctx: ActionContext, component: str, timeout: float | None = None,
             wait_time: float | None = None) -> bool:
    if ctx.emit("restart", component, {"wait_time": wait_time} if wait_time else None):
        return True
    return _run_lifecycle(ctx, "restart", component, timeout, wait_time)


@_factory(_start)
def start(component: Any, timeout: float | None = None) -> Action:
    """Bring ``component`` to ACTIVE (via the Launcher when there is one)."""
    name = _check_component(component)
    return Action(_start, (name,), {"timeout": _check_timeout(timeout)}, name=f"start({name})")


@_factory(_stop)
def stop(component: Any, timeout: float | None = None) -> Action:
    """Deactivate ``component`` (via the Launcher when there is one)."""
    name = _check_component(component)
    return Action(_stop, (name,), {"timeout": _check_timeout(timeout)}, name=f"stop({name})")


@_factory(_restart)
def restart(component: Any, timeout: float | None = None,
            wait_time: float | None = None) -> Action:
    """Restart ``component`` (the Launcher restarts its process or cycles its lifecycle),
    waiting ``wait_time`` seconds between stop and start when given."""
    name = _check_component(component)
    if wait_time is not None:
        wait_time = _limited(check_seconds, wait_time, "wait_time", maximum=MAX_WAIT_S)
    return Action(_restart, (name,), {"timeout": _check_timeout(timeout),
                                      "wait_time": wait_time}, name=f"restart({name})")
