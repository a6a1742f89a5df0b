"""The other hosts of a split system, as their launchers' state samples show them.

Every launcher publishes its ``SystemState`` on ``/_sugar/<system>/state`` at least once a
second (:data:`~sugarcoat.control.server.HEARTBEAT_PERIOD`): that sample is the host's
heartbeat. :class:`PeerWatch` subscribes to it in the launcher's control node and keeps,
per host, the local monotonic time its last sample arrived and its components' lifecycle
states. It answers two questions:

* :meth:`PeerWatch.active` — is a component of another host ACTIVE? (a ``depends_on``
  across hosts waits for it; never starts a copy);
* :meth:`PeerWatch.check` — which hosts went silent for more than ``lost_after`` seconds
  (default :data:`LOST_AFTER`), and which came back; the main host runs ``on_host_lost``.

A sample's ``phase`` ``stopping`` is a clean exit, not a loss: such a host is forgotten.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Iterable
from typing import Any

from sugarcoat.control.names import state_topic

__all__ = ["PeerWatch", "LOST_AFTER", "CHECK_PERIOD"]

#: seconds of silence after which a host is lost (its heartbeat is at least 1 Hz)
LOST_AFTER = 2.5
#: seconds between two liveness checks
CHECK_PERIOD = 0.1


class PeerWatch:
    """Follows the state samples of the other hosts of ``system``.

    Args:
        node: the control node (spun by the launcher's executor).
        system: the system's name.
        host: this launcher's host (its own samples are ignored).
        hosts: every host of the file (``host → component names``), for the lost report.
        lost_after: seconds of silence after which a host is lost.
        clock: the monotonic clock (tests).
    """

    def __init__(self, node: Any, system: str, host: str, hosts: dict[str, list[str]],
                 lost_after: float = LOST_AFTER,
                 clock: Callable[[], float] = time.monotonic) -> None:
        from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
        from sugarcoat_interfaces.msg import SystemState

        self.system = system
        self.host = host
        self.hosts = {h: list(c) for h, c in hosts.items()}
        self.lost_after = lost_after
        self._clock = clock
        self._lock = threading.Lock()
        self._seen: dict[str, float] = {}
        self._states: dict[str, dict[str, str]] = {}
        self.lost: set[str] = set()
        qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self._sub = node.create_subscription(SystemState, state_topic(system),
                                             self.on_state, qos)

    def on_state(self, msg: Any) -> None:
        """One state sample (any host): remember when it came and its components."""
        host = str(msg.host)
        if host == self.host or str(msg.system) != self.system:
            return
        with self._lock:
            if msg.phase == "stopping":
                self._seen.pop(host, None)
                self._states.pop(host, None)
                return
            self._seen[host] = self._clock()
            self._states[host] = {str(c.name): str(c.lifecycle_state)
                                  for c in msg.components}

    def active(self, component: str) -> bool:
        """Whether a live host reports ``component`` ACTIVE."""
        now = self._clock()
        with self._lock:
            return any(states.get(component) == "active" for h, states in self._states.items()
                       if now - self._seen.get(h, -1e9) <= self.lost_after)

    def all_active(self, components: Iterable[str]) -> bool:
        """Whether every one of ``components`` is ACTIVE on a live host."""
        return all(self.active(c) for c in components)

    def seen(self) -> dict[str, float]:
        """``{host: seconds since its last sample}``."""
        now = self._clock()
        with self._lock:
            return {h: now - t for h, t in self._seen.items()}

    def check(self) -> tuple[list[str], list[str]]:
        """Hosts newly lost (silent > ``lost_after``) and newly back, since the last call."""
        now = self._clock()
        lost: list[str] = []
        back: list[str] = []
        with self._lock:
            for host, t in self._seen.items():
                silent = now - t > self.lost_after
                if silent and host not in self.lost:
                    self.lost.add(host)
                    lost.append(host)
                elif not silent and host in self.lost:
                    self.lost.discard(host)
                    back.append(host)
        return lost, back
