"""Offline runs: the system's own events and action routing on a virtual clock.

:func:`run_offline` builds the system exactly as ``sugar run`` does
(:func:`sugarcoat.system.build.build_launcher`: the same Event and Action objects, the same
owner split between the Monitor and the components hosting events) but starts nothing:
each owner gets a real :class:`~sugarcoat.core.event_watcher.EventWatcher` driven by a
:class:`~sugarcoat.scenario.virtual.VirtualClock`, system actions run unchanged on a
:class:`~sugarcoat.scenario.doubles.RecordingContext`, hosted component methods and
fallback actions on a :class:`~sugarcoat.scenario.doubles.ComponentDouble`, and a
``status`` step drives the component's real
:class:`~sugarcoat.core.fallback_runner.FallbackRunner` ticking at its ``fallback_rate``.
"""

from __future__ import annotations

import copy
from collections.abc import Callable
from typing import Any

from sugarcoat.scenario.doubles import (
    ComponentDouble,
    NodeDouble,
    Recording,
    RecordingContext,
)
from sugarcoat.scenario.load import LoadedScenario, resolve_topic
from sugarcoat.scenario.model import LEVELS, Step
from sugarcoat.scenario.observed import ActionCall, Firing, LogText, Message, Observed
from sugarcoat.scenario.virtual import CHECK, VirtualClock

__all__ = ["OfflineRun", "run_offline"]


class _Fallbacks:
    """A component's fallbacks as its BaseComponent runs them (the real FallbackRunner)."""

    def __init__(self, double: ComponentDouble, data: dict[str, Any], rate: float,
                 ctx: RecordingContext, clock: VirtualClock) -> None:
        from sugarcoat.actions import build_action
        from sugarcoat.core.fallback_runner import FallbackRunner
        from sugarcoat.core.fallbacks import ComponentFallbacks, SpecRef
        from sugarcoat.core.status import Status

        fbs = ComponentFallbacks.from_dict(data, owner=double.get_name())
        for _level, fb in fbs.items():
            for item in fb.actions:
                if isinstance(item, SpecRef):  # a system action, on the recording context
                    params = {k: v for k, v in item.spec.items() if k != "action"}
                    item._action = build_action(item.spec["action"], params).bind(ctx)
                else:
                    item.bind(double)
        self.status = Status()
        self.runner = FallbackRunner(fbs, self.status, double.get_logger(), rate=rate)
        self.period = 1.0 / rate
        self.clock = clock
        self._ticking = False

    def set_level(self, level: int) -> None:
        setters: dict[int, Callable[[], None]] = {
            0: self.status.set_healthy, 1: self.status.set_fail_algorithm,
            2: self.status.set_fail_component, 3: self.status.set_fail_system,
            4: self.status.set_failure}
        setters[level]()
        if level and not self._ticking:  # the runner's timer is re-armed by the failure
            self._ticking = True
            self._start, self._n = self.clock.now(), 1
            self.clock.at(self._start + self.period, self._tick)

    def _tick(self) -> None:
        res = self.runner.tick()
        if res.outcome in ("healthy", "no_fallback", "exhausted"):
            self._ticking = False  # the timer is cancelled
            return
        self._n += 1
        self.clock.at(self._start + self._n * self.period, self._tick)


class OfflineRun:
    """One offline run of a loaded scenario (build with it, then :meth:`run`)."""

    def __init__(self, loaded: LoadedScenario) -> None:
        from sugarcoat.core.event_watcher import EventWatcher
        from sugarcoat.core.trace import TraceRecorder
        from sugarcoat.launch.description import resolve_class
        from sugarcoat.system.build import _make_topic, build_launcher

        self.loaded = loaded
        self.clock = VirtualClock()
        self.rec = Recording(self.clock)
        self.rec.deliver = self._deliver
        self.rec.results = dict(loaded.scenario.results)
        self.trace = TraceRecorder(maxlen=1_000_000)
        built = build_launcher(loaded.system)
        self.topics = built.topics
        self._make_topic = _make_topic
        self.watchers: list[Any] = []
        mon = NodeDouble("monitor", self.rec)
        mon_ctx = RecordingContext(mon, self.rec, self.clock, launcher=True)
        watcher = EventWatcher(mon, trace=self.trace, context=mon_ctx, clock=self.clock)
        watcher.add_many(built.launcher.events_actions)
        self.watchers.append(watcher)
        self.fallbacks: dict[str, _Fallbacks] = {}
        for desc in built.components:
            double = ComponentDouble(desc.name, resolve_class(desc.component_type), self.rec)
            ctx = RecordingContext(double, self.rec, self.clock, launcher=False)
            if desc.events:
                desc._attach_events(double)  # the launcher's own code path
                w = EventWatcher(double, trace=self.trace, context=ctx, clock=self.clock)
                for event, actions in double.hosted:
                    w.add(event, actions)
                self.watchers.append(w)
            if desc.fallbacks:
                rate = float(desc.config.get("fallback_rate", 10.0))
                self.fallbacks[desc.name] = _Fallbacks(double, desc.fallbacks, rate, ctx,
                                                       self.clock)
        self.checks: list[tuple[Step, Observed]] = []

    def _deliver(self, topic_name: str, msg: Any) -> None:
        now = self.clock.now()
        for w in self.watchers:
            w.inject(topic_name, msg, now)

    def _topic(self, ref: str) -> Any:
        if ref in self.topics:
            return self.topics[ref]
        return self._make_topic(resolve_topic(self.loaded.system, ref))

    def _schedule(self, step: Step, end: float) -> None:
        clock = self.clock
        if step.publish is not None:
            p = step.publish
            topic = self._topic(p.topic)
            msg = topic.msg_type.convert(copy.deepcopy(p.msg))
            last = step.at
            if p.every is not None:
                last = p.until if p.until is not None else end
            every = p.every or 0.0

            def deliver(k: int = 0) -> None:  # repeats are scheduled one at a time
                self._deliver(topic.name, copy.deepcopy(msg))
                nxt = step.at + (k + 1) * every
                if every and nxt <= last + 1e-9:
                    clock.at(nxt, lambda: deliver(k + 1))

            clock.at(step.at, deliver)
        elif step.status is not None:
            s = step.status
            fb = self.fallbacks.get(s.component)
            if fb is not None:
                clock.at(step.at, lambda: fb.set_level(LEVELS[s.level]))
        elif step.expect is not None:
            clock.at(step.at, lambda: self.checks.append((step, self.observed())), CHECK)

    def observed(self) -> Observed:
        """What the run saw so far."""
        return Observed(
            firings=[Firing(r.event, r.time, dict(r.values), r.owner)
                     for r in self.trace.records()],
            calls=[ActionCall(c.name, c.time, c.args) for c in self.rec.calls],
            messages=[Message(m.topic, m.time, m.msg) for m in self.rec.published],
            logs=[LogText(g.text, g.time, g.level) for g in self.rec.logs],
            errors=list(self.clock.errors))

    def run(self) -> Observed:
        """Run to the end; return what was observed (step checks in :attr:`checks`)."""
        sc = self.loaded.scenario
        end = sc.end_time()
        for w in self.watchers:
            w.start(subscribe=False)
        try:
            for step in sc.steps:
                self._schedule(step, end)
            self.clock.run(end)
        finally:
            for w in self.watchers:
                w.stop(wait=False)
        return self.observed()


def run_offline(loaded: LoadedScenario) -> tuple[Observed, list[tuple[Step, Observed]]]:
    """Run ``loaded`` offline: ``(observed at the end, [(expect step, observed then)])``."""
    run = OfflineRun(loaded)
    final = run.run()
    return final, run.checks
