"""The Launcher: brings a set of components up in order, supervises, shuts down cleanly.

Example:
    >>> launcher = Launcher(activation_timeout=10.0)               # doctest: +SKIP
    >>> launcher.add_pkg([battery, driver], depends_on={"driver": ["battery"]},
    ...                  multiprocessing=True)                     # doctest: +SKIP
    >>> launcher.on(low_battery, Action(driver.halt))              # doctest: +SKIP
    >>> result = launcher.bringup()     # blocks until SIGINT/SIGTERM  # doctest: +SKIP

``bringup()`` = ``start()`` (returns once every component is ACTIVE, or raises) + wait for
a signal or :meth:`request_shutdown` + ``stop()``. Tests and the CLI may drive
``start()`` / ``status()`` / ``stop()`` themselves.
"""

from __future__ import annotations

import itertools
import logging
import os
import threading
import time
from collections.abc import Callable
from typing import Any

from sugarcoat.errors import LaunchError
from sugarcoat.launch.backend import LauncherBackend
from sugarcoat.launch.control_serving import ControlServing
from sugarcoat.launch.declaration import PackageDeclaration, _name_of
from sugarcoat.launch.description import ComponentSpec, describe_component
from sugarcoat.launch.giveup import GiveupActions
from sugarcoat.launch.log_levels import RclpyLogLevels
from sugarcoat.launch.memory import HeapTrimmer
from sugarcoat.launch.node_guard import NodeGuarding
from sugarcoat.launch.ordering import DependencyGraph
from sugarcoat.launch.policy import RestartPolicy
from sugarcoat.launch.results import ComponentInfo, LaunchResult
from sugarcoat.launch.signals import SignalHandling
from sugarcoat.launch.upstream_api import UpstreamLauncherAPI
from sugarcoat.limits import MAX_WAIT_S, LimitError, check_seconds

__all__ = ["Launcher"]

_log = logging.getLogger("sugarcoat.launch")
_instances = itertools.count()


class Launcher(PackageDeclaration, ControlServing, NodeGuarding, GiveupActions,
               SignalHandling, UpstreamLauncherAPI):
    """Brings components up as managed lifecycle nodes, in threads or processes.

    Args:
        namespace: ROS namespace of components built from specs.
        config_file: configuration file every component built from a spec loads.
        activation_timeout: seconds until every component must be ACTIVE.
        restart_policy: what happens when a component process dies or hangs.
        hang_timeout: seconds without a status heartbeat before a process counts as hung.
        shutdown_grace: seconds for the orderly shutdown before SIGTERM/SIGKILL.
        executor: executor strategy of in-process nodes (``auto`` default, see
            :mod:`sugarcoat.launch.executors`).
        name: the system's name (names the launcher's and the Monitor's nodes, and the
            control plane's namespace ``/_sugar/<name>/``).
        host: the host part this launcher runs (default: this machine's host name).
        system_file: the system file it runs (shown by ``sugar status``).
        control: serve the control plane (docs/control-plane.md).
        exclusive: refuse to start (ControlError, before anything is created) when another
            launcher of the same system and host runs on this ROS domain; else such a
            clash only leaves the control plane unserved, with a warning.
        share: this host's share of a system split over hosts
            (:class:`~sugarcoat.launch.hosts.HostShare`): remote ``depends_on``, lifecycle
            requests to other hosts, host liveness on the main host.
        transport: processes mode: ``auto`` gives the children the transport profile of
            :mod:`sugarcoat.launch.transport`; ``default`` leaves the middleware's defaults.
        spare: processes mode: warm spare processes kept for restarts (``True``: one,
            ``False``/0: none; :mod:`sugarcoat.launch.spare`); none with the restart policy
            ``never``.
        intra_process: threads mode: components hand each other the message object
            instead of serializing it through DDS when no subscriber outside the process
            is matched (:mod:`sugarcoat.io.intra_process`; default True). No effect in
            processes mode (one component per process).
        shm_delivery: processes mode: component processes hand each other messages with
            byte arrays (Image, PointCloud2...) through shared memory when no subscriber
            outside them is matched (:mod:`sugarcoat.io.shm_delivery`; default True).
        discovery_wait: seconds (from the creation of its ROS context) during which the
            graph is watched for nodes with its components' names before the first
            transition (default ``$SUGARCOAT_DISCOVERY_WAIT`` or 1 s; see
            :mod:`sugarcoat.launch.graph_guard`): such a clash is a ``NodeClashError``.
    """

    def __init__(
        self,
        namespace: str = "",
        config_file: str | None = None,
        activation_timeout: float = 10.0,
        restart_policy: RestartPolicy | None = None,
        hang_timeout: float = 1.0,
        shutdown_grace: float = 5.0,
        executor: str = "auto",
        name: str = "sugarcoat",
        host: str | None = None,
        system_file: str = "",
        control: bool = True,
        exclusive: bool = False,
        share: Any = None,
        transport: str = "auto",
        discovery_wait: float | None = None,
        spare: bool | int = True,
        intra_process: bool = True,
        shm_delivery: bool = True,
    ) -> None:
        if activation_timeout is None:  # upstream's default: ours
            activation_timeout = 10.0
        if activation_timeout <= 0:
            raise LaunchError("activation_timeout must be > 0", expected="> 0",
                              got=activation_timeout, path="launch.activation_timeout")
        self.namespace = namespace
        self.config_file = config_file
        self.activation_timeout = float(activation_timeout)
        self.restart_policy = restart_policy or RestartPolicy()
        self.hang_timeout = float(hang_timeout)
        self.shutdown_grace = float(shutdown_grace)
        self.executor = executor
        self.name = name
        from sugarcoat.control.names import default_host, ros_token

        self.host = ros_token(host) if host else default_host()
        self.system_file = system_file
        self._control_enabled = control
        self._exclusive = exclusive
        self._share = share
        from sugarcoat.launch.graph_guard import discovery_wait as _discovery_wait

        self.discovery_wait = _discovery_wait(discovery_wait)
        #: an explicit wait (argument or environment) is waited out even on a quiet domain
        self.discovery_exact = discovery_wait is not None or bool(
            os.environ.get("SUGARCOAT_DISCOVERY_WAIT"))
        self._control: Any = None
        self._run_lock: Any = None
        self.transport = transport
        self.spare = max(0, int(spare))
        if not isinstance(intra_process, bool):
            raise LaunchError("intra_process must be true or false", expected="bool",
                              got=intra_process, path="launch.intra_process")
        self.intra_process = intra_process
        if not isinstance(shm_delivery, bool):
            raise LaunchError("shm_delivery must be true or false", expected="bool",
                              got=shm_delivery, path="launch.shm_delivery")
        self.shm_delivery = shm_delivery
        self._suffix = f"{os.getpid()}_{next(_instances)}"
        self._components: list[Any] = []
        self._depends_on: dict[str, list[str]] = {}
        self._to_activate: list[str] = []
        self._events_actions: dict[Any, list[Any]] = {}
        self._giveup_hooks: list[Callable[[str], Any]] = []
        self._rclpy_levels = RclpyLogLevels()
        self._multiprocessing: bool | None = None
        #: processes mode: ``{id(live component object): its fqn}`` (described, destroyed)
        self._described: dict[int, str] = {}
        self._backend: LauncherBackend | None = None
        self._graph: DependencyGraph | None = None
        self._monitor: Any = None
        self._queue: Any = None
        self._consumer: threading.Thread | None = None
        self._consumer_stop = threading.Event()
        self._stop_requested = threading.Event()
        self._escalated = threading.Event()
        self._stop_signal: int | None = None
        self._result: LaunchResult | None = None
        self._lock = threading.Lock()
        self._context_for_actions: Any = None
        self.activation_times: dict[str, float] = {}
        """``{component: time.monotonic() it reached its start state}`` after start()."""

    # --- running ------------------------------------------------------------------------
    def start(self) -> None:
        """Bring every component up; returns once they are ACTIVE (non-blocking after).

        Raises:
            DependencyCycleError: before anything starts.
            ActivationTimeoutError: a component is not ACTIVE in time (all is stopped).
            LaunchError: a component failed to configure/activate or exited.
        """
        from sugarcoat.launch.class_import import ScriptImportStop, importing_script

        if importing_script():  # a component process imports this script for its class
            raise ScriptImportStop()
        if self._backend is not None:
            raise LaunchError("the launcher is already started")
        if not self._components:
            raise LaunchError("nothing to launch: add_pkg() first")
        names = [_name_of(c) for c in self._components]
        graph = self._share.graph(names, self._depends_on) if self._share is not None \
            else DependencyGraph(names, self._depends_on)
        self._claim_system()  # before anything is created: a second launch is refused here
        self._graph = graph
        from sugarcoat.protocol.events import InternalEventQueue

        self._queue = InternalEventQueue()
        started = time.monotonic()  # the ROS context (discovery) starts now
        try:
            backend = self._make_backend()
        except BaseException:
            if self._run_lock is not None:
                self._run_lock.release()
                self._run_lock = None
            raise
        self._backend = backend
        try:
            if self._described:  # their bound-method actions run in their processes
                from sugarcoat.launch.remote_actions import remote_events

                self._events_actions = remote_events(
                    self._events_actions, self._described, lambda: self._monitor)
            self._monitor = self._make_monitor(backend, names)
            if self._monitor is not None:
                backend.add_node(self._monitor)
            guard = self._graph_guard(backend, started)
            guard.check(self._graph_node(backend))  # what discovery found so far
            self._start_control(backend)
            if self._share is not None:
                self._share.attach(self, graph, self._queue)
            self._start_consumer()
            if self._multiprocessing:
                self._prepare_giveup_actions()
            # right before the first transition: until discovery_wait after the context
            guard.wait_and_check(self._graph_node(backend), abort=self._stop_requested.is_set)
            self.activation_times = backend.start(
                graph, list(self._to_activate), self.activation_timeout,
                abort=self._abort_check)
            if not self._multiprocessing:  # processes: the RemoteDriver checks every request
                self._watch_late_clashes(guard, self._graph_node(backend))
            if self._control is not None:
                self._control.set_phase("running")
        except BaseException as exc:
            clash = self._clash(backend, exc)
            # threads mode, on a clash: never-configured nodes are destroyed without a
            # transition (their transition events would reach the other system's listeners)
            self._teardown(quiet=clash is not None and not self._multiprocessing)
            if clash is not None:
                raise clash from None
            raise

    def _make_backend(self) -> LauncherBackend:
        if self._multiprocessing:
            from sugarcoat.launch.processes_backend import ProcessesBackend

            specs = []
            for comp in self._components:
                spec = describe_component(comp)
                if not isinstance(comp, ComponentSpec):
                    self._described[id(comp)] = spec.fqn
                if not spec.namespace and self.namespace:
                    spec.namespace = self.namespace
                if self.config_file and not spec.config_file:
                    spec.config_file = self.config_file
                spec.rclpy_log_level = spec.rclpy_log_level or self._rclpy_levels.of(spec.name)
                specs.append(spec)
                if not isinstance(comp, ComponentSpec):
                    comp.destroy_node()  # it lives in its own process from now on
            self._components = list(specs)
            backend = ProcessesBackend(
                specs,
                self.restart_policy,
                hang_timeout=self.hang_timeout,
                activation_timeout=self.activation_timeout,
                node_name=f"{self.name}_launcher_{self._suffix}",
                transport=self.transport,
                spare=self.spare,
                shm_delivery=self.shm_delivery,
            )
            backend.giveup_handlers.append(self._run_giveup)
            return backend
        from sugarcoat.launch.threads_backend import ThreadsBackend

        self._rclpy_levels.apply_here()  # before the nodes: they log as they are made
        backend = ThreadsBackend(
            list(self._components),
            namespace=self.namespace,
            executor=self.executor,
            config_file=self.config_file,
            intra_process=self.intra_process,
        )
        try:
            backend.build()
        except BaseException:
            backend.close()  # nodes built so far, an owned context
            raise
        return backend

    def _make_monitor(self, backend: LauncherBackend, names: list[str]) -> Any:
        from sugarcoat.core.monitor import Monitor

        extra: dict[str, Any] = {"namespace": self.namespace} if self.namespace else {}
        if self._multiprocessing:  # only the processes we started are believed
            pids = getattr(getattr(backend, "supervisor", None), "pids", None)
            if pids is not None:
                extra["status_pid"] = lambda name: pids().get(name)
        else:
            extra["status_pid"] = lambda _name: os.getpid()
        return Monitor(
            node_name=f"{self.name}_monitor_{self._suffix}",
            components_names=names,
            addresses=self.addresses,
            events_actions=self._events_actions,
            internal_events=self._queue,
            context=backend.context,
            # threads mode drives transitions in-process: the Monitor's clients (1.7 ms of
            # DDS entities each) are made on first use; processes mode wants discovery early
            eager_clients=bool(self._multiprocessing),
            **extra,
        )

    def _abort_check(self) -> LaunchError | None:
        if self._stop_requested.is_set():
            return LaunchError("bring-up interrupted by a shutdown request")
        return None

    def _event_handlers(self) -> list[Any]:
        """One handler per internal event kind (``protocol.events.KINDS``)."""
        from sugarcoat.protocol.events import OnInternalEvent

        return [
            OnInternalEvent("start", self._handle_lifecycle),
            OnInternalEvent("stop", self._handle_lifecycle),
            OnInternalEvent("restart", self._handle_lifecycle),
            OnInternalEvent("shutdown", lambda _e: self.request_shutdown()),
        ]

    def _start_consumer(self) -> None:
        queue = self._queue
        self._consumer = threading.Thread(
            target=queue.run, args=(self._event_handlers(), self._consumer_stop),
            name="sugar-events",
            daemon=True,
        )
        self._consumer.start()

    def _handle_lifecycle(self, event: Any) -> None:
        component = self.component_key(event.component)  # a node's fqn names it too
        wait = (event.payload or {}).get("wait_time") if event.kind == "restart" else None
        if wait:
            try:  # the same bound as the component's own restart (a peer may emit it too)
                wait = check_seconds(wait, what="restart wait_time", maximum=MAX_WAIT_S)
            except LimitError as exc:
                _log.error("restart of %s refused: %s", component, exc)
                return
        backend = self._backend
        if backend is None or component not in (self._graph.names if self._graph else []):
            if self._share is not None and self._share.remote_lifecycle(
                    component, event.kind, wait or 0.0):
                return
            _log.warning("internal event for unknown component: %r", event)
            return
        if wait:
            fut = backend.request(component, event.kind, wait_time=wait)
        else:
            fut = backend.request(component, event.kind)
        fut.add_done_callback(
            lambda f: f.exception() is None and f.result()
            or _log.error("%s of %s failed", event.kind, component)
        )

    def request_shutdown(self, signum: int | None = None) -> None:
        """Ask a running :meth:`bringup` to shut down (what SIGINT/SIGTERM do)."""
        if signum is not None and self._stop_signal is None:
            self._stop_signal = signum
        self._stop_requested.set()

    def stop(self) -> LaunchResult:
        """Shut everything down in reverse dependency order (idempotent)."""
        with self._lock:
            if self._result is not None:
                return self._result
            unclean = self._teardown()
            backend = self._backend
            status = backend.status() if backend is not None else {}
            gave_up = list(backend.gave_up) if backend is not None else []
            reason = "escalated" if self._escalated.is_set() else (
                "signal" if self._stop_signal is not None else "stopped")
            if self.late_clash is not None:
                reason = "node clash"
            self._result = LaunchResult(
                exit_code=0 if self.late_clash is None else 1,
                reason=reason,
                signal=self._stop_signal,
                gave_up=gave_up,
                unclean=unclean,
                restarts={n: i.restarts for n, i in status.items()},
            )
            return self._result

    def _teardown(self, quiet: bool = False) -> list[str]:
        if self._share is not None:
            self._share.close()
        control, self._control = self._control, None
        if control is not None:
            control.close()
        self._consumer_stop.set()
        if self._queue is not None:
            self._queue.close()
        unclean: list[str] = []
        if self._context_for_actions is not None:
            try:
                self._context_for_actions.close()
            except Exception:  # noqa: S110 - the node may be gone already
                pass
            self._context_for_actions = None
        if self._backend is not None and self._graph is not None:
            if quiet:
                skip = threading.Event()
                skip.set()  # as after a second signal: no orderly transitions
                unclean = self._backend.stop(self._graph, self.shutdown_grace, skip)
            else:
                unclean = self._backend.stop(self._graph, self.shutdown_grace, self._escalated)
        if self._consumer is not None:
            self._consumer.join(timeout=2.0)
        if self._run_lock is not None:
            self._run_lock.release()
            self._run_lock = None
        self._rclpy_levels.restore()
        return unclean

    def bringup(self, config_file: str | None = None, introspect: bool = False,
                launch_debug: bool = False, *, duration: float | None = None,
                on_tick: Callable[[], Any] | None = None,
                tick_period: float = 0.5) -> LaunchResult:
        """Start, block until SIGINT/SIGTERM (or :meth:`request_shutdown`), stop.

        A second signal escalates: children are SIGKILLed and the orderly shutdown is cut
        short; a third exits the process at once.

        Args:
            config_file: upstream's argument: every component loads this file
                (:meth:`configure`).
            introspect: upstream's argument (it printed the ROS launch description): the
                components and their modes are logged instead.
            launch_debug: upstream's argument (ROS launch's debug output): no effect, there
                is no ROS launch here.
            duration: stop by itself after this many seconds of running (None: until a
                signal or :meth:`request_shutdown`).
            on_tick: called every ``tick_period`` seconds while running (the CLI's live
                table); an exception from it is logged and does not stop the system.
            tick_period: seconds between two ``on_tick`` calls.

        Raises:
            DependencyCycleError, ActivationTimeoutError, LaunchError: bring-up failed
                (everything started has been shut down).
        """
        if config_file is not None:
            self.configure(config_file)
        if introspect:
            _log.info("bring-up of %s (%s): %s", self.name, self.mode,
                      ", ".join(_name_of(c) for c in self._components))
        previous = self._install_signals()
        try:
            try:
                self.start()
            except LaunchError:
                if self._stop_requested.is_set():
                    return self.stop()
                raise
            deadline = None if duration is None else time.monotonic() + duration
            trimmer = HeapTrimmer()
            while True:
                wait = tick_period
                if deadline is not None:
                    wait = min(wait, max(0.0, deadline - time.monotonic()))
                if self._stop_requested.wait(wait):
                    break
                if on_tick is not None:
                    try:
                        on_tick()
                    except Exception:
                        _log.exception("on_tick failed")
                trimmer.maybe()  # large messages gone: give their memory back
                if deadline is not None and time.monotonic() >= deadline:
                    break
            return self.stop()
        finally:
            self._restore_signals(previous)

    # --- observation --------------------------------------------------------------------
    def status(self) -> dict[str, ComponentInfo]:
        """Per component: lifecycle state, health, restarts, pid (the CLI's live table)."""
        if self._backend is None:
            return {
                _name_of(c): ComponentInfo(_name_of(c), "down", mode=self.mode)
                for c in self._components
            }
        return self._backend.status()

    def pids(self) -> dict[str, int | None]:
        """Pid of every component (threads mode: this process)."""
        return {n: i.pid for n, i in self.status().items()}

    @property
    def components(self) -> list[Any]:
        """The components added (live nodes or descriptions; after a processes-mode
        start, their descriptions)."""
        return list(self._components)

    @property
    def monitor(self) -> Any:
        """The Monitor node (None before start or when unavailable)."""
        return self._monitor

    @property
    def control(self) -> Any:
        """The control-plane server (None before start, after stop, or when not served)."""
        return self._control

    @property
    def backend(self) -> LauncherBackend | None:
        """The running backend (threads or processes)."""
        return self._backend
