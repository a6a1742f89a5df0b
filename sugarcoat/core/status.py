"""Component health: :class:`Status`, a wrapper around ``ComponentStatus``.

Levels (the msg constants): 0 healthy, 1 algorithm failure, 2 component failure,
3 system failure, 4 general failure. Every change calls the ``on_change`` listeners at once
(the component publishes then); :class:`StatusPublisher` adds the heartbeat at
``heartbeat_rate``. Pure Python: no rclpy needed for Status itself.
"""

from __future__ import annotations

import os
import threading
from collections.abc import Callable, Sequence
from typing import Any

from sugarcoat_interfaces.msg import ComponentStatus

from sugarcoat.protocol.health import LEVEL_NAMES

__all__ = ["Status", "StatusPublisher"]


class Status:
    """The health of one component.

    Args:
        lifecycle_state_id: callable giving the node's lifecycle_msgs State id (for msgs).
    """

    def __init__(self, lifecycle_state_id: Callable[[], int] | None = None) -> None:
        self._lock = threading.Lock()
        self._value = ComponentStatus.HEALTHY
        self._msg = ""
        self._topics: list[str] = []
        self._components: list[str] = []
        self._algorithms: list[str] = []
        self._listeners: list[Callable[[Status], None]] = []
        self._state_id = lifecycle_state_id or (lambda: 0)

    # --- setters -------------------------------------------------------------------------
    def _set(
        self,
        value: int,
        msg: str = "",
        topics: Sequence[str] = (),
        components: Sequence[str] = (),
        algorithms: Sequence[str] = (),
    ) -> None:
        new = (value, msg, list(topics), list(components), list(algorithms))
        with self._lock:
            old = (self._value, self._msg, self._topics, self._components, self._algorithms)
            if new == old:
                return
            (self._value, self._msg, self._topics, self._components, self._algorithms) = new
            listeners = list(self._listeners)
        for fn in listeners:
            fn(self)

    def set_healthy(self) -> None:
        """Back to HEALTHY (clears the failure sources)."""
        self._set(ComponentStatus.HEALTHY)

    def set_fail_algorithm(self, algorithm_names: Sequence[str] = (), msg: str = "") -> None:
        """An algorithm of the component failed."""
        self._set(ComponentStatus.FAILURE_ALGORITHM_LEVEL, msg, algorithms=algorithm_names)

    def set_fail_component(self, component_names: Sequence[str] = (), msg: str = "") -> None:
        """The component itself (or components it names) failed."""
        self._set(ComponentStatus.FAILURE_COMPONENT_LEVEL, msg, components=component_names)

    def set_fail_system(self, topic_names: Sequence[str] = (), msg: str = "") -> None:
        """The system around the component failed (e.g. input topics went silent)."""
        self._set(ComponentStatus.FAILURE_SYSTEM_LEVEL, msg, topics=topic_names)

    def set_failure(self, msg: str = "") -> None:
        """A general failure."""
        self._set(ComponentStatus.GENERAL_FAILURE, msg)

    # --- views ---------------------------------------------------------------------------
    @property
    def value(self) -> int:
        """The level (0..4)."""
        return self._value

    @property
    def name(self) -> str:
        """The level as text (``healthy``, ``component_fail`` ..., see ``protocol.health``)."""
        return LEVEL_NAMES[self._value]

    @property
    def message(self) -> str:
        """The free-text reason of the last change."""
        return self._msg

    @property
    def is_healthy(self) -> bool:
        return self._value == ComponentStatus.HEALTHY

    @property
    def is_algorithm_fail(self) -> bool:
        return self._value == ComponentStatus.FAILURE_ALGORITHM_LEVEL

    @property
    def is_component_fail(self) -> bool:
        return self._value == ComponentStatus.FAILURE_COMPONENT_LEVEL

    @property
    def is_system_fail(self) -> bool:
        return self._value == ComponentStatus.FAILURE_SYSTEM_LEVEL

    @property
    def is_general_fail(self) -> bool:
        return self._value == ComponentStatus.GENERAL_FAILURE

    @property
    def is_failure(self) -> bool:
        """Any failure level."""
        return self._value != ComponentStatus.HEALTHY

    def on_change(self, fn: Callable[[Status], None]) -> None:
        """Call ``fn(status)`` after every change (in the thread that made it)."""
        with self._lock:
            self._listeners.append(fn)

    def remove_listener(self, fn: Callable[[Status], None]) -> None:
        """Stop calling ``fn`` on changes (no error if it was not registered)."""
        with self._lock:
            if fn in self._listeners:
                self._listeners.remove(fn)

    def to_msg(self) -> ComponentStatus:
        """The ComponentStatus message (with the current lifecycle state id)."""
        with self._lock:
            msg = ComponentStatus(
                status=self._value,
                msg=self._msg,
                src_topics=list(self._topics),
                src_components=list(self._components),
                src_algorithms=list(self._algorithms),
                pid=os.getpid(),
            )
        try:
            msg.lifecycle_state = int(self._state_id())
        except Exception:  # noqa: BLE001 - a status must always be publishable
            msg.lifecycle_state = 0
        return msg

    def __repr__(self) -> str:
        return f"Status({self.name}{': ' + self._msg if self._msg else ''})"


class StatusPublisher:
    """Publishes a Status on ``<node>/status`` on every change and at ``heartbeat_rate``.

    Args:
        node: the component (an rclpy node).
        status: the Status to publish.
        heartbeat_rate: Hz of the heartbeat (started with :meth:`start_heartbeat`).
        callback_group: for the heartbeat timer.
    """

    def __init__(
        self, node: Any, status: Status, heartbeat_rate: float, callback_group: Any = None
    ) -> None:
        from rclpy.qos import QoSProfile

        self._node = node
        self._status = status
        self._rate = heartbeat_rate
        self._group = callback_group
        self._timer: Any = None
        self._pub = node.create_publisher(
            ComponentStatus, f"{node.get_name()}/status", QoSProfile(depth=10)
        )
        self._closed = False
        self._listener = lambda _s: self.publish()
        status.on_change(self._listener)

    def publish(self) -> None:
        """Publish the current status now (no-op once closed)."""
        if self._closed:
            return
        try:
            self._pub.publish(self._status.to_msg())
        except Exception as exc:  # noqa: BLE001 - context may be shutting down
            self._node.get_logger().debug(f"status publish failed: {exc}")

    def start_heartbeat(self) -> None:
        """Start (or keep) the heartbeat timer."""
        if self._timer is None and not self._closed:
            self._timer = self._node.create_timer(
                1.0 / self._rate, self.publish, callback_group=self._group
            )

    def stop_heartbeat(self) -> None:
        """Stop the heartbeat timer."""
        if self._timer is not None:
            self._node.destroy_timer(self._timer)
            self._timer = None

    def close(self) -> None:
        """Stop the heartbeat and destroy the publisher."""
        self.stop_heartbeat()
        self._closed = True
        self._status.remove_listener(self._listener)
        self._node.destroy_publisher(self._pub)
