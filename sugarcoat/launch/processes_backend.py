"""Processes mode: every component in its own OS process, supervised from here.

The launcher process keeps one node (``sugarcoat_launcher``) and the Monitor, spun in the
background; a :class:`RemoteDriver` drives each child through its lifecycle services, and
a :class:`Supervisor` spawns, watches and restarts the children. All children are spawned
at once; their bring-up then follows the dependency graph.

After a crash or a hang the supervisor respawns the process under the restart policy with
``--autostart inactive``: the new process configures itself while DDS discovery runs;
once it answers ``get_state`` this backend activates it if it was ACTIVE (the component
re-arms its events on activate). The children get the transport of
:mod:`sugarcoat.launch.transport` (UDP with big socket buffers plus shared memory) unless
the user configured the middleware. A process that does not come back within the
activation timeout is killed and counts as one more failure. A respawn takes a warm spare
(:mod:`sugarcoat.launch.spare`) when one is ready: ``spare`` of them are kept once the
bring-up is over (none when the restart policy is ``never``). Past ``max_restarts`` the
component's ``on_giveup`` system actions (log, publish...) run here, in the launcher.
"""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Callable
from concurrent.futures import Future
from typing import Any

from sugarcoat.errors import LaunchError
from sugarcoat.launch.description import ComponentSpec
from sugarcoat.launch.executors import ExecutorPool
from sugarcoat.launch.lifecycle_driver import RemoteDriver
from sugarcoat.launch.ordering import DependencyGraph
from sugarcoat.launch.policy import RestartPolicy
from sugarcoat.launch.results import ComponentInfo
from sugarcoat.launch.retry_wait import RemoteRetries, class_retries, spec_retry_period
from sugarcoat.launch.sequencing import bring_up, shut_down, take_down
from sugarcoat.launch.supervisor import Supervisor
from sugarcoat.launch.transport import TransportProfile, has_large_topics
from sugarcoat.protocol import lifecycle
from sugarcoat.protocol.health import health_name

__all__ = ["ProcessesBackend"]

_log = logging.getLogger("sugarcoat.launch.processes")
#: deadline of one ``get_state`` probe of a respawned process (s); then another is sent
_PROBE_S = 0.25


class ProcessesBackend:
    """Runs each component in a child process.

    Args:
        specs: one :class:`ComponentSpec` per component.
        policy: restart policy.
        hang_timeout: seconds without heartbeat before a child counts as hung.
        activation_timeout: deadline of a bring-up (first or after a restart).
        node_name: name of the launcher's own node.
        transport: ``auto`` (our profile for the children) or ``default`` (the
            middleware's defaults): :mod:`sugarcoat.launch.transport`.
        spare: warm spare processes kept for restarts (0: none; none either with the
            restart policy ``never``).
        shm_delivery: give the children a shared-memory delivery directory
            (:mod:`sugarcoat.io.shm_delivery`), removed on close.
    """

    mode = "processes"

    def __init__(
        self,
        specs: list[ComponentSpec],
        policy: RestartPolicy,
        hang_timeout: float = 1.0,
        activation_timeout: float = 10.0,
        node_name: str = "sugarcoat_launcher",
        transport: str = "auto",
        spare: int = 1,
        shm_delivery: bool = True,
    ) -> None:
        import rclpy
        from rclpy.context import Context
        from rclpy.node import Node
        from rclpy.signals import SignalHandlerOptions

        self.transport = TransportProfile(transport, large=has_large_topics(specs),
                                          children=len(specs))
        from sugarcoat.io.shm_delivery import make_directory

        #: the children's shared-memory delivery directory (None: off)
        self.shm_dir = make_directory() if shm_delivery else None
        self.specs = {s.name: s for s in specs}
        self.activation_timeout = activation_timeout
        self.context = Context()
        rclpy.init(context=self.context, signal_handler_options=SignalHandlerOptions.NO)
        self.node = Node(node_name, context=self.context)
        self.pool = ExecutorPool("auto", context=self.context, spin_timeout=1.0)
        self.pool.add(self.node)
        self.driver = RemoteDriver(self.node)
        self.extra_nodes: list[Any] = []
        self.wanted: dict[str, str] = {}  # name -> "active" | "inactive"
        self.gave_up: list[str] = []
        self._bringup_exit: dict[str, int | None] = {}
        #: ``{name: time.monotonic()}`` when a respawned process was last confirmed back
        self.recovered: dict[str, float] = {}
        self._recovered_cv = threading.Condition()
        self._stopping = threading.Event()
        self._closed = False
        self.giveup_handlers: list[Any] = []
        #: ``fn(name, timeout) -> bool``: in-process clients that must reach a respawned
        #: process before it is activated (:meth:`add_node`)
        self.reach_checks: list[Callable[[str, float], bool]] = []
        for spec in specs:
            self.driver.add(spec.name, spec.fqn)
        self.supervisor = Supervisor(
            policy,
            hang_timeout=hang_timeout,
            heartbeat=self._heartbeat,
            on_respawned=self._on_respawned,
            on_exit=self._on_exit,
            on_giveup=self._on_giveup,
            confirm_hang=self._confirm_hang,
            env=lambda _name: self._child_environment(),
            autostart=lambda name: "inactive",  # activate stays the launcher's call
            spares=int(spare) if policy.policy != "never" else 0,
        )
        for spec in specs:
            self.supervisor.add(spec)
        # only the processes started here are believed (their pid is in ComponentStatus)
        self.driver.owner_pid = lambda name: self.supervisor.pids().get(name)

    def _child_environment(self) -> dict[str, str]:
        from sugarcoat.io.shm_delivery import ENV

        env = self.transport.environment(participant_id=self.transport.next_participant_id())
        env.pop(ENV, None)  # a directory of an outer launcher is not ours
        if self.shm_dir is not None:
            env[ENV] = self.shm_dir
        return env

    def add_node(self, node: Any) -> None:
        """Spin an extra node (the Monitor) in the launcher.

        A node with ``confirm_reachable(name, timeout)`` (the Monitor) is asked, when a
        respawned process is brought back, to reach it before it is activated.
        """
        self.extra_nodes.append(node)
        self.pool.add(node)
        confirm = getattr(node, "confirm_reachable", None)
        if callable(confirm):
            self.reach_checks.append(confirm)

    # --- callbacks from the supervisor thread (never block) -----------------------------
    def _heartbeat(self, name: str) -> tuple[int, float | None]:
        hb = self.driver.heartbeat(name)
        return hb.count, hb.last

    def _confirm_hang(self, name: str) -> Future[bool]:
        """True when ``name`` does not answer ``get_state`` within 0.5 s either."""
        return self.driver.submit(lambda: self.driver.get_state_now(name, 0.5) is None)

    def _on_exit(self, name: str, code: int | None, hung: bool) -> None:
        what = "hung" if hung else f"exited with code {code}"
        if name not in self.wanted:
            self._bringup_exit[name] = code
        if not self._stopping.is_set():
            _log.warning("component %s %s", name, what)

    def _on_respawned(self, name: str) -> None:
        self.driver.reset(name)
        self.driver.submit(self._recover, name)

    def _recover(self, name: str) -> bool:
        """See :meth:`_bring_back`; then a new spare may be started."""
        try:
            return self._bring_back(name)
        finally:
            if self.supervisor.spares is not None:
                self.supervisor.spares.release(name)

    def _bring_back(self, name: str) -> bool:
        """Wait until a respawned process brought itself to its wanted state, or fail it.

        The process was started with ``--autostart inactive``: it configures itself while
        DDS discovery runs. Once it answers the launcher's ``get_state`` — an answer comes
        from a live server that can reach us (the dead process's server may still be in
        the DDS graph) — the launcher activates it: ACTIVE is reached only through the
        launcher's call, so whoever sees it ACTIVE can call it (Monitor actions,
        shutdown). Probes are repeated every ``_PROBE_S``. A process whose autostart fails
        exits (code 4) and the restart policy takes over.
        """
        deadline = time.monotonic() + self.activation_timeout
        target = self.wanted.get(name, "active")
        child = self.supervisor.children[name]
        pid, base = child.pid, self.driver.heartbeat(name).count
        ok = armed = False
        while time.monotonic() < deadline and not self._stopping.is_set():
            if child.pid != pid or pid is None:
                return False  # it exited (and maybe was respawned): the supervisor handles it
            hb = self.driver.heartbeat(name)
            if not armed and hb.count > base and hb.lifecycle_state in ("inactive", "active"):
                # it beats: a hang from now on is detected (and killed) even while the
                # launcher's calls cannot reach it yet
                self.supervisor.expect_heartbeat(name, True)
                armed = True
            state = self.driver.get_state_now(name, _PROBE_S)
            if state in ("inactive", "active"):
                self.supervisor.note(name, "answered")
                self._reach(name, deadline)
                self.supervisor.note(name, "reached")
                ok = state == target or (target == "active" and self.driver.transition_now(
                    name, "activate", max(0.05, deadline - time.monotonic())))
                break
        if ok:
            self.driver.set_known_state(name, target)
            with self._recovered_cv:
                self.recovered[name] = time.monotonic()
                self._recovered_cv.notify_all()
        if self._stopping.is_set():
            return ok
        if ok:
            self.supervisor.mark_running(name)
            _log.info("component %s is %s again", name, target.upper())
        elif child.pid == pid:
            self.supervisor.fail(name, f"not {target.upper()} after restart")
        return ok

    def wait_recovered(self, name: str, since: float, timeout: float) -> float | None:
        """Block until a respawned ``name`` is confirmed back after ``since`` (monotonic);
        that time, or None at ``timeout``."""
        deadline = time.monotonic() + timeout
        with self._recovered_cv:
            while self.recovered.get(name, float("-inf")) <= since:
                left = deadline - time.monotonic()
                if left <= 0:
                    return None
                self._recovered_cv.wait(left)
            return self.recovered[name]

    def _reach(self, name: str, deadline: float) -> None:
        """Have the in-process clients (the Monitor's) reach the respawned ``name``."""
        for check in list(self.reach_checks):
            try:
                if check(name, max(0.05, deadline - time.monotonic())):
                    continue
                _log.warning("component %s: %r did not reach the new process", name, check)
            except Exception:  # a check must never break the recovery
                _log.exception("component %s: reachability check %r failed", name, check)

    def _on_giveup(self, name: str) -> None:
        if name not in self.gave_up:
            self.gave_up.append(name)
        _log.error("component %s gave up after %d restarts", name,
                   self.supervisor.children[name].restarts)
        for handler in list(self.giveup_handlers):
            self.driver.submit(handler, name)

    # --- lifecycle ----------------------------------------------------------------------
    def start(self, graph: DependencyGraph, to_activate: list[str], timeout: float,
              abort: Any = None) -> dict[str, float]:
        """Spawn every child at once, then configure/activate in dependency order."""
        targets = graph.closure(to_activate)
        retries = RemoteRetries(  # before the spawn: it counts what the children report
            self.driver, lambda n: class_retries(self.specs[n].component_type),
            lambda n: spec_retry_period(self.specs[n]))
        self.supervisor.start_all()

        def check() -> LaunchError | None:
            for name, code in self._bringup_exit.items():
                return LaunchError(
                    f"component {name!r} exited with code {code} during bring-up",
                    path=f"components.{name}",
                    hint="run it alone: python -m sugarcoat.launch.executable",
                )
            return abort() if abort is not None else None

        def running(name: str) -> None:
            # from now on an exit of this component is handled by the restart policy
            self.wanted[name] = "active"
            self.supervisor.mark_running(name)

        reached = bring_up(graph, self.driver, list(targets), timeout, abort=check,
                           on_active=running, retries=retries)
        if self.supervisor.spares is not None:
            self.supervisor.spares.enable()  # after the cold start, never during it
        for name in graph.names:
            if name not in targets:
                self.wanted[name] = "inactive"
                self.supervisor.mark_running(name)
        return reached

    def stop(self, graph: DependencyGraph, grace: float,
             escalated: threading.Event | None = None) -> list[str]:
        """Orderly shutdown in reverse order; SIGTERM, then SIGKILL what is left.

        A component is taken down (deactivate → cleanup → shutdown) once every component
        that depends on it is *finalized*; its process then exits by itself, and those
        exits are awaited together at the end, so a dependency chain does not pay one
        process teardown per level.
        """
        if self._closed:
            return []
        self._stopping.set()
        self.supervisor.begin_shutdown()
        deadline = time.monotonic() + grace
        unclean: list[str] = []
        if escalated is None or not escalated.is_set():

            def down(name: str) -> bool:
                # False: unresponsive, SIGTERM/SIGKILL follow at once
                return take_down(self.driver, name, max(0.05, deadline - time.monotonic()))

            alive = self.supervisor.pids()
            unclean = shut_down(
                graph,
                lambda n: self.driver.submit(down, n),
                grace,
                skip=lambda n: alive.get(n) is None,
                escalated=escalated,
            )
            for name in graph.names:  # finalized processes exit concurrently
                if alive.get(name) is None or name in unclean:
                    continue
                if escalated is not None and escalated.is_set():
                    break
                if not self.supervisor.wait_exit(name, max(0.0, deadline - time.monotonic())):
                    unclean.append(name)
        if escalated is not None and escalated.is_set():
            killed = self.supervisor.kill_all()
        else:
            killed = self.supervisor.terminate_all(grace=1.0)
        for name in killed:
            if name not in unclean:
                unclean.append(name)
        self.close()
        return unclean

    def kill_now(self) -> None:
        """Escalation: SIGKILL every child at once (second Ctrl-C)."""
        self._stopping.set()
        self.driver.abort()
        self.supervisor.kill_all()

    def close(self) -> None:
        """Reap children, stop the threads, destroy the node, shut the context down."""
        if self._closed:
            return
        self._closed = True
        self._stopping.set()
        if any(p is not None for p in self.supervisor.pids().values()):
            self.supervisor.kill_all()
        self.supervisor.close()
        self.transport.close()
        from sugarcoat.io.shm_delivery import remove_directory

        remove_directory(self.shm_dir)
        self.driver.close()
        joined = self.pool.stop(timeout=2.0)
        if joined:
            for node in [*self.extra_nodes, self.node]:
                try:
                    node.destroy_node()
                except Exception:  # noqa: S110 - already destroyed
                    pass
        self.context.try_shutdown()

    def request(self, name: str, kind: str, wait_time: float = 0.0) -> Future[bool]:
        """start | stop | restart one component through its lifecycle services.

        ``restart`` is deactivate → (``wait_time`` s, ended without activating when the
        backend stops) → activate (the process stays; a crashed process is
        respawned by the supervisor, not by this). ``start``/``restart`` of a component that
        gave up respawns it with a fresh restart budget.
        """
        if kind in ("start", "restart") and self.supervisor.respawn(name):
            # it had given up (or exited): a new process, brought up by _recover
            self.wanted[name] = "active"
            done: Future[bool] = Future()
            done.set_result(True)
            return done

        def step(label: str) -> bool:
            if label == "deactivate":
                self.supervisor.expect_heartbeat(name, False)
            return self.driver.transition_now(name, label, self.activation_timeout)

        def run() -> bool:
            # the first state is asked of the component; after a wait the followed one
            asked = [self.driver.get_state_now(name, 1.0) or self.driver.state(name)]
            if kind == "stop":
                self.supervisor.expect_heartbeat(name, False)
                self.wanted[name] = "inactive"
            ok = lifecycle.execute(
                kind, lambda: asked.pop() if asked else self.driver.state(name), step,
                lambda: wait_time > 0 and self._stopping.wait(wait_time))
            if ok and kind != "stop":
                self.wanted[name] = "active"
                self.supervisor.mark_running(name)
            return ok

        return self.driver.submit(run)

    # --- status ---------------------------------------------------------------------------
    def status(self) -> dict[str, ComponentInfo]:
        """One row per component."""
        out = {}
        now = time.monotonic()
        for name, child in self.supervisor.children.items():
            hb = self.driver.heartbeat(name)
            pid = child.pid
            state = self.driver.state(name)
            if pid is None:
                state = "down"
            elif hb.lifecycle_state and hb.last is not None and now - hb.last < 1.0:
                state = hb.lifecycle_state if state == "unknown" else state
            out[name] = ComponentInfo(
                name=name,
                lifecycle_state=state,
                health=health_name(hb.health),
                restarts=child.restarts,
                pid=pid,
                phase=child.phase,
                mode="processes",
                heartbeat_age=None if hb.last is None else round(now - hb.last, 3),
            )
        return out
