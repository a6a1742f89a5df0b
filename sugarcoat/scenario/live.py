"""Live runs: the same scenario against the real system, over DDS, in real time.

:func:`run_live` builds the launcher exactly as ``sugar run`` does (with the scenario's
``live.config`` overrides), starts it, publishes the steps from its own node at their
times, and reads what happened from the trace (``--trace`` JSON lines, so hosted events of
component processes count too) and from subscriptions to the topics of ``published``
expectations. Checks at time ``t`` count what happened by ``t + live.tolerance``
(:func:`sugarcoat.scenario.runner.check_all`).
``status`` steps cannot be injected into a real component and are refused.
"""

from __future__ import annotations

import ast
import copy
import json
import os
import re
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

import attrs

from sugarcoat.scenario.load import LoadedScenario, resolve_topic
from sugarcoat.scenario.model import ScenarioError, Step
from sugarcoat.scenario.observed import ActionCall, Firing, LogText, Message, Observed

__all__ = ["action_call_name", "run_live"]

_CALL = re.compile(r"^(\w+)\((.*)\)$")
_LIFECYCLE = {"start", "stop", "restart", "reconfigure"}
_SERVICES = {"trigger_service", "send_srv_request", "send_action_goal"}


def action_call_name(trace_name: str) -> str | None:
    """The offline name of a traced action (None for publish_message and log).

    ``driver.halt`` stays; ``restart(driver)`` → ``driver.restart``;
    ``update_parameter(driver.speed)`` → ``driver.set_param``; ``update_parameters(d)`` →
    ``d.set_params``; ``trigger_service(/srv)`` → ``/srv``.
    """
    if trace_name in ("publish_message", "log"):
        return None
    m = _CALL.match(trace_name)
    if m is None:
        return trace_name
    fn, arg = m.group(1), m.group(2)
    if fn in _LIFECYCLE:
        return f"{arg}.{fn}"
    if fn == "update_parameter":
        return f"{arg.partition('.')[0]}.set_param"
    if fn == "update_parameters":
        return f"{arg}.set_params"
    if fn in _SERVICES:
        return arg
    return trace_name


def _log_text(message: str) -> str:
    try:
        value = ast.literal_eval(message)  # the trace keeps repr(text): a literal only
    except (ValueError, SyntaxError):
        return message
    return value if isinstance(value, str) else message


def _read_trace(path: Path, wall0: float) -> tuple[list[Firing], list[ActionCall],
                                                    list[LogText]]:
    firings: list[Firing] = []
    calls: list[ActionCall] = []
    logs: list[LogText] = []
    if not path.exists():
        return firings, calls, logs
    for line in path.read_text(encoding="utf-8", errors="replace").splitlines():
        try:
            rec = json.loads(line)
        except ValueError:
            continue
        t = float(rec.get("time", 0.0)) - wall0
        firings.append(Firing(str(rec.get("event")), t, dict(rec.get("values") or {}),
                              str(rec.get("owner", ""))))
        for a in rec.get("actions") or []:
            name = str(a.get("action", ""))
            if name == "log" and a.get("ok"):
                logs.append(LogText(_log_text(str(a.get("message", ""))), t))
            call = action_call_name(name)
            if call is not None:
                calls.append(ActionCall(call, t, None))
    return firings, calls, logs


def _live_model(loaded: LoadedScenario) -> Any:
    model = copy.deepcopy(loaded.system)
    for name, over in loaded.scenario.live.config.items():
        comp = model.components[name]
        model.components[name] = attrs.evolve(comp, config={**comp.config, **over})
    return model


class _Driver:
    """The scenario's own ROS node: publishes the steps, records published messages."""

    def __init__(self, loaded: LoadedScenario, topics: dict[str, Any]) -> None:
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.node import Node

        from sugarcoat.system.build import _make_topic

        self.ctx = Context()
        rclpy.init(context=self.ctx, signal_handler_options=rclpy.SignalHandlerOptions.NO)
        self.node = Node("sugar_test_driver", context=self.ctx)
        self.executor = SingleThreadedExecutor(context=self.ctx)
        self.executor.add_node(self.node)
        self.messages: list[Message] = []
        self._lock = threading.Lock()
        self.t0 = 0.0
        self._topics = topics
        self._make_topic = _make_topic
        self.loaded = loaded
        self.pubs: dict[str, Any] = {}
        sc = loaded.scenario
        for s in sc.steps:
            if s.publish is not None:
                t = self.topic(s.publish.topic)
                if t.name not in self.pubs:
                    self.pubs[t.name] = self.node.create_publisher(
                        t.ros_msg_type, t.name, t.qos_profile.to_ros())
        watched = {e.published["topic"] for e in _all_expectations(sc)
                   if e.published is not None}
        self.subs: dict[str, Any] = {}
        self.publishers_expected: dict[str, bool] = {}
        for ref in sorted(watched):
            t = self.topic(ref)
            self.subs[t.name] = self.node.create_subscription(
                t.ros_msg_type, t.name, lambda m, n=t.name: self._on_msg(n, m),
                t.qos_profile.to_ros())
            self.publishers_expected[t.name] = _published_by_system(loaded.system, t.name)
        self._thread = threading.Thread(target=self._spin, name="sugar-test-driver",
                                        daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        try:
            while self.ctx.ok():
                self.executor.spin_once(timeout_sec=0.05)
        except Exception:  # noqa: S110 - the context was shut down
            pass

    def topic(self, ref: str) -> Any:
        if ref in self._topics:
            return self._topics[ref]
        return self._make_topic(resolve_topic(self.loaded.system, ref))

    def _on_msg(self, name: str, msg: Any) -> None:
        from sugarcoat.io.msg_dict import msg_to_dict

        with self._lock:
            self.messages.append(Message(name, time.monotonic() - self.t0, msg_to_dict(msg)))

    def wait_matched(self, expected: dict[str, int], timeout: float) -> list[str]:
        """Wait (bounded) until each step publisher has matched the subscriptions the
        system makes on its topic, and each watched topic a publisher (discovery);
        return what is still missing."""
        deadline = time.monotonic() + timeout

        def missing() -> list[str]:
            out = [f"{name}: {pub.get_subscription_count()} of {expected.get(name, 1)} "
                   "subscriptions matched" for name, pub in self.pubs.items()
                   if pub.get_subscription_count() < expected.get(name, 1)]
            out += [f"{name}: no publisher matched" for name, sub in self.subs.items()
                    if self.publishers_expected.get(name) and sub.get_publisher_count() == 0]
            return out

        while missing() and time.monotonic() < deadline:
            time.sleep(0.01)  # rclpy has no event for matching; bounded polling
        return missing()

    def close(self) -> None:
        self.ctx.try_shutdown()
        self._thread.join(timeout=2.0)
        try:
            self.node.destroy_node()
        except Exception:  # noqa: S110 - gone with the context
            pass


def _published_by_system(model: Any, name: str) -> bool:
    """A component output or a publish_message action of the system is on ``name``."""
    if any(t.name == name for c in model.components.values() for t in c.outputs):
        return True
    return any(a.action == "publish_message" and getattr(a.params.get("topic"), "name", None)
               == name for ev in model.events.values() for a in ev.do)


def _expected_subscriptions(model: Any, plan: Any, driver_subs: set[str]) -> dict[str, int]:
    """Subscriptions the running system makes per topic name: component inputs, one per
    EventWatcher (the Monitor's, each hosting component's) reading it, and our own."""
    from sugarcoat.system.conditions import topics_of

    names = {k: t.name for k, t in model.topics.items()}
    out: dict[str, int] = {}
    for cp in plan.components:
        for t in model.components[cp.name].inputs:
            out[t.name] = out.get(t.name, 0) + 1
    watchers: dict[str, set[str]] = {}
    for ep in plan.events:
        for key in topics_of(model.events[ep.name].when):
            watchers.setdefault(ep.owner, set()).add(names.get(key, key))
    for topics in watchers.values():
        for name in topics:
            out[name] = out.get(name, 0) + 1
    for name in driver_subs:
        out[name] = out.get(name, 0) + 1
    return out


def _all_expectations(sc: Any) -> list[Any]:
    return [e for s in sc.steps for e in (s.expect or [])] + list(sc.expect)


def _timeline(loaded: LoadedScenario, end: float) -> list[tuple[float, int, Step]]:
    out: list[tuple[float, int, Step]] = []
    for i, s in enumerate(loaded.scenario.steps):
        if s.publish is not None and s.publish.every is not None:
            last = s.publish.until if s.publish.until is not None else end
            n = int((last - s.at) / s.publish.every + 1e-9)
            out.extend((s.at + k * s.publish.every, i, s) for k in range(n + 1))
        elif s.publish is not None:
            out.append((s.at, i, s))
    out.sort(key=lambda x: (x[0], x[1]))
    return out


def run_live(loaded: LoadedScenario, discovery_timeout: float = 5.0, mode: str | None = None
             ) -> tuple[Observed, list[tuple[Step, Observed]]]:
    """Run ``loaded`` against the real system; same result shape as ``run_offline``.

    Args:
        loaded: the scenario.
        discovery_timeout: seconds to wait for the step publishers to match.
        mode: ``threads`` | ``processes``; default ``live.mode``, else the file's.

    Raises:
        ScenarioError: the scenario has ``status`` steps (not injectable live).
        LaunchError: the system did not come up.
    """
    from sugarcoat.core.trace import TRACE_FILE_ENV, TraceRecorder
    from sugarcoat.system.build import build_launcher

    sc = loaded.scenario
    if any(s.status is not None for s in sc.steps):
        raise ScenarioError(f"{sc.file}: status steps run offline only", path=sc.file,
                             hint="a real component's health cannot be set from outside; "
                                  "run this scenario without --live")
    end = sc.end_time()
    tol = sc.live.tolerance  # the run goes on that long after the end
    tmp = tempfile.TemporaryDirectory(prefix="sugar-test-")
    trace = Path(tmp.name) / "trace.jsonl"
    old_env = os.environ.get(TRACE_FILE_ENV)
    shared = TraceRecorder.shared()
    old_sink = shared.sink
    driver: _Driver | None = None
    launcher = None
    try:
        model = _live_model(loaded)
        built = build_launcher(model, mode=mode or sc.live.mode, trace_file=str(trace))
        launcher = built.launcher
        launcher.start()
        driver = _Driver(loaded, built.topics)
        expected = _expected_subscriptions(model, built.plan, set(driver.subs))
        unmatched = driver.wait_matched(expected, discovery_timeout)
        t0 = time.monotonic()
        wall0 = time.time()
        driver.t0 = t0
        checks_at = sorted(((s.at, i, s) for i, s in enumerate(sc.steps)
                            if s.expect is not None), key=lambda x: (x[0], x[1]))
        pending = _timeline(loaded, end)
        step_obs: list[tuple[Step, float]] = [(s, at) for at, _, s in checks_at]
        for at, _, step in pending:
            _sleep_until(t0 + at)
            p = step.publish
            assert p is not None
            topic = driver.topic(p.topic)
            driver.pubs[topic.name].publish(topic.msg_type.convert(copy.deepcopy(p.msg)))
        _sleep_until(t0 + end + tol)
        firings, calls, logs = _read_trace(trace, wall0)
        with driver._lock:
            messages = list(driver.messages)
        errors = [f"discovery incomplete after {discovery_timeout:g} s: {m}"
                  for m in unmatched]
        final = Observed(firings, calls, messages, logs, errors)
        return final, [(s, final) for s, _ in step_obs]
    finally:
        if launcher is not None:
            try:
                launcher.stop()
            except Exception:  # noqa: S110 - reported by the launcher's own logs
                pass
        if driver is not None:
            driver.close()
        if old_env is None:
            os.environ.pop(TRACE_FILE_ENV, None)
        else:
            os.environ[TRACE_FILE_ENV] = old_env
        if shared.sink is not old_sink:
            sink, shared.sink = shared.sink, old_sink
            if sink is not None:
                sink.close()
        tmp.cleanup()


def _sleep_until(deadline: float) -> None:
    """Real-time pacing of the steps (the scenario's clock is the wall clock here)."""
    while True:
        left = deadline - time.monotonic()
        if left <= 0:
            return
        time.sleep(min(left, 0.05))
