"""Refuse to start over nodes that already exist: the same node names on the same domain.

Two systems (or two users) whose components have the same fully qualified node names on
one ROS domain would address each other's nodes: lifecycle requests, ``ExecuteMethod``
calls and status topics go by name, and DDS delivers a request to every server of the
name. The control-plane lock (:mod:`sugarcoat.control.lock`) only refuses a second run
of the *same* system; this guard refuses any clash of node names, before the launcher
touches anything.

Discovery of the other participants on the domain takes time (from a few ms to seconds
on a loaded machine): the launcher creates its ROS context first, builds its backend and
its Monitor meanwhile, and :meth:`GraphGuard.wait_and_check` then polls the graph until
``discovery_wait`` seconds have passed since the context was created (once every
clashing node is seen, the wait ends at once; on a domain where nothing but this
launcher's own nodes was discovered after :data:`QUIET_S` s, too, unless the wait was
given explicitly: then it is waited out); that check runs right
before the first transition. A participant whose first announcements were missed (a
loaded machine) is found at its next periodic one, seconds later: until
:data:`LATE_WATCH_S` s after the context the launcher keeps looking, and a clash found
then shuts it down with the same error (exit 1) — only its own nodes were transitioned.
In processes mode the :class:`~sugarcoat.launch.lifecycle_driver.RemoteDriver` also
checks before every request that exactly one server answers the name (see
:func:`count_nodes`), and trusts a ``ComponentStatus`` only from the process it spawned.
"""

from __future__ import annotations

import os
import time
from collections import Counter
from collections.abc import Callable, Iterable, Mapping
from typing import Any

from sugarcoat.errors import LaunchError

__all__ = [
    "NodeClashError",
    "GraphGuard",
    "DISCOVERY_WAIT_ENV",
    "DEFAULT_DISCOVERY_WAIT",
    "GATHER_S",
    "GHOST_LEASE_S",
    "QUIET_S",
    "LATE_WATCH_S",
    "MAX_DISCOVERY_WAIT",
    "discovery_wait",
    "graph_counts",
    "count_nodes",
    "clash_error",
]

#: seconds after the launcher's ROS context is created during which the graph is watched
DEFAULT_DISCOVERY_WAIT = 1.0
#: the longest wait the environment may ask for
MAX_DISCOVERY_WAIT = 30.0
#: seconds the guard keeps looking for more clashing nodes once it found one (at least;
#: and until the discovery wait is over)
GATHER_S = 0.5
#: seconds after which a domain where no other node was discovered ends the wait
QUIET_S = 0.25
#: seconds after the context during which a clash found late still shuts the system down
LATE_WATCH_S = 5.0
#: seconds a killed process's nodes stay in the graph (Fast DDS's default lease, measured)
GHOST_LEASE_S = 20.0
#: environment variable overriding :data:`DEFAULT_DISCOVERY_WAIT` (seconds)
DISCOVERY_WAIT_ENV = "SUGARCOAT_DISCOVERY_WAIT"


class NodeClashError(LaunchError):
    """Nodes with this system's node names already exist on the ROS domain."""


def discovery_wait(value: float | None = None) -> float:
    """The discovery wait: ``value``, else ``$SUGARCOAT_DISCOVERY_WAIT``, else the default.

    Raises:
        LaunchError: not a number in 0..:data:`MAX_DISCOVERY_WAIT`.
    """
    from sugarcoat.limits import LimitError, check_seconds

    raw: Any = value if value is not None else os.environ.get(DISCOVERY_WAIT_ENV)
    if raw is None or raw == "":
        return DEFAULT_DISCOVERY_WAIT
    try:
        return check_seconds(float(raw), what="discovery wait", maximum=MAX_DISCOVERY_WAIT)
    except (LimitError, ValueError, TypeError) as exc:
        raise LaunchError(f"bad discovery wait {raw!r}", path=DISCOVERY_WAIT_ENV,
                          expected=f"seconds in 0..{MAX_DISCOVERY_WAIT:g}", got=raw,
                          hint=f"unset {DISCOVERY_WAIT_ENV} or give seconds") from exc


def graph_counts(node: Any) -> Counter[str]:
    """How many nodes of each fully qualified name ``node``'s graph holds (duplicates
    counted: ``ros2 node list`` shows them once each). Hidden nodes (a name starting with
    ``_``, e.g. a launcher's warm spare, ``_sugar_spare_<pid>``) are not counted: no
    component has such a name."""
    out: Counter[str] = Counter()
    for name, ns in node.get_node_names_and_namespaces():
        if name.startswith("_"):
            continue
        out[f"/{name}" if ns in ("", "/") else f"{ns.rstrip('/')}/{name}"] += 1
    return out


def count_nodes(node: Any, fqn: str) -> int:
    """How many nodes named ``fqn`` ``node`` sees in the graph."""
    return graph_counts(node)[fqn]


class GraphGuard:
    """Watches the graph for nodes with this launcher's components' names.

    Args:
        fqns: ``{component: its node's fully qualified name}``.
        own: how many nodes of a name this launcher itself has in the graph now
            (threads mode: 1 each once built; processes mode: 0 before the spawn).
        started: ``time.monotonic()`` when the launcher's context was created.
        wait: the discovery wait (s), see :func:`discovery_wait`.
        infrastructure: True for this launcher's own other nodes (Monitor, control plane).
        quiet_after: end the wait this long after ``started`` when nothing but this
            launcher's nodes is in the graph (None: always wait ``wait`` s, as when the
            wait is given explicitly).
    """

    def __init__(self, fqns: Mapping[str, str], own: Callable[[str], int],
                 started: float, wait: float,
                 infrastructure: Callable[[str], bool] | None = None,
                 quiet_after: float | None = QUIET_S) -> None:
        self.quiet_after = quiet_after
        self.fqns = dict(fqns)
        self.own = own
        self.started = started
        self.wait = wait
        self.infrastructure = infrastructure or (lambda _fqn: False)

    def quiet(self, node: Any) -> bool:
        """True when the graph holds nothing but this launcher's own nodes (its
        components and its infrastructure: Monitor, control plane, launcher node)."""
        ours = set(self.fqns.values())
        return all(fqn in ours or self.infrastructure(fqn) for fqn in graph_counts(node))

    def clashes(self, node: Any) -> list[str]:
        """The fully qualified names with more nodes in the graph than this launcher's."""
        counts = graph_counts(node)
        return sorted({fqn for fqn in self.fqns.values() if counts[fqn] > self.own(fqn)})

    def check(self, node: Any) -> None:
        """Raise :class:`NodeClashError` when a clash is in the graph now."""
        found = self.clashes(node)
        if found:
            raise clash_error(found, self.fqns)

    def wait_and_check(self, node: Any, abort: Callable[[], bool] | None = None,
                       period: float = 0.02) -> None:
        """Poll the graph until ``wait`` s after ``started`` (at once when passed).

        Raises:
            NodeClashError: a clash, once every clashing node was found or the wait is
                over (at least :data:`GATHER_S` s after the first was seen).
        """
        deadline = self.started + self.wait
        while True:
            found = self.clashes(node)
            if found:  # the other system's nodes come in one by one: gather them all
                until = max(deadline, time.monotonic() + GATHER_S)
                while time.monotonic() < until and len(found) < len(set(self.fqns.values())):
                    time.sleep(period)
                    found = sorted(set(found) | set(self.clashes(node)))
                raise clash_error(found, self.fqns)
            now = time.monotonic()
            if now >= deadline or (abort is not None and abort()):
                return
            if self.quiet_after is not None and now >= self.started + self.quiet_after \
                    and self.quiet(node):
                return  # nobody else on the domain by now: no one to clash with
            time.sleep(min(period, deadline - now))


def clash_error(found: Iterable[str], fqns: Mapping[str, str]) -> NodeClashError:
    """The error naming the clashing nodes (and their components)."""
    found = sorted(found)
    by_fqn = {v: k for k, v in fqns.items()}
    shown = ", ".join(f"{f} (component {by_fqn[f]})" if by_fqn.get(f, f) != f.rsplit("/", 1)[-1]
                      else f for f in found[:8])
    more = f" and {len(found) - 8} more" if len(found) > 8 else ""
    domain = os.environ.get("ROS_DOMAIN_ID", "0")
    return NodeClashError(
        f"nodes with this system's names already run on ROS domain {domain}: {shown}{more}; "
        "refusing to start (their lifecycle services, actions and status would be shared)",
        path="components", got=found,
        hint="stop the other system, or give this one other node names: a "
             "launch.namespace, an include namespace or a component's `node`; or run it "
             "on another ROS_DOMAIN_ID (the nodes of a system killed with SIGKILL stay on "
             f"the graph until their DDS lease expires, about {GHOST_LEASE_S:g} s)")
