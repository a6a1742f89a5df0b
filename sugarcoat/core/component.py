"""BaseComponent: a managed lifecycle node with declarative I/O, typed config, health status,
fallbacks and runtime services.

The class is glue; the work is done by collaborators:
:class:`~sugarcoat.core.io_wiring.IOWiring` (subscriptions, callbacks, publishers),
:class:`~sugarcoat.core.parameters.ParameterBridge` (config ⇄ ROS parameters),
:class:`~sugarcoat.core.services.ComponentServices` (execute_method, configure_from_file,
replace_topic), :mod:`~sugarcoat.core.run_types` (timed/event/server/action_server),
:class:`~sugarcoat.core.status.StatusPublisher` and
:class:`~sugarcoat.core.fallback_runner.FallbackRunner`; the lifecycle glue and the
start/stop/restart actions live in :class:`~sugarcoat.core.lifecycle.LifecycleActions`.

Lifecycle:

* configure: load ``config_file`` (``/**`` + section named after the node; keys given
  explicitly in ``config`` win), declare parameters, create inputs/outputs, services,
  the status publisher and the fallback runner; ``custom_on_configure()``.
* activate: start the run type and the hosted events; ``custom_on_activate()``.
  deactivate: the reverse. The status heartbeat runs from configure to cleanup (inactive
  and active), so a silent component is a hung one.
* cleanup: destroy every entity made by configure; status back to HEALTHY.
* shutdown / error: tear down from wherever the node is.

A hook or transition that raises makes the transition fail (logged); an exception in
``_execution_step``, an input callback or a server callback is logged and sets a component
failure (the fallbacks then run) — it never kills the process.
"""

from __future__ import annotations

import threading
import traceback
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, ClassVar

from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn

from sugarcoat.config import BaseComponentConfig
from sugarcoat.errors import ComponentError

from .component_config import (
    LOG_SEVERITIES,
    annotated_config_class,
    initial_config,
    load_config_file_into,
)
from .decorators import ActionSpec, collect_actions
from .fallback_runner import FallbackRunner
from .fallbacks import ComponentFallbacks
from .goal_policy import GoalPolicy
from .helpers import ComponentHelpers, TopicProcessors
from .io_wiring import IOWiring
from .lifecycle import LifecycleActions
from .node_init import DeferredNode, check_node_name, nodes_deferred, ros_ready
from .parameters import ParameterBridge
from .ports import raise_port_issues
from .rclpy_adapter import release_state_machine
from .run_types import (
    ComponentRunType,
    RunTypeAttribute,
    RunTypeRunner,
    TimedRunner,
    make_runner,
)
from .services import ComponentServices
from .status import Status, StatusPublisher
from .transition_retry import TransitionRetry

__all__ = ["BaseComponent"]

_SUCCESS = TransitionCallbackReturn.SUCCESS
#: seconds deactivate/cleanup wait for a running ``_execution_step`` before going on anyway
STEP_STOP_WAIT_S = 2.0
_FAILURE = TransitionCallbackReturn.FAILURE


class BaseComponent(DeferredNode, ComponentHelpers, TopicProcessors, LifecycleActions,
                    LifecycleNode):
    """A Sugarcoat component (see the module docstring).

    Construction needs no ROS: when ROS is not initialised yet the rclpy node is created
    later, by the Launcher or on first ROS use (:mod:`sugarcoat.core.node_init`).

    Args:
        component_name: the node name.
        inputs: topics to subscribe to (``callbacks[topic.name]``).
        outputs: topics to publish on (``publishers_dict[topic.name]``).
        config: a config instance of :meth:`config_class`, or a dict for it.
        config_file: YAML/TOML/JSON file read on configure.
        fallbacks: what to do on failures.
        callback_group: for every entity the component creates (default: the node's).
        main_action_type: action type served by the ``action_server`` run type.
        main_srv_type: service type served by the ``server`` run type.
        run_type: ``timed`` (default: ``default_run_type``), ``event``, ``server``,
            ``action_server``.
        **kwargs: passed to ``rclpy.lifecycle.LifecycleNode`` (``context``, ``namespace``...).
    """

    default_run_type: ClassVar[ComponentRunType] = ComponentRunType.TIMED
    #: the run type (any name ``ComponentRunType.from_value`` reads, upstream's too)
    run_type = RunTypeAttribute()
    #: action_server: a new goal preempts the running one (False: it is rejected)
    preempt_running_goal: ClassVar[bool] = True
    #: retries of a configure/activate that raised (core.transition_retry)
    transition_retries: ClassVar[int] = 3
    #: port declarations (core.ports.AllowedTopics list or {key: AllowedTopics}); None: any
    allowed_inputs: ClassVar[Any] = None
    allowed_outputs: ClassVar[Any] = None
    _sugarcoat_actions: ClassVar[dict[str, ActionSpec]] = {}

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        cls._sugarcoat_actions = collect_actions(cls)

    def __init__(
        self,
        component_name: str,
        inputs: Sequence[Any] | None = None,
        outputs: Sequence[Any] | None = None,
        config: BaseComponentConfig | Mapping[str, Any] | None = None,
        config_file: str | Path | None = None,
        fallbacks: ComponentFallbacks | Mapping[str, Any] | None = None,
        callback_group: Any = None,
        main_action_type: type | None = None,
        main_srv_type: type | None = None,
        run_type: str | ComponentRunType | None = None,
        **kwargs: Any,
    ) -> None:
        main_action_name = kwargs.pop("main_action_name", None)  # not node arguments
        main_srv_name = kwargs.pop("main_srv_name", None)
        self._record_node(check_node_name(component_name), kwargs)
        self.main_action_name: str | None = main_action_name
        self.main_srv_name: str | None = main_srv_name
        self.config, self._explicit_config = initial_config(type(self), config)
        ctx = kwargs.get("context")
        if ctx is not None and not ros_ready(ctx):
            raise ComponentError(
                f"cannot create component {component_name!r}: its context is not initialised",
                path=component_name, hint="call rclpy.init(context=...) first",
            )
        self.config_file = str(config_file) if config_file is not None else None
        self._fallbacks = ComponentFallbacks()
        self._fallback_runner: FallbackRunner | None = None
        # None: the node's default group (rclpy puts an entity made with None there)
        self._callback_group = callback_group
        self.main_action_type = main_action_type
        self.main_srv_type = main_srv_type
        self._goal_policy = GoalPolicy(self)
        self.run_type = ComponentRunType.from_value(run_type or self.default_run_type)
        self.health_status = Status(lambda: self.lifecycle_state_id)
        self._wiring = IOWiring(
            self, inputs or [], outputs or [], callback_group,
            on_input=self._on_input, on_error=self._report_exception,
        )
        raise_port_issues(self.get_name(), type(self).__name__, self.inputs, self.outputs,
                          self.allowed_inputs, self.allowed_outputs)
        self._params = ParameterBridge(self, lambda: self.config, self._on_config_changed)
        self._runtime_services = ComponentServices(self, callback_group)
        self._status_pub: StatusPublisher | None = None
        self._runner: RunTypeRunner | None = None
        # held by each step; stopping the run type waits (bounded) for a running step, so
        # a deactivate/cleanup from another thread never destroys what a step is using
        self._step_lock = threading.RLock()
        self._event_actions: list[tuple[Any, Any]] = []
        self._event_watcher: Any = None
        self._retry = TransitionRetry(self)
        self._init_helpers()
        self._init_processors()
        self.fallbacks = fallbacks  # type: ignore[assignment]
        self._apply_log_level()
        if ros_ready(ctx) and not nodes_deferred():  # the node now, as a LifecycleNode would
            try:
                self.rclpy_init_node()
            except Exception:
                self._forget_node()
                raise

    def _node_created(self) -> None:
        """The rclpy node exists: make change_state safe, apply the log level."""
        self._install_safe_change_state()
        self._apply_log_level()

    @property
    def callback_group(self) -> Any:
        """The group of every entity the component creates (default: the node's)."""
        if self._callback_group is None and self.has_ros_node:
            return self.default_callback_group
        return self._callback_group

    @callback_group.setter
    def callback_group(self, group: Any) -> None:
        self._callback_group = group

    # --- class introspection -------------------------------------------------------------
    @classmethod
    def config_class(cls) -> type[BaseComponentConfig]:
        """The config class: the annotation of ``__init__``'s ``config`` parameter, from the
        nearest class of the MRO that annotates it (a subclass whose ``__init__`` does not
        inherits its parent's), else BaseComponentConfig."""
        return annotated_config_class(cls)

    @classmethod
    def get_actions(cls) -> dict[str, ActionSpec]:
        """``{name: ActionSpec}`` of every @component_action / @component_fallback."""
        return dict(cls._sugarcoat_actions)

    # --- views ---------------------------------------------------------------------------
    @property
    def inputs(self) -> list[Any]:
        """The input topics."""
        return self._wiring.inputs

    @property
    def outputs(self) -> list[Any]:
        """The output topics."""
        return self._wiring.outputs

    @property
    def callbacks(self) -> dict[str, Any]:
        """Input callbacks by topic name (filled on configure)."""
        return self._wiring.callbacks

    def subscription(self, topic_name: str) -> Any:
        """The rclpy subscription of an input (None before configure or if unknown)."""
        return self._wiring.subscription(topic_name)

    @property
    def publishers_dict(self) -> dict[str, Any]:
        """Output publishers by topic name (filled on configure)."""
        return self._wiring.publishers

    def latest_msgs(self) -> dict[str, Any]:
        """``{input topic name: latest message}`` of the inputs that received one (what
        live values ``${topic.field}`` of the component's fallback actions read)."""
        return {name: cb.msg for name, cb in list(self.callbacks.items()) if cb.got_msg}

    @property
    def fallbacks(self) -> ComponentFallbacks:
        """The component's fallbacks (bound to it)."""
        return self._fallbacks

    @fallbacks.setter
    def fallbacks(self, value: ComponentFallbacks | Mapping[str, Any] | None) -> None:
        """Set (and bind) the fallbacks; a dict is read with ComponentFallbacks.from_dict."""
        if value is None:
            value = ComponentFallbacks()
        elif isinstance(value, Mapping):
            value = ComponentFallbacks.from_dict(dict(value), owner=self.get_name())
        value.bind(self)
        self._fallbacks = value
        if self._fallback_runner is not None:
            self._fallback_runner.set_fallbacks(value)

    @property
    def fallback_runner(self) -> FallbackRunner | None:
        """The fallback runner (configured components only)."""
        return self._fallback_runner

    # --- user hooks ----------------------------------------------------------------------
    def custom_on_configure(self) -> None:
        """Called at the end of configure."""

    def custom_on_activate(self) -> None:
        """Called at the end of activate."""

    def custom_on_deactivate(self) -> None:
        """Called at the start of deactivate."""

    def custom_on_cleanup(self) -> None:
        """Called at the start of cleanup."""

    def custom_on_shutdown(self) -> None:
        """Called at the start of shutdown."""

    def custom_on_error(self) -> None:
        """Called when a transition raised (error processing)."""

    def _execution_step(self) -> None:
        """One step of work (timed: at loop_rate; event: after each input message)."""

    def main_service_callback(self, request: Any, response: Any) -> Any:
        """Serve ``main_srv_type`` (server run type). Override it."""
        raise NotImplementedError(f"{type(self).__name__}.main_service_callback")

    def main_action_callback(self, goal_handle: Any) -> Any:
        """Execute a goal of ``main_action_type`` (action_server run type). Override it."""
        raise NotImplementedError(f"{type(self).__name__}.main_action_callback")

    # --- events hosted by the component --------------------------------------------------
    def add_event_actions(self, event: Any, actions: Any) -> None:
        """Host ``event`` → ``actions`` in this component (watched while active)."""
        self._event_actions.append((event, actions))

    @property
    def hosted_events(self) -> list[tuple[Any, Any]]:
        """The ``(event, actions)`` pairs this component hosts (:meth:`add_event_actions`)."""
        return list(self._event_actions)

    def fire_hosted_event(self, name: str) -> bool:
        """Fire hosted event ``name`` now (its actions queued); False when it is not
        watched (unknown, or the component is not active)."""
        watcher = self._event_watcher
        return watcher is not None and bool(watcher.fire(name))

    # --- lifecycle -----------------------------------------------------------------------
    @property
    def transition_retry(self) -> TransitionRetry:
        """The retries of a failed configure/activate (``outcome``, ``failures``)."""
        return self._retry

    def _transition(self, name: str, steps: Any) -> TransitionCallbackReturn:
        try:
            steps()
        except Exception as exc:  # noqa: BLE001 - a failed transition, never a crash
            self.get_logger().error(
                f"{name} failed: {type(exc).__name__}: {exc}\n{traceback.format_exc()}"
            )
            if name == "configure":  # keep status and fallbacks: they report and heal it
                self._teardown_configured(keep_supervision=True)
            if name in ("configure", "activate"):
                self._retry.failed(name, exc)
            return _FAILURE
        if name in ("configure", "activate"):
            self._retry.succeeded(name)
        return _SUCCESS

    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        return self._transition("configure", self._configure)

    def _configure(self) -> None:
        self._load_config_file()
        self._apply_log_level()
        self._params.declare()
        self._wiring.create()
        self._apply_processors()
        self._runtime_services.create()
        if self._status_pub is None:
            self._status_pub = StatusPublisher(
                self, self.health_status, self.config.heartbeat_rate, self.callback_group
            )
        # the heartbeat runs in every configured state (inactive and active), so that a
        # supervisor can tell a hung process from a component that deactivated itself
        self._status_pub.start_heartbeat()
        if self._fallback_runner is None:
            self._fallback_runner = FallbackRunner(
                self.fallbacks, self.health_status, self.get_logger(), node=self,
                rate=self.config.fallback_rate, callback_group=self.callback_group,
            )
            self._fallback_runner.start()
        self.custom_on_configure()

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        return self._transition("activate", self._activate)

    def _activate(self) -> None:
        if self._runner is None:
            self._runner = make_runner(self.run_type, self)
        self._runner.start()
        self._start_events()
        self.custom_on_activate()

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        return self._transition("deactivate", self._deactivate)

    def _deactivate(self) -> None:
        try:
            self.custom_on_deactivate()
        finally:
            self._stop_running()

    def _stop_running(self) -> None:
        if self._event_watcher is not None:
            self._event_watcher.stop()
            self._event_watcher = None
        # a step stuck for good (a hung driver) must not block the shutdown: bounded wait
        locked = self._step_lock.acquire(timeout=STEP_STOP_WAIT_S)
        try:
            if self._runner is not None:
                self._runner.stop()
                self._runner = None
        finally:
            if locked:
                self._step_lock.release()

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        def steps() -> None:
            try:
                self.custom_on_cleanup()
            finally:
                self._teardown_configured()

        return self._transition("cleanup", steps)

    def _teardown_configured(self, keep_supervision: bool = False) -> None:
        self._stop_running()
        self._runtime_services.destroy()
        self._wiring.destroy()
        if keep_supervision:  # a failed configure: status and fallbacks keep running
            return
        self._retry.close()
        if self._fallback_runner is not None:
            self._fallback_runner.close()
            self._fallback_runner = None
        if self._status_pub is not None:
            self._status_pub.close()
            self._status_pub = None
        self.health_status.set_healthy()

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        def steps() -> None:
            try:
                self.custom_on_shutdown()
            finally:
                self._teardown_configured()

        return self._transition("shutdown", steps)

    def on_error(self, state: LifecycleState) -> TransitionCallbackReturn:
        self.get_logger().error(f"error processing (from {state.label})")
        try:
            self.custom_on_error()
        except Exception as exc:  # noqa: BLE001
            self.get_logger().error(f"custom_on_error raised: {exc}")
        self._teardown_configured()
        return _SUCCESS  # back to unconfigured

    def destroy_node(self) -> None:
        """Stop the timers and collaborators, then destroy the node (if it was made)."""
        if not self.has_ros_node:
            self._forget_node()  # never created: nothing to destroy, no node from now on
            return
        try:
            self._teardown_configured()
        except Exception as exc:  # noqa: BLE001 - destroying anyway
            self.get_logger().debug(f"teardown before destroy: {exc}")
        release_state_machine(self)  # else the node stays in the graph until collected
        super().destroy_node()

    # --- helpers -------------------------------------------------------------------------
    def _load_config_file(self) -> None:
        if not self.config_file:
            return
        load_config_file_into(self.config, self._explicit_config, self.config_file,
                              self.get_name())

    def _apply_log_level(self) -> None:
        level = LOG_SEVERITIES.get(self.config.log_level)
        if level is not None:
            self.get_logger().set_level(level)

    def _on_config_changed(self, names: list[str]) -> None:
        if "log_level" in names:
            self._apply_log_level()
        if "loop_rate" in names and isinstance(self._runner, TimedRunner):
            self._runner.set_rate(self.config.loop_rate)

    def _start_events(self) -> None:
        if not self._event_actions or self._event_watcher is not None:
            return
        from sugarcoat.core.event_watcher import EventWatcher

        watcher = EventWatcher(self, callback_group=self.callback_group)
        for event, actions in self._event_actions:
            watcher.add(event, actions)
        watcher.start()
        self._event_watcher = watcher

    def _report_exception(self, where: str, exc: BaseException) -> None:
        text = f"{where}: {type(exc).__name__}: {exc}"
        if self.health_status.message != text:
            self.get_logger().error(f"{text}\n{''.join(traceback.format_exception(exc))}")
        self.health_status.set_fail_component([self.get_name()], msg=text)

    def _guarded_step(self) -> None:
        with self._step_lock:
            if self._runner is None:  # stopped while this timer call was waiting
                return
            self._run_step_helpers()
            try:
                self._execution_step()
            except Exception as exc:  # noqa: BLE001 - the fallbacks handle it
                self._report_exception("_execution_step", exc)

    def _on_input(self, topic_name: str, msg: Any) -> None:
        if self.run_type is ComponentRunType.EVENT and self._runner is not None:
            with self._step_lock:
                if self._runner is not None and self._runner.running:
                    self.triggering_topic = topic_name
                    self._run_step_helpers()
                    self._execution_step()

    def _guarded_service(self, request: Any, response: Any) -> Any:
        try:
            return self.main_service_callback(request, response)
        except Exception as exc:  # noqa: BLE001
            self._report_exception("main_service_callback", exc)
            return response

    def _guarded_action(self, goal_handle: Any) -> Any:
        def run(handle: Any) -> Any:
            try:
                return self.main_action_callback(handle)
            except Exception as exc:  # noqa: BLE001
                self._report_exception("main_action_callback", exc)
                handle.abort()
                return self.main_action_type.Result()  # type: ignore[union-attr]

        return self._goal_policy.execute(goal_handle, run)

    def goal_preempted(self, goal_handle: Any) -> bool:
        """True when a newer goal preempted ``goal_handle`` (action_server run type): the
        ``main_action_callback`` should return (the goal ends aborted)."""
        return self._goal_policy.preempted(goal_handle)


BaseComponent._sugarcoat_actions = collect_actions(BaseComponent)
