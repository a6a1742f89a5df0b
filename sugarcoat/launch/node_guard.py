"""The launcher's node addresses and its guard against nodes of the same names.

:attr:`NodeGuarding.addresses` maps each component to its node's fully qualified name
(:mod:`sugarcoat.protocol.address`); the guard (:mod:`sugarcoat.launch.graph_guard`)
refuses to start when the graph already holds nodes of those names.
"""

from __future__ import annotations

import logging
import threading
import time
from typing import Any

from sugarcoat.launch.declaration import _name_of
from sugarcoat.launch.description import ComponentSpec
from sugarcoat.protocol.address import ComponentAddress, address_of

__all__ = ["NodeGuarding"]

_log = logging.getLogger("sugarcoat.launch")


class NodeGuarding:
    """Addresses of the launcher's components; the node-name guard of its start."""

    #: ``{component: fqn}`` of the system's components another host runs (set by the
    #: system's build): the Monitor addresses them too; the guard does not look for them
    remote_addresses: dict[str, str] | None = None

    @property
    def addresses(self) -> dict[str, str]:
        """``{component: its node's fully qualified name}`` (``front_battery`` →
        ``/front/battery``; see :mod:`sugarcoat.protocol.address`), other hosts' too."""
        return {**(self.remote_addresses or {}), **self.local_addresses}

    def component_key(self, name: str) -> str:
        """The component named ``name``: its key, or the key of the node ``name`` (an fqn,
        as a fallback running in a namespaced component names another one)."""
        if name.startswith("/"):
            return next((k for k, fqn in self.addresses.items() if fqn == name), name)
        return name

    @property
    def local_addresses(self) -> dict[str, str]:
        """The addresses of the components this launcher runs."""
        out = {}
        for comp in self._components:
            if isinstance(comp, ComponentSpec):
                spec = comp
                if not spec.namespace and self.namespace:
                    out[spec.name] = ComponentAddress.make(
                        spec.node_name or spec.name, self.namespace).fqn
                    continue
                out[spec.name] = spec.fqn
            else:
                out[_name_of(comp)] = address_of(comp).fqn
        return out

    def _graph_guard(self, backend: Any, started: float) -> Any:
        """The guard against nodes of the same names (see :mod:`..graph_guard`)."""
        from collections import Counter

        from sugarcoat.launch.graph_guard import QUIET_S, GraphGuard

        fqns = self.local_addresses
        # threads mode: our nodes are in the graph already; processes: none spawned yet
        own = Counter() if self._multiprocessing else Counter(fqns.values())
        mine = (f"/{self.name}_monitor_{self._suffix}", f"/{self.name}_launcher_{self._suffix}")
        control = f"/_sugar_{self.name}_"

        def infrastructure(fqn: str) -> bool:  # this launcher's own Monitor, node, server
            return fqn.endswith(mine) or fqn.startswith(control)
        return GraphGuard(fqns, lambda fqn: own[fqn], started, self.discovery_wait,
                          infrastructure, None if self.discovery_exact else QUIET_S)

    def _graph_node(self, backend: Any) -> Any:
        """A node of the backend's context (its graph is the one the components join)."""
        node = getattr(backend, "node", None)
        if node is None:
            node = self._monitor or next(iter(getattr(backend, "nodes", {}).values()), None)
        return node

    def _clash(self, backend: Any, exc: BaseException) -> Any:
        """The NodeClashError behind a failed start, if any."""
        from sugarcoat.launch.graph_guard import NodeClashError, clash_error

        if isinstance(exc, NodeClashError):
            return exc
        clashes = getattr(getattr(backend, "driver", None), "clashes", None)
        if clashes:
            fqns = self.local_addresses
            return clash_error([fqns.get(n, n) for n in clashes], fqns)
        return None

    #: the clash found after the start (the system was then shut down, exit code 1)
    late_clash: Any = None

    def _watch_late_clashes(self, guard: Any, node: Any) -> None:
        """Keep looking for nodes of the same names until :data:`LATE_WATCH_S` after the
        context (a participant whose announcements were missed is discovered at its next
        periodic one, seconds later): on a clash, shut the system down with the error
        (exit code 1). Only this launcher's own nodes were transitioned meanwhile (threads
        mode; in processes mode the RemoteDriver refuses every request to a shared name)."""
        from sugarcoat.launch.graph_guard import GATHER_S, LATE_WATCH_S, clash_error

        def watch() -> None:
            while time.monotonic() < guard.started + max(LATE_WATCH_S, guard.wait):
                if self._stop_requested.wait(0.1):
                    return
                try:
                    found = guard.clashes(node)
                except Exception:  # noqa: BLE001 - the node is being destroyed
                    return
                if found:  # gather the others a moment
                    until = time.monotonic() + GATHER_S
                    while time.monotonic() < until and not self._stop_requested.wait(0.05):
                        found = sorted(set(found) | set(guard.clashes(node)))
                    self.late_clash = clash_error(found, guard.fqns)
                    _log.error("%s", self.late_clash)
                    self.request_shutdown()
                    return

        threading.Thread(target=watch, name="sugar-node-guard", daemon=True).start()
