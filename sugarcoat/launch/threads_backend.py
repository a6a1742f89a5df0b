"""Threads mode: every component is a node of the launcher process.

Nodes are spun by an :class:`ExecutorPool` (one EventsExecutor per component by
default, see docs/internals.md); lifecycle transitions are direct ``trigger_*`` calls
through a :class:`LocalDriver` (no service round trip). An exception escaping a callback
is counted, logged, reported to the component (``on_callback_error`` if it has one) and
never ends the process.
"""

from __future__ import annotations

import logging
import os
import sys
import threading
import time
from concurrent.futures import Future
from typing import Any

from sugarcoat.core.rclpy_adapter import release_state_machine
from sugarcoat.errors import LaunchError, SugarcoatError
from sugarcoat.launch.description import ComponentSpec
from sugarcoat.launch.executors import ExecutorPool
from sugarcoat.launch.lifecycle_driver import LocalDriver
from sugarcoat.launch.ordering import DependencyGraph
from sugarcoat.launch.results import ComponentInfo
from sugarcoat.launch.retry_wait import LocalRetries
from sugarcoat.launch.sequencing import bring_up, shut_down, take_down
from sugarcoat.protocol import lifecycle
from sugarcoat.protocol.health import health_name

__all__ = ["ThreadsBackend"]

_log = logging.getLogger("sugarcoat.launch.threads")

#: seconds the process may still take to end after the second signal (threads cannot be
#: killed: a worker stuck in user code would otherwise keep the interpreter from exiting)
ESCALATION_EXIT_S = 3.0


def _has_node(component: Any) -> bool:
    """False for a component whose rclpy node is not created yet (built before ROS)."""
    return bool(getattr(component, "has_ros_node", True))


class ThreadsBackend:
    """Runs components in this process.

    Args:
        components: live nodes and/or :class:`ComponentSpec` (built here, in
            ``context``). A component built before ROS was initialised (no node yet) gets
            its node here, in ``context``.
        context: the rclpy context; None → the context of the first live node that has
            one, else a new one owned (initialised and shut down) by this backend.
        namespace: namespace for components built from specs.
        executor: :data:`sugarcoat.launch.executors.STRATEGIES` entry.
        intra_process: deliver messages between the nodes of ``context`` in-process
            (:mod:`sugarcoat.io.intra_process`; turned on for the context here, off again
            at :meth:`close`).
    """

    mode = "threads"

    def __init__(
        self,
        components: list[Any],
        context: Any = None,
        namespace: str = "",
        executor: str = "auto",
        config_file: str | None = None,
        intra_process: bool = True,
    ) -> None:
        self._items = components
        self._namespace = namespace
        self._config_file = config_file
        self._strategy = executor
        self._owns_context = False
        if context is None:
            live = [c for c in components
                    if not isinstance(c, ComponentSpec) and _has_node(c)]
            context = live[0].context if live else None
        if context is None:
            import rclpy
            from rclpy.context import Context
            from rclpy.signals import SignalHandlerOptions

            context = Context()
            rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
            self._owns_context = True
        self.context = context
        from sugarcoat.io.intra_process import enable

        #: the context's in-process registry (None: in-process delivery off)
        self.intra_process = enable(context, intra_process)
        self.nodes: dict[str, Any] = {}
        self.driver = LocalDriver(workers=4)
        self.pool = ExecutorPool(executor, context=context, on_error=self._on_error)
        self.extra_nodes: list[Any] = []
        self.node: Any = None  # no launcher node of its own
        self.gave_up: list[str] = []  # in-process components never give up
        self._closed = False
        self._stopping = threading.Event()

    # --- setup ------------------------------------------------------------------------
    def build(self) -> list[str]:
        """Build the spec'd components; returns every component name in order."""
        names = []
        for item in self._items:
            if isinstance(item, ComponentSpec):
                if self._namespace and not item.namespace:
                    item.namespace = self._namespace
                if self._config_file and not item.config_file:
                    item.config_file = self._config_file
                try:
                    node = item.build(context=self.context)
                except SugarcoatError:
                    raise
                except Exception as exc:
                    raise LaunchError(
                        f"cannot build component {item.name!r}: {type(exc).__name__}: {exc}",
                        path=f"components.{item.name}",
                    ) from exc
                name = item.name
            else:
                node = item
                name = node.get_name()
                if not _has_node(node):  # built before ROS was up: its node, here
                    node.rclpy_init_node(context=self.context)
            self.nodes[name] = node
            self.driver.add(name, node)
            names.append(name)
        return names

    def add_node(self, node: Any) -> None:
        """Spin an extra node (the Monitor) alongside the components."""
        self.extra_nodes.append(node)
        self.pool.add(node)

    def _on_error(self, name: str, exc: BaseException) -> None:
        node = self.nodes.get(name)
        hook = getattr(node, "on_callback_error", None)
        if callable(hook):
            hook(exc)
        else:
            status = getattr(node, "health_status", None)
            if status is not None and hasattr(status, "set_fail_component"):
                status.set_fail_component(component_names=[name])

    # --- lifecycle ----------------------------------------------------------------------
    def start(self, graph: DependencyGraph, to_activate: list[str], timeout: float,
              abort: Any = None) -> dict[str, float]:
        """Spin every node, then configure/activate in order."""
        for name in graph.names:
            self.pool.add(self.nodes[name], name)
        return bring_up(graph, self.driver, to_activate, timeout, abort=abort,
                        retries=LocalRetries(self.driver.node))

    def stop(self, graph: DependencyGraph, grace: float,
             escalated: threading.Event | None = None) -> list[str]:
        """Take the components down in reverse order, stop spinning, destroy the nodes."""
        if self._closed:
            return []
        self._interrupt_waits()
        unclean: list[str] = []
        if escalated is None or not escalated.is_set():
            unclean = shut_down(
                graph,
                lambda n: self.driver.submit(take_down, self.driver, n, grace),
                grace,
                escalated=escalated,
            )
        self.close()
        return unclean

    def _interrupt_waits(self) -> None:
        self._stopping.set()
        for node in self.nodes.values():
            interrupt = getattr(node, "interrupt_waits", None)
            if callable(interrupt):
                try:
                    interrupt()
                except Exception:  # noqa: S110 - best effort on the way out
                    pass

    def kill_now(self) -> None:
        """The second signal: cut waits short, and end the process :data:`ESCALATION_EXIT_S`
        seconds from now if it is still running then (whatever a worker thread is doing)."""
        self._interrupt_waits()

        def exit_later() -> None:
            time.sleep(ESCALATION_EXIT_S)
            try:
                sys.stderr.write(f"sugar: still running {ESCALATION_EXIT_S:g} s after the "
                                 "second signal (a component thread is stuck): exiting now\n")
                sys.stderr.flush()
                sys.stdout.flush()
            finally:
                os._exit(130)

        threading.Thread(target=exit_later, name="sugar-escalation-exit", daemon=True).start()

    def close(self) -> None:
        """Join the executor threads, destroy nodes, shut down an owned context."""
        if self._closed:
            return
        self._closed = True
        joined = self.pool.stop(timeout=2.0)
        self.driver.close()
        if joined:
            for node in list(self.nodes.values()) + self.extra_nodes:
                release_state_machine(node)
                try:
                    node.destroy_node()
                except Exception:  # noqa: S110 - already destroyed
                    pass
        if self.intra_process is not None:
            from sugarcoat.io.intra_process import enable

            enable(self.context, False)
        if self._owns_context:
            self.context.try_shutdown()

    def request(self, name: str, kind: str, wait_time: float = 0.0) -> Future[bool]:
        """start | stop | restart one component (lifecycle transitions); a restart waits
        ``wait_time`` s between deactivate and activate (ended, without activating, when
        the backend stops)."""
        def run() -> bool:
            return lifecycle.execute(
                kind, lambda: self.driver.state(name),
                lambda step: self.driver.transition_now(name, step),
                lambda: wait_time > 0 and self._stopping.wait(wait_time))

        return self.driver.submit(run)

    # --- status ---------------------------------------------------------------------------
    def status(self) -> dict[str, ComponentInfo]:
        """One row per component."""
        out = {}
        for name, node in self.nodes.items():
            status = getattr(node, "health_status", None)
            value = getattr(status, "value", None)
            health = health_name(value)
            out[name] = ComponentInfo(
                name=name,
                lifecycle_state=self.driver.state(name) if not self._closed else "down",
                health=health,
                pid=os.getpid(),
                mode="threads",
                errors=self.pool.errors.get(name, 0),
            )
        return out
