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
import signal
import threading
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any

from sugarcoat.errors import LaunchError
from sugarcoat.launch.description import ComponentSpec, describe_component
from sugarcoat.launch.memory import HeapTrimmer
from sugarcoat.launch.ordering import DependencyGraph
from sugarcoat.launch.policy import RestartPolicy
from sugarcoat.launch.results import ComponentInfo, LaunchResult
from sugarcoat.limits import MAX_WAIT_S, LimitError, check_seconds

__all__ = ["Launcher"]

_log = logging.getLogger("sugarcoat.launch")
_instances = itertools.count()


def _name_of(component: Any) -> str:
    if isinstance(component, ComponentSpec):
        return component.name
    return str(component.get_name())


def _set_log_level(components: Sequence[Any], level: str) -> None:
    """Set ``log_level`` of every component of a package (validated, all or nothing)."""
    levels = ("debug", "info", "warn", "error")
    if level not in levels:
        raise LaunchError("unknown ros_log_level", path="add_pkg.ros_log_level",
                          expected="|".join(levels), got=level)
    for comp in components:
        if isinstance(comp, ComponentSpec):
            comp.config = {**comp.config, "log_level": level}
        elif getattr(comp, "config", None) is not None:
            comp.config.log_level = level
            apply = getattr(comp, "_apply_log_level", None)
            if callable(apply):
                apply()


class Launcher:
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
    ) -> None:
        if activation_timeout is None or activation_timeout <= 0:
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
        self._control: Any = None
        self._run_lock: Any = None
        self._suffix = f"{os.getpid()}_{next(_instances)}"
        self._components: list[Any] = []
        self._depends_on: dict[str, list[str]] = {}
        self._to_activate: list[str] = []
        self._events_actions: dict[Any, list[Any]] = {}
        self._giveup_hooks: list[Callable[[str], Any]] = []
        self._multiprocessing: bool | None = None
        #: processes mode: ``{id(live component object): its fqn}`` (described, destroyed)
        self._described: dict[int, str] = {}
        self._backend: Any = None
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

    # --- declaration ------------------------------------------------------------------
    def add_pkg(
        self,
        components: Sequence[Any],
        events_actions: Mapping[Any, Any] | None = None,
        multiprocessing: bool = False,
        activate_all_components_on_start: bool = True,
        components_to_activate_on_start: Sequence[Any] | None = None,
        depends_on: Mapping[str, Iterable[str]] | None = None,
        ros_log_level: str | None = None,
    ) -> None:
        """Add components (live nodes or :class:`ComponentSpec`) and their events.

        Args:
            components: the components. In processes mode a live node is described,
                destroyed here and rebuilt in its own process.
            events_actions: ``{event: action or [actions]}`` for the Monitor.
            multiprocessing: one process per component (all packages must agree).
            activate_all_components_on_start: activate every component at start.
            components_to_activate_on_start: else, these (names or components; their
                ``depends_on`` are activated too); the others stay INACTIVE.
            depends_on: ``{component: [components that must be ACTIVE first]}``; merged
                with a ``depends_on`` attribute of the components, if they have one.
            ros_log_level: log level of this package's components (``debug|info|warn|
                error``; upstream's per-package level), set in their configs.
        """
        if self._backend is not None:
            raise LaunchError("add_pkg() after start()")
        if self._multiprocessing is not None and self._multiprocessing != multiprocessing:
            raise LaunchError(
                "all packages of a launcher run in one mode",
                expected="threads" if not self._multiprocessing else "processes",
                got="processes" if multiprocessing else "threads",
            )
        names = [_name_of(c) for c in components]
        if ros_log_level is not None:
            _set_log_level(components, ros_log_level)
        if multiprocessing:  # refuse now what a component process could not run
            from sugarcoat.launch.fallback_description import describe_fallbacks

            for comp, name in zip(components, names, strict=True):
                if not isinstance(comp, ComponentSpec):
                    describe_fallbacks(getattr(comp, "fallbacks", None), name)
        self._multiprocessing = bool(multiprocessing)
        self._components.extend(components)
        for comp, name in zip(components, names, strict=True):
            own = getattr(comp, "depends_on", None)
            if own and not callable(own):
                self._depends_on.setdefault(name, []).extend(own)
        for comp, deps in (depends_on or {}).items():
            self._depends_on.setdefault(comp, []).extend(deps)
        if activate_all_components_on_start:
            self._to_activate.extend(names)
        else:
            for c in components_to_activate_on_start or []:
                self._to_activate.append(c if isinstance(c, str) else _name_of(c))
        for event, actions in (events_actions or {}).items():
            self.on(event, actions)

    def on(self, event: Any, action: Any) -> None:
        """Run ``action`` (or a list of actions) when ``event`` fires."""
        acts = list(action) if isinstance(action, list | tuple) else [action]
        self._events_actions.setdefault(event, []).extend(acts)

    def on_giveup(self, hook: Callable[[str], Any]) -> None:
        """Call ``hook(component_name)`` when a component gives up (processes mode)."""
        self._giveup_hooks.append(hook)

    @property
    def mode(self) -> str:
        """``threads`` or ``processes``."""
        return "processes" if self._multiprocessing else "threads"

    @property
    def events_actions(self) -> dict[Any, list[Any]]:
        """The events and their actions, as given to the Monitor."""
        return self._events_actions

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
            self._start_control(backend)
            if self._share is not None:
                self._share.attach(self, graph, self._queue)
            self._start_consumer()
            if self._multiprocessing:
                self._prepare_giveup_actions()
            self.activation_times = backend.start(
                graph, list(self._to_activate), self.activation_timeout,
                abort=self._abort_check)
            if self._control is not None:
                self._control.set_phase("running")
        except BaseException:
            self._teardown()
            raise

    def _claim_system(self) -> None:
        """Take this system part's run lock (see :mod:`sugarcoat.control.lock`)."""
        if self._control_enabled and self._run_lock is None:
            from sugarcoat.control.lock import claim

            self._run_lock = claim(self.name, self.host, self._exclusive)

    def _start_control(self, backend: Any) -> None:
        """Serve the control plane (only when this launcher holds the system's lock)."""
        if self._run_lock is not None:
            from sugarcoat.control.server import ControlServer

            hosted = {s.name: s.fqn for s in self._components
                      if isinstance(s, ComponentSpec)} if self._multiprocessing else {}
            try:
                self._control = ControlServer.serve(self, backend, hosted)
            except ImportError as exc:  # interfaces wheel older than the package
                _log.warning("control plane not served (%s): run make setup", exc)

    def _make_backend(self) -> Any:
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
            )
            backend.giveup_handlers.append(self._run_giveup)
            return backend
        from sugarcoat.launch.threads_backend import ThreadsBackend

        backend = ThreadsBackend(
            list(self._components),
            namespace=self.namespace,
            executor=self.executor,
            config_file=self.config_file,
        )
        try:
            backend.build()
        except BaseException:
            backend.close()  # nodes built so far, an owned context
            raise
        return backend

    def _make_monitor(self, backend: Any, names: list[str]) -> Any:
        try:
            from sugarcoat.core.monitor import Monitor
        except ImportError:
            _log.warning("sugarcoat.core.monitor is not available: no Monitor")
            return None
        extra: dict[str, Any] = {"namespace": self.namespace} if self.namespace else {}
        return Monitor(
            node_name=f"{self.name}_monitor_{self._suffix}",
            components_names=names,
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
        wait = (event.payload or {}).get("wait_time") if event.kind == "restart" else None
        if wait:
            try:  # the same bound as the component's own restart (a peer may emit it too)
                wait = check_seconds(wait, what="restart wait_time", maximum=MAX_WAIT_S)
            except LimitError as exc:
                _log.error("restart of %s refused: %s", event.component, exc)
                return
        backend = self._backend
        if backend is None or event.component not in (self._graph.names if self._graph else []):
            if self._share is not None and self._share.remote_lifecycle(
                    event.component, event.kind, wait or 0.0):
                return
            _log.warning("internal event for unknown component: %r", event)
            return
        if wait:
            fut = backend.request(event.component, event.kind, wait_time=wait)
        else:
            fut = backend.request(event.component, event.kind)
        fut.add_done_callback(
            lambda f: f.exception() is None and f.result()
            or _log.error("%s of %s failed", event.kind, event.component)
        )

    def _giveup_fallback(self, name: str) -> Any:
        comp = next((c for c in self._components if _name_of(c) == name), None)
        fallbacks = getattr(comp, "fallbacks_obj", None) if isinstance(comp, ComponentSpec) \
            else getattr(comp, "fallbacks", None)
        return getattr(fallbacks, "on_giveup", None)

    def _prepare_giveup_actions(self) -> None:
        """Bind the on_giveup system actions to the launcher's node now (processes mode).

        Binding early lets e.g. ``publish_message`` create its publisher and be discovered
        long before a component gives up.
        """
        for name in self._graph.names if self._graph else []:
            fb = self._giveup_fallback(name)
            for action in fb.actions if fb is not None else []:
                if getattr(action, "is_system_action", False) and action.context is None:
                    try:
                        action.bind(self._action_context())
                    except Exception:
                        _log.exception("cannot prepare on_giveup action %r of %s", action, name)

    def _action_context(self) -> Any:
        if self._context_for_actions is None:
            from sugarcoat.core.action_context import ActionContext

            self._context_for_actions = ActionContext(self._backend.node, self._queue)
        return self._context_for_actions

    def _run_giveup(self, name: str) -> None:
        fb = self._giveup_fallback(name)
        if fb is not None:
            for action in fb.actions:
                self._run_system_action(name, action)
        for hook in self._giveup_hooks:
            try:
                hook(name)
            except Exception:
                _log.exception("giveup hook failed for %s", name)

    def _run_system_action(self, name: str, action: Any) -> None:
        """Run one on_giveup action in the launcher (system actions; plain callables)."""
        try:
            if getattr(action, "component", None) is not None or (
                hasattr(getattr(action, "__self__", None), "get_name")
            ):
                _log.info("on_giveup of %s: %r needs the component; skipped", name, action)
                return
            if getattr(action, "is_system_action", False) and action.context is None:
                action.bind(self._action_context())
            action()
        except Exception:
            _log.exception("on_giveup action of %s failed", name)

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
            gave_up = list(getattr(backend, "gave_up", []))
            reason = "escalated" if self._escalated.is_set() else (
                "signal" if self._stop_signal is not None else "stopped")
            self._result = LaunchResult(
                exit_code=0,
                reason=reason,
                signal=self._stop_signal,
                gave_up=gave_up,
                unclean=unclean,
                restarts={n: i.restarts for n, i in status.items()},
            )
            return self._result

    def _teardown(self) -> list[str]:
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
            unclean = self._backend.stop(self._graph, self.shutdown_grace, self._escalated)
        if self._consumer is not None:
            self._consumer.join(timeout=2.0)
        if self._run_lock is not None:
            self._run_lock.release()
            self._run_lock = None
        return unclean

    def bringup(self, duration: float | None = None,
                on_tick: Callable[[], Any] | None = None,
                tick_period: float = 0.5) -> LaunchResult:
        """Start, block until SIGINT/SIGTERM (or :meth:`request_shutdown`), stop.

        A second signal escalates: children are SIGKILLed and the orderly shutdown is cut
        short; a third exits the process at once.

        Args:
            duration: stop by itself after this many seconds of running (None: until a
                signal or :meth:`request_shutdown`).
            on_tick: called every ``tick_period`` seconds while running (the CLI's live
                table); an exception from it is logged and does not stop the system.
            tick_period: seconds between two ``on_tick`` calls.

        Raises:
            DependencyCycleError, ActivationTimeoutError, LaunchError: bring-up failed
                (everything started has been shut down).
        """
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

    # --- signals ------------------------------------------------------------------------
    def _on_signal(self, signum: int, _frame: Any) -> None:
        if not self._stop_requested.is_set():
            _log.info("signal %d: shutting down (again to force)", signum)
            self.request_shutdown(signum)
            return
        if not self._escalated.is_set():
            _log.warning("signal %d again: killing every component", signum)
            self._escalated.set()
            kill = getattr(self._backend, "kill_now", None)
            if kill is not None:
                kill()
            return
        os._exit(130)

    def _install_signals(self) -> dict[int, Any]:
        if threading.current_thread() is not threading.main_thread():
            return {}
        try:
            from rclpy.signals import uninstall_signal_handlers

            uninstall_signal_handlers()
        except Exception:  # noqa: S110 - rclpy without signal handlers
            pass
        previous = {}
        for sig in (signal.SIGINT, signal.SIGTERM):
            previous[sig] = signal.signal(sig, self._on_signal)
        return previous

    @staticmethod
    def _restore_signals(previous: dict[int, Any]) -> None:
        for sig, handler in previous.items():
            signal.signal(sig, handler)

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
    def monitor(self) -> Any:
        """The Monitor node (None before start or when unavailable)."""
        return self._monitor

    @property
    def control(self) -> Any:
        """The control-plane server (None before start, after stop, or when not served)."""
        return self._control

    @property
    def backend(self) -> Any:
        """The running backend (threads or processes)."""
        return self._backend
