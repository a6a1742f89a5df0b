"""How a component does its work once active: timed, event, server or action server.

Each run type is a small object with ``start()`` / ``stop()`` driven by the component's
activate/deactivate. Every user entry point is called through the component's guards,
so an exception sets the status to a component failure instead of killing the process.
"""

from __future__ import annotations

import enum
import re
from typing import Any

from sugarcoat.errors import ComponentError

__all__ = ["RunTypeAttribute", "ComponentRunType", "RunTypeRunner", "make_runner", "snake_case"]


class ComponentRunType(enum.StrEnum):
    """The run types of a component."""

    TIMED = "timed"
    EVENT = "event"
    SERVER = "server"
    ACTION_SERVER = "action_server"

    @classmethod
    def from_value(cls, value: Any) -> ComponentRunType:
        """Parse ``timed|event|server|action_server`` (case-insensitive; upstream's
        ``Timed|Event|Server|ActionServer`` and its enum members by name too)."""
        if isinstance(value, ComponentRunType):
            return value
        if isinstance(value, enum.Enum):  # upstream's ComponentRunType member
            value = value.value
        text = str(value).lower()
        for member in cls:
            if text in (member.value, member.value.replace("_", "")):
                return member
        raise ComponentError(
            "unknown run type", expected=[m.value for m in cls], got=value
        )


class RunTypeAttribute:
    """A component's ``run_type``: whatever is assigned is parsed by
    :meth:`ComponentRunType.from_value` (``comp.run_type = "ActionServer"`` as upstream)."""

    def __set_name__(self, owner: type, name: str) -> None:
        self._slot = f"_{name}_value"

    def __get__(self, obj: Any, objtype: type | None = None) -> Any:
        if obj is None:
            return self
        return obj.__dict__.get(self._slot, ComponentRunType.TIMED)

    def __set__(self, obj: Any, value: Any) -> None:
        obj.__dict__[self._slot] = ComponentRunType.from_value(value)


def snake_case(name: str) -> str:
    """``SetMap`` → ``set_map``; ``Fibonacci`` → ``fibonacci``; ``GetURL`` → ``get_url``."""
    s = re.sub(r"([A-Z]+)([A-Z][a-z])", r"\1_\2", name)
    return re.sub(r"([a-z0-9])([A-Z])", r"\1_\2", s).lower()


class RunTypeRunner:
    """Base: what the run type does on activate (start) and deactivate (stop)."""

    def __init__(self, component: Any) -> None:
        self.component = component
        self.running = False

    def start(self) -> None:
        """Begin (called on activate)."""
        self.running = True

    def stop(self) -> None:
        """End (called on deactivate)."""
        self.running = False


class TimedRunner(RunTypeRunner):
    """Calls ``_execution_step`` at ``config.loop_rate`` from a timer."""

    def __init__(self, component: Any) -> None:
        super().__init__(component)
        self._timer: Any = None

    def start(self) -> None:
        c = self.component
        if self._timer is None:
            self._timer = c.create_timer(
                1.0 / c.config.loop_rate, c._guarded_step, callback_group=c.callback_group
            )
        super().start()

    def stop(self) -> None:
        if self._timer is not None:
            self.component.destroy_timer(self._timer)
            self._timer = None
        super().stop()

    def set_rate(self, rate: float) -> None:
        """Change the loop rate of a running timer."""
        if self._timer is not None:
            self.stop()
            self.component.config.loop_rate = rate
            self.start()


class EventRunner(RunTypeRunner):
    """``_execution_step`` runs from input callbacks while active (the component asks)."""


class ServerRunner(RunTypeRunner):
    """Serves ``main_srv_type`` at ``<node>/<snake_case srv type>``."""

    def __init__(self, component: Any) -> None:
        super().__init__(component)
        c = component
        if c.main_srv_type is None:
            raise ComponentError(
                "a server component needs main_srv_type", path=c.get_name(),
                hint="pass main_srv_type=<srv class> to BaseComponent",
            )
        self.name = getattr(c, "main_srv_name", None) or \
            f"{c.get_name()}/{snake_case(c.main_srv_type.__name__)}"
        self._srv: Any = None

    def start(self) -> None:
        c = self.component
        if self._srv is None:
            self._srv = c.create_service(
                c.main_srv_type, self.name, c._guarded_service, callback_group=c.callback_group
            )
        super().start()

    def stop(self) -> None:
        if self._srv is not None:
            self.component.destroy_service(self._srv)
            self._srv = None
        super().stop()


class ActionServerRunner(RunTypeRunner):
    """Serves ``main_action_type`` at ``<node>/<snake_case action type>``."""

    def __init__(self, component: Any) -> None:
        super().__init__(component)
        c = component
        if c.main_action_type is None:
            raise ComponentError(
                "an action_server component needs main_action_type", path=c.get_name(),
                hint="pass main_action_type=<action class> to BaseComponent",
            )
        self.name = getattr(c, "main_action_name", None) or \
            f"{c.get_name()}/{snake_case(c.main_action_type.__name__)}"
        self._server: Any = None

    def start(self) -> None:
        from rclpy.action import ActionServer

        c = self.component
        if self._server is None:
            policy = getattr(c, "_goal_policy", None)  # core.goal_policy (upstream's)
            extra = {} if policy is None else {
                "goal_callback": policy.on_goal, "cancel_callback": policy.on_cancel,
                "handle_accepted_callback": policy.on_accepted}
            self._server = ActionServer(
                c, c.main_action_type, self.name, c._guarded_action,
                callback_group=c.callback_group, **extra,
            )
        super().start()

    def stop(self) -> None:
        if self._server is not None:
            self._server.destroy()
            self._server = None
        super().stop()


_RUNNERS: dict[ComponentRunType, type[RunTypeRunner]] = {
    ComponentRunType.TIMED: TimedRunner,
    ComponentRunType.EVENT: EventRunner,
    ComponentRunType.SERVER: ServerRunner,
    ComponentRunType.ACTION_SERVER: ActionServerRunner,
}


def make_runner(run_type: ComponentRunType, component: Any) -> RunTypeRunner:
    """The runner object for ``run_type``."""
    return _RUNNERS[run_type](component)
