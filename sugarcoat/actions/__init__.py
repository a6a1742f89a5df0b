"""System actions: what an event can do besides calling a component's own methods.

Each public function here is a *factory*: it checks its arguments now and returns an
:class:`~sugarcoat.core.action.Action` that runs later, in the Monitor (or in the owning
component's EventWatcher), with an :class:`~sugarcoat.core.action.ActionContext`::

    from sugarcoat import actions
    events_actions = {
        low_battery: [actions.publish_message(alerts, {"data": "low: ${/battery.data}"}),
                      actions.restart("driver"),
                      actions.log("battery at ${/battery.data}", level="warn")],
    }

``start``, ``stop`` and ``restart`` go to the Launcher through the internal event queue
when the context has one; otherwise they drive the component's lifecycle services
directly. Every service or goal call has a timeout; failures raise
:class:`~sugarcoat.errors.ActionError`, which the dispatcher logs with the event's name.

Third-party packages add actions through the ``sugarcoat.actions`` entry point group
(name → factory returning an Action, or a plain callable); see :func:`get_action_factory`.

The factories live in one module per family (:mod:`.publish`, :mod:`.calls`,
:mod:`.lifecycle`, :mod:`.parameters`, :mod:`.log_message`); :mod:`.registry` maps names
to them. Every public name is re-exported here (``from sugarcoat.actions import restart``).
"""

from __future__ import annotations

from .calls import call_component_action, send_action_goal, send_srv_request, trigger_service
from .lifecycle import restart, start, stop
from .log_message import log
from .parameters import reconfigure, set_params, update_parameter, update_parameters
from .publish import publish_message
from .registry import SYSTEM_ACTIONS, build_action, get_action_factory, load_entry_point_actions

__all__ = [
    "SYSTEM_ACTIONS",
    "build_action",
    "call_component_action",
    "get_action_factory",
    "load_entry_point_actions",
    "log",
    "publish_message",
    "reconfigure",
    "restart",
    "send_action_goal",
    "set_params",
    "send_srv_request",
    "start",
    "stop",
    "trigger_service",
    "update_parameter",
    "update_parameters",
]
