"""The semantic stages of validation: references, configs, types, agreement, cycles.

They run on the raw document data after the JSON Schema stage and tolerate any shape the
schema already reported (a value of the wrong type is skipped, never a crash), so one run
reports every problem it can find.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import attrs

from sugarcoat.errors import ComponentError, ConditionError, ConfigError, SugarcoatError
from sugarcoat.system.checks_actions import ActionChecks, issue_message, issue_path
from sugarcoat.system.checks_hosts import check_hosts
from sugarcoat.system.conditions import (
    Compare,
    ConditionNode,
    ConditionSyntaxError,
    FieldTruth,
    SetTest,
    TopicFresh,
    leaves,
    parse_when,
)
from sugarcoat.system.diagnostics import PathT, did_you_mean
from sugarcoat.system.load import Document, Loc
from sugarcoat.system.model import FALLBACK_KEYS
from sugarcoat.system.registry import ComponentInfo, Registry
from sugarcoat.system.typecheck import (
    check_literal,
    field_info,
    resolve_type,
)

__all__ = ["Checker", "RESERVED_TOPICS", "STATUS_TYPE"]

#: topics every ROS node has, with their types
RESERVED_TOPICS = {
    "/rosout": "rcl_interfaces/msg/Log",
    "/parameter_events": "rcl_interfaces/msg/ParameterEvent",
}
#: the type of ``<component>/status``, the heartbeat of every component
STATUS_TYPE = "sugarcoat_interfaces/msg/ComponentStatus"


def _m_list(value: Any) -> list[Any]:
    return value if isinstance(value, list) else []


def _m(value: Any) -> dict[str, Any]:
    return value if isinstance(value, dict) else {}


def _items(value: Any, path: PathT) -> list[tuple[Any, PathT]]:
    if isinstance(value, list):
        return [(v, path + (i,)) for i, v in enumerate(value)]
    return [] if value is None else [(value, path)]


@attrs.define
class _Site:
    path: PathT
    ros_type: str | None


class Checker(ActionChecks):
    """Runs the semantic stages over a document, reporting through ``rep``.

    After :meth:`run`, ``infos`` (component name → ComponentInfo), ``conditions`` (event
    name → AST) and ``topic_types`` (topic key → ``(ros_name, msg_class)``) hold what was
    resolved; the model builder reuses them.
    """

    def __init__(self, doc: Document, rep: Any, registry: Registry, base_dir: Path) -> None:
        self.doc = doc
        self.rep = rep
        self.registry = registry
        self.base = base_dir
        data = _m(doc.data)
        self.topics = {k: v for k, v in _m(data.get("topics")).items()}
        self.components = _m(data.get("components"))
        self.events = _m(data.get("events"))
        self.infos: dict[str, ComponentInfo] = {}
        self.conditions: dict[str, ConditionNode] = {}
        self.topic_types: dict[str, tuple[str, type] | None] = {}
        self.sites: dict[str, list[_Site]] = {}
        self.pubs: dict[str, list[PathT]] = {}
        self.subs: dict[str, list[PathT]] = {}
        self.action_pubs: set[str] = set()
        self.reads: set[str] = set()
        self.watched: dict[str, list[tuple[PathT, Loc]]] = {}

    # ------------------------------------------------------------------ helpers
    def error(self, path: PathT, msg: str, hint: str | None = None, stage: str = "references",
              **kw: Any) -> None:
        """Report an error at ``path`` (stage ``references`` unless given)."""
        self.rep.error(path, msg, hint, stage=stage, **kw)

    @staticmethod
    def suggest(name: str, pool: Any, what: str) -> str:
        """A did-you-mean hint, else the names in scope (at most 8)."""
        names = sorted(map(str, pool))
        hint = did_you_mean(name, names)
        if hint:
            return hint
        more = ", ..." if len(names) > 8 else ""
        return f"{what}: {', '.join(names[:8])}{more}" if names else f"no {what} declared"

    def resolve(self, type_name: Any, path: PathT) -> tuple[str, type] | None:
        """Resolve a message type name, reporting an unknown one at ``path``."""
        if not isinstance(type_name, str) or not type_name:
            return None
        try:
            return resolve_type(type_name)
        except SugarcoatError as exc:
            self.error(path, exc.message, exc.hint, stage="types")
            return None

    def topic_ref(self, value: Any, path: PathT) -> tuple[str, tuple[str, type] | None] | None:
        """Resolve a topic key or an inline topic: ``(ros_name, (ros_type, msg_class))``."""
        if isinstance(value, str):
            topic = self.topics.get(value)
            if not isinstance(topic, dict):
                hint = did_you_mean(value, self.topics) or (
                    "declare it under topics, or write it inline as {name, type}")
                self.error(path, f"unknown topic '{value}'", hint)
                return None
            name = topic.get("name")
            return (name, self.topic_types.get(value)) if isinstance(name, str) else None
        if isinstance(value, dict) and isinstance(value.get("name"), str):
            resolved = self.resolve(value.get("type"), path + ("type",))
            self.sites.setdefault(value["name"], []).append(
                _Site(path + ("type",), resolved[0] if resolved else None))
            return value["name"], resolved
        return None

    # ------------------------------------------------------------------ stages
    def run(self) -> None:
        """Every semantic stage, in order."""
        for key, topic in self.topics.items():
            topic = _m(topic)
            resolved = self.resolve(topic.get("type"), ("topics", key, "type"))
            self.topic_types[key] = resolved
            if isinstance(topic.get("name"), str):
                self.sites.setdefault(topic["name"], []).append(
                    _Site(("topics", key, "type"), resolved[0] if resolved else None))
        for name, comp in self.components.items():
            if isinstance(comp, dict) and isinstance(comp.get("type"), str):
                try:
                    self.infos[name] = self.registry.component(comp["type"])
                except ComponentError as exc:
                    self.error(("components", name, "type"), exc.message, exc.hint)
        for name, comp in self.components.items():
            if isinstance(comp, dict):
                self.check_component(name, comp, ("components", name))
        for name, event in self.events.items():
            if isinstance(event, dict):
                self.check_event(name, event, ("events", name))
        check_hosts(self)
        self.check_agreement()
        self.check_reserved()
        self.check_nodes()
        self.check_cycles()
        self.check_usage()

    def check_component(self, name: str, comp: dict[str, Any], path: PathT) -> None:
        """References of one component: topics, depends_on, config, fallbacks."""
        typed: dict[str, list[tuple[PathT, str | None]]] = {"inputs": [], "outputs": []}
        for direction, table in (("inputs", self.subs), ("outputs", self.pubs)):
            for value, sub in _items(comp.get(direction), path + (direction,)):
                found = self.topic_ref(value, sub)
                if found:
                    table.setdefault(found[0], []).append(sub)
                typed[direction].append((sub, found[1][0] if found and found[1] else None))
        deps = comp.get("depends_on")
        for dep, sub in _items(deps if isinstance(deps, list) else None, path + ("depends_on",)):
            if not isinstance(dep, str):
                continue
            if dep == name:
                self.error(sub, f"component '{name}' depends on itself", stage="graph")
            elif dep not in self.components:
                self.error(sub, f"unknown component '{dep}'",
                           self.suggest(dep, self.components, "components"))
        info = self.infos.get(name)
        if info is not None:
            self.check_config(name, comp, info, path)
            from sugarcoat.system.port_checks import check_component_ports

            check_component_ports(self, info.cls, typed, path)
        # live values in fallbacks read the latest message of the component's own inputs
        inputs = {t for t in _m_list(comp.get("inputs")) if isinstance(t, str)}
        for key in FALLBACK_KEYS:
            fb = _m(_m(comp.get("fallbacks")).get(key))
            for act, sub in _items(fb.get("do"), path + ("fallbacks", key, "do")):
                self.check_action(act, sub, owner=name, event_topics=inputs)

    def check_config(self, name: str, comp: dict[str, Any], info: ComponentInfo,
                     path: PathT) -> None:
        """Merge ``config_file`` and ``config`` and check them against the config class."""
        from sugarcoat.config import deep_merge, load_config_file

        cfg = _m(comp.get("config"))
        merged: dict[str, Any] = dict(cfg)
        file_path = path + ("config_file",)
        if isinstance(comp.get("config_file"), str) and comp["config_file"]:
            target = self.base / comp["config_file"]
            if not target.exists():
                self.error(file_path, f"config file '{comp['config_file']}' not found",
                           f"looked for {target}", stage="config")
                return
            try:
                merged = deep_merge(_m(load_config_file(target, section=name)), cfg)
            except SugarcoatError as exc:
                self.error(file_path, f"cannot read config file: {exc.message}", exc.hint,
                           stage="config")
                return
            except Exception as exc:  # noqa: BLE001 - a bad file is an error, not a crash
                self.error(file_path, f"cannot read config file: {exc}", stage="config")
                return
        self.structure(info, merged, path, cfg, file_path)

    def structure(self, info: ComponentInfo, data: dict[str, Any], path: PathT,
                  written: Mapping[str, Any], fallback: PathT | None = None) -> None:
        """Structure ``data`` with the config class, mapping each issue to its value."""
        from sugarcoat.config import structure

        try:
            structure(info.config_class, data, path="config")
        except ConfigError as exc:
            for issue in exc.issues or [exc]:
                sub = issue_path(issue.path)
                where = path + ("config",) + sub
                loc = None
                if sub and sub[0] not in written:
                    loc = self.doc.loc(fallback) if fallback else self.doc.loc(path)
                msg = issue_message(issue)
                hint = issue.hint
                if msg.startswith("unknown key") and len(sub) == 1:
                    hint = _base_config_hint(info, hint)
                self.rep.error(where, msg, hint, stage="config", loc=loc,
                               key=msg.startswith("unknown key"))
        except Exception as exc:  # noqa: BLE001
            self.error(path + ("config",), f"invalid config: {exc}", stage="config")

    # ------------------------------------------------------------------ events
    def cond_loc(self, when_path: PathT, offset: int, where: PathT) -> Loc:
        """Position of a condition part: the ``when`` value plus the offset inside it."""
        if where:
            return self.doc.loc(when_path + where)
        return self.doc.string_loc(when_path, offset)

    def check_event(self, name: str, event: dict[str, Any], path: PathT) -> None:
        """Parse and check an event's condition, then its actions."""
        when = event.get("when")
        wpath = path + ("when",)
        node = None
        if isinstance(when, (str, dict)) and when and not self.rep.has_errors_under(wpath):
            try:
                node = parse_when(when)
            except ConditionSyntaxError as exc:
                loc = self.cond_loc(wpath, exc.offset, exc.where)
                self.rep.error(wpath + exc.where, f"bad condition: {exc.message}", exc.hint,
                               stage="references", loc=loc)
        watched: set[str] = set()
        if node is not None:
            self.conditions[name] = node
            for leaf in leaves(node):
                watched.add(leaf.topic)
                self.check_leaf(leaf, wpath)
        else:
            # the condition is reported already: which topics it watches is unknown, so
            # live values are not reported as reading an unwatched topic (no cascade)
            watched = set(self.topics)
        for act, sub in _items(event.get("do"), path + ("do",)):
            self.check_action(act, sub, owner=None, event_topics=watched)

    def check_leaf(self, leaf: Any, wpath: PathT) -> None:
        """One test of a condition: topic key, field path, literal type."""
        loc = self.cond_loc(wpath, leaf.offset, leaf.where)
        spath = wpath + leaf.where
        if leaf.topic not in self.topics:
            self.rep.error(spath, f"unknown topic '{leaf.topic}' in condition",
                           self.suggest(leaf.topic, self.topics, "topics"), stage="references",
                           loc=loc)
            return
        name = _m(self.topics[leaf.topic]).get("name")
        if isinstance(name, str):
            self.reads.add(name)
            self.watched.setdefault(name, []).append((spath, loc))
        resolved = self.topic_types.get(leaf.topic)
        if resolved is None or isinstance(leaf, TopicFresh):
            return
        text = leaf.topic + "".join(f"[{p}]" if isinstance(p, int) else f".{p}"
                                    for p in leaf.path)
        try:
            info = field_info(resolved[1], leaf.path)
        except ConditionError as exc:
            self.rep.error(spath, exc.message, exc.hint, stage="types", loc=loc)
            return
        if isinstance(leaf, FieldTruth):
            if info.kind != "bool":
                self.rep.error(spath, f"'{text}' is {info.ros_type}, not a boolean",
                               f"compare it, e.g. {text} > 0" if info.kind in ("int", "float")
                               else "compare it with == or test it with contains", stage="types",
                               loc=loc)
            return
        assert isinstance(leaf, (Compare, SetTest))
        problem = check_literal(info, leaf.op, leaf.value, text)
        if problem:
            vloc = self.cond_loc(wpath, leaf.value_offset, leaf.value_where)
            self.rep.error(wpath + leaf.value_where, problem, stage="types", loc=vloc)

    # ------------------------------------------------------------------ whole system
    def check_agreement(self) -> None:
        """Every use of one ROS topic name has one message type."""
        for name, sites in self.sites.items():
            typed = [s for s in sites if s.ros_type]
            if len({s.ros_type for s in typed}) < 2:
                continue
            first = typed[0]
            line = self.doc.loc(first.path).line
            for site in typed[1:]:
                if site.ros_type != first.ros_type:
                    self.error(site.path, f"topic '{name}' is {site.ros_type} here but "
                               f"{first.ros_type} at line {line}",
                               "a topic has one type: make them agree", stage="types")

    def check_reserved(self) -> None:
        """Topics ROS or Sugarcoat already use (``/rosout``, ``/parameter_events``,
        ``<component>/status``) may not be given another type."""
        ns = _m(_m(self.doc.data).get("launch")).get("namespace")
        ns = "/" + ns.strip("/") if isinstance(ns, str) and ns.strip("/") else ""
        reserved = dict(RESERVED_TOPICS)
        for key, comp in self.components.items():
            node = _m(comp).get("node")
            reserved[f"{ns}/{node if isinstance(node, str) else key}/status"] = STATUS_TYPE
        for name, sites in self.sites.items():
            full = name if name.startswith("/") else f"{ns}/{name}"
            want = reserved.get(full)
            if want is None:
                continue
            for site in sites:
                if site.ros_type and site.ros_type != want:
                    self.error(site.path, f"topic '{name}' is {full}, which ROS or "
                               f"Sugarcoat already uses with type {want}",
                               "choose another topic name", stage="types")

    def check_nodes(self) -> None:
        """Two components may not have the same ROS node (``node``, default: the key)."""
        seen: dict[str, str] = {}
        for key, comp in self.components.items():
            node = _m(comp).get("node")
            node = node if isinstance(node, str) else key
            first = seen.setdefault(node, key)
            if first == key:
                continue
            # reported where a `node` is written (an include's is made, not written)
            locs = getattr(self.doc, "locs", {}) or {}
            at = first if ("components", first, "node") in locs and \
                ("components", key, "node") not in locs else key
            where = ("components", at, "node") if ("components", at, "node") in locs \
                else ("components", at)
            self.error(where, f"components '{first}' and '{key}' are both the ROS node "
                       f"'{node}'", "give one another `node` (or include it under "
                       "another namespace)", key=len(where) == 2)

    def check_cycles(self) -> None:
        """Report each ``depends_on`` cycle once (iterative DFS)."""
        graph: dict[str, list[tuple[str, PathT]]] = {}
        for name, comp in self.components.items():
            deps = _m(comp).get("depends_on")
            graph[name] = [(d, sub) for d, sub in _items(
                deps if isinstance(deps, list) else None, ("components", name, "depends_on"))
                if isinstance(d, str) and d in self.components and d != name]
        color = dict.fromkeys(graph, 0)
        reported: set[frozenset[str]] = set()
        for root in graph:
            if color[root]:
                continue
            stack: list[tuple[str, int]] = [(root, 0)]
            trail: list[str] = [root]
            color[root] = 1
            while stack:
                node, i = stack[-1]
                if i >= len(graph[node]):
                    stack.pop()
                    trail.pop()
                    color[node] = 2
                    continue
                stack[-1] = (node, i + 1)
                dep, sub = graph[node][i]
                if color[dep] == 1:
                    cycle = trail[trail.index(dep):] + [dep]
                    key = frozenset(cycle)
                    if key not in reported:
                        reported.add(key)
                        self.error(sub, "depends_on cycle: " + " -> ".join(cycle),
                                   "remove one of these dependencies", stage="graph")
                elif color[dep] == 0:
                    color[dep] = 1
                    stack.append((dep, 0))
                    trail.append(dep)

    def check_usage(self) -> None:
        """Warn about inputs nothing publishes and outputs nothing reads."""
        for name, paths in self.subs.items():
            if name not in self.pubs and name not in self.action_pubs:
                for path in paths:
                    self.rep.warn(path, f"nothing in this system publishes '{name}'",
                                  "fine if an outside node publishes it", stage="graph")
        for name, uses in self.watched.items():
            if name not in self.pubs and name not in self.action_pubs:
                for path, loc in uses:
                    self.rep.warn(path, f"nothing in this system publishes '{name}', which "
                                  f"this condition watches", "fine if an outside node "
                                  "publishes it", stage="graph", loc=loc)
        for name, paths in self.pubs.items():
            if name not in self.subs and name not in self.reads:
                for path in paths:
                    self.rep.warn(path, f"nothing in this system reads '{name}'",
                                  "fine if an outside node reads it", stage="graph")


def _base_config_hint(info: ComponentInfo, hint: str | None) -> str | None:
    """For a class whose config class is the base one: say so, and how to declare its own."""
    from sugarcoat.config import BaseComponentConfig

    if info.config_class is not BaseComponentConfig:
        return hint
    cls = getattr(info.cls, "__name__", "the class")
    own = (f"{info.type_name}'s config class is BaseComponentConfig, the base one: "
           f"{cls}.__init__ does not annotate its config parameter. Declare a config class "
           "('@define(kw_only=True) class MyConfig(BaseComponentConfig)') and annotate it: "
           "'def __init__(self, component_name, config: MyConfig | None = None, **kwargs)' "
           "(see docs/components.md)")
    return f"{hint}; {own}" if hint else own
