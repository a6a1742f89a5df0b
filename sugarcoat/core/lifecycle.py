"""Lifecycle glue shared by every component: safe transitions and the built-in actions.

:class:`LifecycleActions` is a mixin for :class:`~sugarcoat.core.component.BaseComponent`.
It makes the standard ``<node>/change_state`` service answer ``success=False`` to an invalid
request instead of letting rcl's error escape from spin (gotcha 2), serialises transitions
with a re-entrant lock, publishes the status after each transition (its ``lifecycle_state``
changed) and provides the built-in actions ``start``, ``stop`` and ``restart``.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from rclpy.lifecycle import TransitionCallbackReturn

from sugarcoat.config import BaseAttrs, deep_merge, structure
from sugarcoat.core.decorators import component_action
from sugarcoat.errors import ComponentError, ConfigError
from sugarcoat.limits import MAX_WAIT_S, check_seconds
from sugarcoat.protocol.lifecycle import TRANSITION_IDS, execute

from . import rclpy_adapter
from .parameters import nest_name

if TYPE_CHECKING:
    from sugarcoat.config import BaseComponentConfig

    from .io_wiring import IOWiring
    from .parameters import ParameterBridge
    from .status import StatusPublisher

__all__ = ["LifecycleActions"]


class LifecycleActions:
    """Mixin: safe lifecycle transitions and the start/stop/restart actions.

    Its host is a :class:`~sugarcoat.core.component.BaseComponent`; what it uses of it is
    declared below (typed), nothing else.
    """

    # set by _install_safe_change_state (when the rclpy node exists)
    _transition_lock: threading.RLock
    _transitions: threading.Condition | None = None
    _transition_count: int = 0
    # the host's: its config, its collaborators, the rclpy node's API
    config: BaseComponentConfig
    _params: ParameterBridge
    _wiring: IOWiring
    _status_pub: StatusPublisher | None = None
    get_logger: Callable[[], Any]
    get_name: Callable[[], str]

    def _on_config_changed(self, names: list[str]) -> None:
        """The host reacts to changed config fields (BaseComponent overrides it)."""

    def _install_safe_change_state(self) -> None:
        """Wrap the change_state service callback so a bad request is answered, not raised."""
        self._transition_lock = threading.RLock()
        self._transitions = threading.Condition()  # an RLock: a signal handler may notify
        self._transition_count = 0

        def safe(original: Any) -> Any:
            def safe_change_state(req: Any, resp: Any) -> Any:
                with self._transition_lock:
                    try:
                        resp = original(req, resp)
                    except Exception as exc:  # noqa: BLE001 - RCLError: invalid transition
                        self.get_logger().warning(
                            f"refused transition {req.transition.id} "
                            f"'{req.transition.label}' from {self.lifecycle_state}: {exc}"
                        )
                        resp.success = False
                self._after_transition()
                return resp

            return safe_change_state

        rclpy_adapter.wrap_change_state_service(self, safe)

    def _after_transition(self) -> None:
        transitions = self._transitions
        if transitions is not None:
            with transitions:
                self._transition_count += 1
                transitions.notify_all()
        status_pub = self._status_pub
        if status_pub is not None:
            status_pub.publish()

    @property
    def lifecycle_state(self) -> str:
        """``unconfigured``, ``inactive``, ``active``, ``finalized`` (or a transition label)."""
        return rclpy_adapter.state_label(self)

    @property
    def lifecycle_state_id(self) -> int:
        """The lifecycle_msgs State id of the current state."""
        return rclpy_adapter.current_state(self)[0]

    def _trigger(self, transition: int | str) -> bool:
        """Run one transition by id or generic label; False (logged) if invalid or failing."""
        transition_id = TRANSITION_IDS[transition] if isinstance(transition, str) else transition
        with self._transition_lock:
            try:
                ret = rclpy_adapter.change_state(self, transition_id)
            except Exception as exc:  # noqa: BLE001 - invalid transition
                self.get_logger().warning(
                    f"transition {transition_id} not possible from {self.lifecycle_state}: {exc}"
                )
                return False
        self._after_transition()
        return ret == TransitionCallbackReturn.SUCCESS

    # rclpy's trigger_* keep their behaviour (raise on an invalid transition) and publish.
    def trigger_configure(self) -> Any:
        with self._transition_lock:
            ret = super().trigger_configure()  # type: ignore[misc]
        self._after_transition()
        return ret

    def trigger_activate(self) -> Any:
        with self._transition_lock:
            ret = super().trigger_activate()  # type: ignore[misc]
        self._after_transition()
        return ret

    def trigger_deactivate(self) -> Any:
        with self._transition_lock:
            ret = super().trigger_deactivate()  # type: ignore[misc]
        self._after_transition()
        return ret

    def trigger_cleanup(self) -> Any:
        with self._transition_lock:
            ret = super().trigger_cleanup()  # type: ignore[misc]
        self._after_transition()
        return ret

    def trigger_shutdown(self) -> Any:
        with self._transition_lock:
            ret = super().trigger_shutdown()  # type: ignore[misc]
        self._after_transition()
        return ret

    # --- built-in actions ----------------------------------------------------------------
    @component_action
    def start(self) -> bool:
        """Bring the component to ACTIVE (configuring it first if needed)."""
        with self._transition_lock:
            return execute("start", lambda: self.lifecycle_state, self._trigger)

    @component_action
    def stop(self) -> bool:
        """Bring an ACTIVE component to INACTIVE (True if it is not active already)."""
        with self._transition_lock:
            return execute("stop", lambda: self.lifecycle_state, self._trigger)

    def interrupt_waits(self) -> None:
        """End a :meth:`restart` wait now (it then does not activate): used at shutdown."""
        transitions = self._transitions
        if transitions is not None:
            with transitions:
                self._transition_count += 1
                transitions.notify_all()

    def _restart_wait(self, wait: float, seen: int) -> bool:
        """Wait ``wait`` s, still beating (the wait may run in the executor's only thread);
        True when another transition or :meth:`interrupt_waits` ended it."""
        rate = float(self.config.heartbeat_rate or 4.0)
        beat = min(max(1.0 / rate, 0.01), 1.0)
        end = time.monotonic() + wait
        while True:
            left = end - time.monotonic()
            if left <= 0:
                return False
            with self._transitions:
                if self._transitions.wait_for(lambda: self._transition_count != seen,
                                              min(beat, left)):
                    return True
            status_pub = self._status_pub
            if status_pub is not None:
                try:
                    status_pub.publish()
                except Exception:  # noqa: BLE001, S110 - a beat is best effort
                    pass

    @component_action
    def restart(self, wait_time: float | None = None) -> bool:
        """Deactivate, wait ``wait_time`` seconds if given, then activate again.

        ``wait_time`` is checked first (0..``limits.MAX_WAIT_S``, not NaN): a refused value
        raises :class:`~sugarcoat.limits.LimitError` and changes nothing. The wait holds no
        lock and the status heartbeat goes on; any other transition meanwhile (a shutdown,
        a stop, another restart) or :meth:`interrupt_waits` ends it, and then the component
        is not activated again (returns False).
        """
        wait = 0.0 if wait_time is None else check_seconds(
            wait_time, what="restart wait_time", maximum=MAX_WAIT_S, path="wait_time")
        with self._transition_lock:
            if not self.stop():
                return False
            with self._transitions:
                seen = self._transition_count
        if wait > 0 and self._restart_wait(wait, seen):
            self.get_logger().info("restart: wait interrupted, not activating")
            return False
        with self._transition_lock:
            with self._transitions:
                if self._transition_count != seen:
                    return False
            return self.start()

    @component_action
    def reconfigure(
        self, new_config: Mapping[str, Any] | BaseAttrs | str, keep_alive: bool = False
    ) -> bool:
        """Replace the config (dict: merged over the current one; str: a config file path).

        With ``keep_alive=False`` an active component is deactivated, reconfigured and
        activated again; otherwise the values change in place. A path must name a regular
        file (see :func:`~sugarcoat.core.services.read_config_bounded`).

        Raises:
            ConfigError: the new config is invalid (nothing changes).
        """
        from .services import read_config_bounded

        cls = type(self.config)
        if isinstance(new_config, str | Path):  # a regular file, read off this thread
            new_config = read_config_bounded(str(new_config), section=self.get_name())
        if isinstance(new_config, Mapping):
            new = structure(cls, deep_merge(self.config.asdict(), new_config), path="config")
        elif isinstance(new_config, cls):
            new = new_config
        else:
            raise ConfigError(
                "reconfigure needs a dict or a config of the component's class",
                path="new_config", expected=cls.__name__, got=type(new_config).__name__,
            )
        restart = not keep_alive and self.lifecycle_state == "active"
        if restart and not self.stop():
            return False
        old = cls.from_dict(self.config.asdict())
        self.config.copy_from(new)
        self._params.sync_from_config()
        changed = [k for k, v in self.config.asdict().items() if old.asdict().get(k) != v]
        self._on_config_changed(changed)
        return self.start() if restart else True

    def reconfigure_from_file(self, path: str | Path, keep_alive: bool = False) -> bool:
        """Reconfigure from a YAML/TOML/JSON file (``/**`` + the section of this node)."""
        return self.reconfigure(str(path), keep_alive=keep_alive)

    @component_action
    def set_param(self, name: str, value: Any, keep_alive: bool = True) -> bool:
        """Set one config field (dotted name for nested configs), validated."""
        return self.set_params([name], [value], keep_alive=keep_alive)

    @component_action
    def set_params(self, names: list[str], values: list[Any], keep_alive: bool = True) -> bool:
        """Set several config fields at once (all or nothing), validated.

        Returns False (and logs the reason) when a value or name is refused; fields that are
        not ROS parameters (dicts, arrays...) are set through :meth:`reconfigure`.
        """
        if len(names) != len(values):
            raise ComponentError(
                "set_params needs as many values as names", expected=len(names), got=len(values)
            )
        restart = not keep_alive and self.lifecycle_state == "active"
        if all(n in self._params.names for n in names):
            if restart and not self.stop():
                return False
            ok, reason = self._params.set(list(names), list(values))
            if not ok:
                self.get_logger().warning(f"set_params refused: {reason}")
            return (self.start() and ok) if restart else ok
        nested: dict[str, Any] = {}
        for n, v in zip(names, values, strict=True):
            nested = deep_merge(nested, nest_name(n, v))
        try:
            return self.reconfigure(nested, keep_alive=keep_alive)
        except ConfigError as exc:
            self.get_logger().warning(f"set_params refused: {exc}")
            return False

    # --- topics --------------------------------------------------------------------------
    def replace_topic(
        self,
        direction: str,
        old_name: str,
        new_name: str,
        msg_type: Any = None,
        keep_alive: bool = True,
    ) -> bool:
        """Replace an input/output topic; live entities are recreated at once.

        All or nothing: when the replacement is refused (TopicError) the old topic stays
        live and an active component is active again.
        """
        restart = not keep_alive and self.lifecycle_state == "active"
        if restart and not self.stop():
            return False
        try:
            self._wiring.replace(direction, old_name, new_name, msg_type)
        except Exception:
            if restart:
                self.start()
            raise
        return self.start() if restart else True
