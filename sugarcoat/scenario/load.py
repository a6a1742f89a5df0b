"""Reading scenario files: parse with the system-file reader, check, build the model.

Positions, limits and diagnostics are those of system files
(:mod:`sugarcoat.system.load`, :class:`~sugarcoat.system.diagnostics.Diagnostic`): every
problem is reported as ``FILE:LINE:COL: error: MESSAGE @ PATH`` with a hint. Stages:
parse → schema (the generated JSON Schema) → shape (one kind per step/expectation) →
system (the referenced system file is valid; topics, components, events and actions named
by the scenario exist in it; messages convert to their topic's type).
"""

from __future__ import annotations

import functools
import os
from pathlib import Path
from typing import Any

import jsonschema

from sugarcoat.protocol.actions import TARGETED_ACTIONS, parse_action
from sugarcoat.scenario.model import (
    EXPECT_KINDS,
    Expectation,
    LiveOptions,
    Publish,
    Scenario,
    ScenarioError,
    StatusChange,
    Step,
)
from sugarcoat.system.diagnostics import Diagnostic, did_you_mean
from sugarcoat.system.load import Document, UnreadableFileError, load_document
from sugarcoat.system.model import SystemFile

__all__ = ["LIFECYCLE_ACTIONS", "MAX_MESSAGES", "LoadedScenario", "load_scenario", "resolve_topic"]

MAX_MESSAGES = 1_000_000
"""Messages the steps of one scenario may publish in all (``every`` repeats)."""

LIFECYCLE_ACTIONS = TARGETED_ACTIONS
"""Actions an expectation may name on any component (``driver.restart``)."""


class LoadedScenario:
    """A checked scenario and its system.

    Attributes:
        scenario: the scenario model.
        system: the validated system model.
    """

    def __init__(self, scenario: Scenario, system: SystemFile) -> None:
        self.scenario = scenario
        self.system = system


@functools.lru_cache(maxsize=1)
def _validator() -> jsonschema.Draft202012Validator:
    from sugarcoat.scenario.schema import scenario_schema

    return jsonschema.Draft202012Validator(scenario_schema())


def resolve_topic(system: SystemFile, ref: str) -> Any | None:
    """The system's TopicSpec for a topic key or ROS name (also without leading ``/``)."""
    if ref in system.topics:
        return system.topics[ref]
    for t in system.all_topics():
        if t.name == ref or t.name == "/" + ref.lstrip("/"):
            return t
    return None


def _topic_names(system: SystemFile) -> list[str]:
    return sorted(set(system.topics) | {t.name for t in system.all_topics()})


class _Checker:
    def __init__(self, doc: Document) -> None:
        from sugarcoat.system.validate import Reporter

        self.doc = doc
        self.rep = Reporter(doc)

    def error(self, path: tuple[Any, ...], message: str, hint: str | None = None,
              key: bool = False) -> None:
        self.rep.error(path, message, hint, stage="scenario", key=key)

    # ------------------------------------------------------------------ schema
    def schema(self) -> None:
        from sugarcoat.system.validate import _schema_error

        for err in _validator().iter_errors(self.doc.data):
            _schema_error(self.rep, err)

    # ------------------------------------------------------------------- model
    def build(self) -> Scenario:
        data = self.doc.data
        sc = Scenario(system=data.get("system"), args=dict(data.get("args") or {}),
                      results=dict(data.get("results") or {}),
                      name=data.get("name"),
                      description=data.get("description"), duration=data.get("duration"),
                      file=self.doc.file)
        live = data.get("live") or {}
        sc.live = LiveOptions(config=dict(live.get("config") or {}), mode=live.get("mode"),
                              tolerance=float(live.get("tolerance", 0.25)))
        for i, raw in enumerate(data.get("steps") or []):
            sc.steps.append(self.step(raw, ("steps", i)))
        for i, raw in enumerate(data.get("expect") or []):
            sc.expect.append(self.expectation(raw, ("expect", i)))
        end = sc.end_time()
        total = 0
        for s in sc.steps:
            if s.publish is not None and s.publish.every is not None:
                last = s.publish.until if s.publish.until is not None else end
                total += int(max(0.0, last - s.at) / s.publish.every) + 1
                if total > MAX_MESSAGES:
                    self.error((*s.path, "publish", "every"),
                               f"more than {MAX_MESSAGES} messages in this scenario",
                               "publish less often, or for a shorter time")
                    break
        for s in sc.steps:
            if s.at > end:
                self.error((*s.path, "at"), f"step at {s.at:g} s is after the end of the "
                           f"scenario ({end:g} s)", "raise duration or move the step")
            if s.publish is not None and s.publish.until is not None \
                    and s.publish.until < s.at:
                self.error((*s.path, "publish", "until"), "until is before the step's time")
        return sc

    def step(self, raw: dict[str, Any], path: tuple[Any, ...]) -> Step:
        kinds = [k for k in ("publish", "status", "expect") if k in raw]
        if len(kinds) != 1:
            self.error(path, "a step has exactly one of publish, status, expect"
                       + (f" (got {', '.join(kinds)})" if kinds else ""),
                       "split it into one step per action, at the same time")
        step = Step(at=float(raw["at"]), path=path)
        if "publish" in raw:
            p = raw["publish"]
            step.publish = Publish(topic=p["topic"], msg=p.get("msg", {}),
                                   every=p.get("every"), until=p.get("until"))
        if "status" in raw:
            step.status = StatusChange(component=raw["status"]["component"],
                                       level=raw["status"]["level"])
        if "expect" in raw:
            items = raw["expect"] if isinstance(raw["expect"], list) else [raw["expect"]]
            sub = (*path, "expect")
            step.expect = [self.expectation(e, (*sub, j) if isinstance(raw["expect"], list)
                                            else sub) for j, e in enumerate(items)]
        return step

    def expectation(self, raw: dict[str, Any], path: tuple[Any, ...]) -> Expectation:
        kinds = [k for k in EXPECT_KINDS if k in raw]
        if len(kinds) != 1:
            self.error(path, "an expectation has exactly one of "
                       + ", ".join(EXPECT_KINDS) + (f" (got {', '.join(kinds)})" if kinds
                                                   else ""))
        exp = Expectation(**{k: v for k, v in raw.items()}, path=path)
        if exp.values is not None and exp.kind != "event":
            self.error((*path, "values"), "values belongs to an event expectation")
        if exp.args is not None and exp.kind != "action":
            self.error((*path, "args"), "args belongs to an action expectation")
        return exp

    # ------------------------------------------------------------- references
    def references(self, sc: Scenario, system: SystemFile) -> None:
        from sugarcoat.system.registry import default_registry

        topics = _topic_names(system)
        for s in sc.steps:
            if s.publish is not None:
                self.publish(system, s.publish, (*s.path, "publish"), topics)
            if s.status is not None and s.status.component not in system.components:
                self.error((*s.path, "status", "component"),
                           f"unknown component {s.status.component!r}",
                           did_you_mean(s.status.component, system.components))
            for e in s.expect or []:
                self.expect_ref(system, e, topics, default_registry)
        for e in sc.expect:
            self.expect_ref(system, e, topics, default_registry)
        for name, over in sc.live.config.items():
            self.live_config(system, name, over, default_registry)
        for name, value in sc.results.items():
            self.action_ref(system, name, ("results", name), default_registry)
            if isinstance(value, list) and not value:
                self.error(("results", name), "an empty list of results",
                           "give a value, or a list of at least one")

    def live_config(self, system: SystemFile, name: str, over: dict[str, Any],
                    registry: Any) -> None:
        path = ("live", "config", name)
        comp = system.components.get(name)
        if comp is None:
            self.error(path, f"unknown component {name!r}",
                       did_you_mean(name, system.components), key=True)
            return
        from sugarcoat.config import structure
        from sugarcoat.errors import ConfigError

        try:
            cls = registry().component(comp.type).config_class
            structure(cls, {**comp.config, **over}, path=f"live.config.{name}")
        except ConfigError as err:
            for issue in getattr(err, "issues", None) or []:
                key = str(issue.path).rsplit(".", 1)[-1]
                self.error((*path, key) if key in over else path,
                           f"invalid config for {name}: {issue.message}",
                           getattr(issue, "hint", None))
            if not getattr(err, "issues", None):
                self.error(path, f"invalid config: {err.message}")
        except Exception:  # noqa: BLE001, S110 - the system check reported the type
            pass

    def publish(self, system: SystemFile, p: Publish, path: tuple[Any, ...],
                topics: list[str]) -> None:
        spec = resolve_topic(system, p.topic)
        if spec is None:
            self.error((*path, "topic"), f"unknown topic {p.topic!r}",
                       did_you_mean(p.topic, topics) or "use a topic key of the system "
                       "file or a ROS topic name it uses")
            return
        try:
            from sugarcoat.io.supported_types import get_type

            get_type(spec.type).convert(p.msg)
        except Exception as err:  # a MessageConversionError or a type problem
            self.error((*path, "msg"), f"not a {spec.type} message: "
                       f"{getattr(err, 'message', None) or err}",
                       "give a map of the message's fields, e.g. {data: 1.0}")

    def expect_ref(self, system: SystemFile, e: Expectation, topics: list[str],
                   registry: Any) -> None:
        kind = e.kind
        if kind == "event" and e.event not in system.events:
            self.error((*e.path, "event"), f"unknown event {e.event!r}",
                       did_you_mean(str(e.event), system.events)
                       or "events: " + ", ".join(system.events))
        elif kind == "published":
            ref = e.published["topic"]  # type: ignore[index]
            if resolve_topic(system, ref) is None:
                self.error((*e.path, "published", "topic"), f"unknown topic {ref!r}",
                           did_you_mean(ref, topics))
        elif kind == "action":
            self.action_ref(system, str(e.action), (*e.path, "action"), registry)

    def action_ref(self, system: SystemFile, name: str, path: tuple[Any, ...],
                   registry: Any) -> None:
        if name.startswith("/"):
            return  # a service or action server name
        ref = parse_action(name, None)
        if ref is None or not ref.qualified:
            self.error(path, f"{name!r} is not component.method or a /service name",
                       "e.g. driver.halt")
            return
        comp, method = str(ref.component), str(ref.method)
        if comp not in system.components:
            self.error(path, f"unknown component {comp!r}",
                       did_you_mean(comp, system.components))
            return
        if method in LIFECYCLE_ACTIONS:
            return
        try:
            known = sorted(registry().component(system.components[comp].type).actions)
        except Exception:  # noqa: BLE001 - the system check reported the type already
            return
        if method not in known:
            self.error(path, f"component {comp!r} has no action {method!r}",
                       did_you_mean(method, known) or "actions: " + ", ".join(known))


def _arg_text(value: Any) -> str:
    """An argument as the command line gives it (``true``, ``30``, ``30.5``, text)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    return str(value)


def _fail(file: str, diags: list[Diagnostic], what: str = "invalid scenario") -> ScenarioError:
    return ScenarioError(f"{what}: {file}", diagnostics=diags, path=file)


def load_scenario(path: str | os.PathLike[str], system: str | os.PathLike[str] | None = None
                  ) -> LoadedScenario:
    """Read, check and build a scenario and its system.

    Args:
        path: the scenario file (YAML or TOML).
        system: the system file; overrides the scenario's ``system`` (which is relative
            to the scenario file).

    Raises:
        UnreadableFileError: the scenario or system file cannot be read.
        ScenarioError: with ``diagnostics``: the scenario or its system is invalid.
    """
    from sugarcoat.system.validate import validate_file

    doc, diags = load_document(path)
    if doc is None or diags:
        raise _fail(str(path), diags)
    if not isinstance(doc.data, dict):
        ch = _Checker(doc)
        ch.error((), "a scenario file is a map (system, steps, expect...)")
        raise _fail(str(path), ch.rep.diags)
    ch = _Checker(doc)
    ch.schema()
    if ch.rep.diags:
        raise _fail(str(path), ch.rep.diags)
    sc = ch.build()
    if system is not None:
        sys_path = str(system)
    elif sc.system:
        sys_path = str(Path(path).resolve().parent / sc.system)
    else:
        ch.error((), "no system file: give 'system:' or --system",
                 "system: path/to/system.yaml (relative to the scenario)")
        raise _fail(str(path), ch.rep.diags)
    sc.system_path = sys_path
    try:
        result = validate_file(sys_path, args={k: _arg_text(v) for k, v in sc.args.items()})
    except UnreadableFileError as err:
        ch.error(("system",), err.message, "the path is relative to the scenario file")
        raise _fail(str(path), ch.rep.diags) from None
    if result.errors:
        raise _fail(str(path), list(result.errors), "invalid system file")
    model = result.model
    assert model is not None
    ch.references(sc, model)
    if ch.rep.diags:
        raise _fail(str(path), ch.rep.diags)
    return LoadedScenario(sc, model)
