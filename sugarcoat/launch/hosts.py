"""One host's share of a system split over several machines (``sugar run FILE --host``).

A :class:`HostShare` is given to the :class:`~sugarcoat.launch.Launcher` of one host. The
launcher's own supervision (restarts, hang detection, give-up) stays local; the share adds,
over the control plane (:mod:`sugarcoat.control.peers`):

* ``depends_on`` across hosts: a local component whose dependency runs on another host is
  activated once that host's state sample reports the dependency ACTIVE (the bring-up graph
  is a :class:`RemoteAwareGraph`); nothing starts a copy of it;
* lifecycle requests (``start``/``stop``/``restart`` actions of the Monitor) for components
  of another host go to that host's ``ControlCommand`` services, as ``sugar start`` does;
* liveness: on the main host, a host silent for more than
  :data:`~sugarcoat.control.peers.LOST_AFTER` seconds is lost — its components are shown
  ``lost`` in this host's state sample and the ``on_host_lost`` actions run (once per loss);
  when its samples come back, it is seen again. Every other host watches the main host
  the same way (its components shown ``lost``, a warning that the system's events do not
  run meanwhile), without actions: ``on_host_lost`` is the main host's.
"""

from __future__ import annotations

import json
import logging
import threading
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import attrs

from sugarcoat.launch.ordering import DependencyGraph

__all__ = ["HostShare", "RemoteAwareGraph"]

_log = logging.getLogger("sugarcoat.launch.hosts")


class RemoteAwareGraph(DependencyGraph):
    """A bring-up graph whose components may also wait for components of other hosts.

    Args:
        names: the local components.
        depends_on: their local dependencies.
        remote: ``{component: [dependencies on other hosts]}``.
    """

    def __init__(self, names: Sequence[str], depends_on: Mapping[str, Iterable[str]] | None,
                 remote: Mapping[str, Iterable[str]]) -> None:
        super().__init__(names, depends_on)
        self.remote = {k: list(v) for k, v in remote.items() if v}
        self.peers: Any = None

    def ready_to_activate(self, name: str, active: Iterable[str]) -> bool:
        """Local dependencies ACTIVE here, remote ones ACTIVE on their host."""
        if not super().ready_to_activate(name, active):
            return False
        wanted = self.remote.get(name)
        if not wanted:
            return True
        return self.peers is not None and self.peers.all_active(wanted)


@attrs.define
class HostShare:
    """What one host runs of a split system, and what it knows of the others.

    Attributes:
        host: this host's name.
        main_host: the host that runs the Monitor and the system's events.
        hosts: every host → its components (file order).
        remote_depends_on: local component → its dependencies on other hosts.
        on_host_lost: actions the main host runs when a host goes silent.
        lost_after: seconds of silence after which a host is lost.
    """

    host: str
    main_host: str
    hosts: dict[str, list[str]]
    remote_depends_on: dict[str, list[str]] = attrs.field(factory=dict)
    on_host_lost: list[Any] = attrs.field(factory=list)
    lost_after: float | None = None
    peers: Any = None
    lost_hosts: list[str] = attrs.field(factory=list)
    _launcher: Any = None
    _stop: threading.Event = attrs.field(factory=threading.Event)
    _thread: threading.Thread | None = None
    _clients: dict[str, Any] = attrs.field(factory=dict)
    _ctx: Any = None

    @property
    def is_main(self) -> bool:
        """Whether this share is the main host's."""
        return self.host == self.main_host

    def host_of(self, component: str) -> str | None:
        """The host that runs ``component`` (``None``: not a component of the file)."""
        return next((h for h, comps in self.hosts.items() if component in comps), None)

    def graph(self, names: Sequence[str], depends_on: Mapping[str, Iterable[str]]
              ) -> RemoteAwareGraph:
        """The bring-up graph of this share."""
        return RemoteAwareGraph(names, depends_on, self.remote_depends_on)

    def attach(self, launcher: Any, graph: Any, queue: Any) -> None:
        """Follow the other hosts through ``launcher``'s control node (started already);
        ``on_host_lost`` actions are bound to that node (lifecycle requests go to
        ``queue``, the launcher's internal event queue)."""
        from sugarcoat.control.peers import LOST_AFTER, PeerWatch

        control = launcher.control
        if control is None:
            from sugarcoat.errors import LaunchError

            raise LaunchError(f"host '{self.host}' of system '{launcher.name}' has no "
                              "control plane: a split system needs it",
                              hint="run one launcher per host and system")
        self._launcher = launcher
        self.peers = PeerWatch(control.node, launcher.name, self.host, self.hosts,
                               self.lost_after or LOST_AFTER)
        if isinstance(graph, RemoteAwareGraph):
            graph.peers = self.peers
        control.extra_rows = self.lost_rows
        if self.is_main:
            from sugarcoat.core.action_context import ActionContext

            self._ctx = ActionContext(control.node, queue)
            for action in self.on_host_lost:
                if getattr(action, "is_system_action", False) and action.context is None:
                    action.bind(self._ctx)  # early: e.g. a publisher is discovered by then
        self._thread = threading.Thread(target=self._watch, name="sugar-hosts", daemon=True)
        self._thread.start()

    def close(self) -> None:
        """Stop watching."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=2.0)
        if self._ctx is not None:
            try:
                self._ctx.close()
            except Exception:  # noqa: BLE001, S110 - the node may be gone already
                pass
            self._ctx = None

    # --- liveness (the main host watches every host; the others watch the main host) ----
    def _watch(self) -> None:
        from sugarcoat.control.peers import CHECK_PERIOD

        while not self._stop.wait(CHECK_PERIOD):
            lost, back = self.peers.check()
            if not self.is_main:  # the other hosts are the main host's to watch
                lost = [h for h in lost if h == self.main_host]
                back = [h for h in back if h == self.main_host]
            for host in lost:
                self.lost_hosts.append(host)
                _log.warning("%shost %s of system %s is lost (no state for more than %.1f s): "
                             "its components %s%s", "" if self.is_main else "main ", host,
                             self._launcher.name, self.peers.lost_after,
                             ", ".join(self.hosts.get(host, [])),
                             "" if self.is_main else "; the system's events do not run")
                for action in self.on_host_lost if self.is_main else ():
                    try:
                        action()
                    except Exception:
                        _log.exception("on_host_lost action %r failed", action)
            for host in back:
                self.lost_hosts.remove(host) if host in self.lost_hosts else None
                _log.warning("host %s of system %s is back", host, self._launcher.name)

    def lost_rows(self) -> dict[str, Any]:
        """Rows of the components of lost hosts, for this host's state sample."""
        rows: dict[str, Any] = {}
        for host in list(self.lost_hosts):
            for comp in self.hosts.get(host, []):
                rows[comp] = _LostRow(host)
        return rows

    # --- lifecycle across hosts -----------------------------------------------------------
    def remote_lifecycle(self, component: str, kind: str, wait_time: float = 0.0) -> bool:
        """Send ``kind`` (start|stop|restart) for ``component`` to the host that runs it
        (a restart's ``wait_time``, already checked, goes with it).

        Returns:
            whether the component belongs to another host (the request was sent).
        """
        host = self.host_of(component)
        if host is None or host == self.host or self._launcher is None:
            return False
        control = self._launcher.control
        if control is None:
            return False
        from sugarcoat_interfaces.srv import ControlCommand

        from sugarcoat.control.names import service_name

        name = service_name(self._launcher.name, host, kind)
        client = self._clients.get(name)
        if client is None:
            client = control.node.create_client(ControlCommand, name)
            self._clients[name] = client
        req = ControlCommand.Request()
        req.target = component
        req.args_json = json.dumps({"wait_time": wait_time}) if wait_time else ""
        fut = client.call_async(req)

        def done(f: Any) -> None:
            resp = f.result() if f.exception() is None else None
            if resp is None or not resp.success:
                _log.error("%s of %s on host %s failed: %s", kind, component, host,
                           getattr(resp, "error_msg", f.exception()))

        fut.add_done_callback(done)
        return True


@attrs.define
class _LostRow:
    """A component of a lost host, as the main host's state sample shows it."""

    host: str
    lifecycle_state: str = "unknown"
    health: str = "unknown"
    health_message: str = "its host stopped answering"
    restarts: int = 0
    pid: int = 0
    phase: str = "lost"
    heartbeat_age: float | None = None
    errors: int = 0
