"""Validation of actions: component methods and their arguments, system actions and
their parameters, live values (``${topic.field}``).

A mixin of :class:`sugarcoat.system.checks.Checker`; it uses the checker's state
(``components``, ``infos``, ``topics``, ``topic_types``, ``doc``, ``rep``...).
"""

from __future__ import annotations

import re
from typing import Any

from sugarcoat.core.formatting import FORMAT_SPEC, split_format_spec
from sugarcoat.errors import (
    ComponentError,
    ConditionError,
    ConfigError,
    SugarcoatError,
    short_repr,
)
from sugarcoat.protocol.actions import BUILTIN_ACTIONS, TARGETED_ACTIONS, parse_action
from sugarcoat.system.conditions import (
    ConditionSyntaxError,
    FieldTruth,
    TopicFresh,
    parse_condition,
)
from sugarcoat.system.diagnostics import PathT, did_you_mean
from sugarcoat.system.registry import ComponentInfo
from sugarcoat.system.typecheck import LIVE_VALUE, check_msg_fields, field_info, fits, live_refs

__all__ = ["ActionChecks", "issue_message", "issue_path"]

_IFACE = re.compile(r"^([A-Za-z][A-Za-z0-9_]*)/(srv|action)/([A-Za-z][A-Za-z0-9_]*)$")
_ISSUE_PART = re.compile(r"\.?([^.\[\]]+)|\[(\d+)\]")


def _m(value: Any) -> dict[str, Any]:
    return value if isinstance(value, dict) else {}


def issue_path(text: str | None) -> PathT:
    """The key path of a ConfigIssue path (``config.limits.max`` → ``("limits", "max")``)."""
    parts = [m.group(1) if m.group(1) is not None else int(m.group(2))
             for m in _ISSUE_PART.finditer(text or "")]
    return tuple(parts[1:]) if parts and parts[0] == "config" else tuple(parts)


def issue_message(issue: Any) -> str:
    """A ConfigIssue as one line: its message, with expected/got when they add something."""
    msg = str(issue.message)
    if msg.startswith("unknown key") or (issue.expected is None and issue.got is None):
        return msg
    got = short_repr(issue.got)
    if issue.got is not None and (got in msg or (isinstance(issue.got, str)
                                                 and issue.got in msg)):
        return msg
    expected = short_repr(issue.expected) if not isinstance(issue.expected, str) \
        else issue.expected
    return msg + f" (expected {expected}, got {got})"


class ActionChecks:
    """Action checks, mixed into the Checker."""

    components: dict[str, Any]
    infos: dict[str, ComponentInfo]
    topics: dict[str, Any]
    topic_types: dict[str, Any]
    action_pubs: set[str]
    reads: set[str]
    registry: Any
    base: Any

    def error(self, path: PathT, msg: str, hint: str | None = None,
              stage: str = "references", **kw: Any) -> None:
        """Report an error (implemented by the Checker)."""
        raise NotImplementedError

    def suggest(self, name: str, pool: Any, what: str) -> str:
        """A did-you-mean hint (implemented by the Checker)."""
        raise NotImplementedError

    def topic_ref(self, value: Any, path: PathT) -> Any:
        """Resolve a topic reference (implemented by the Checker)."""
        raise NotImplementedError

    def structure(self, info: ComponentInfo, data: dict[str, Any], path: PathT,
                  written: Any, fallback: PathT | None = None) -> None:
        """Check a config (implemented by the Checker)."""
        raise NotImplementedError

    def check_action(self, act: Any, path: PathT, owner: str | None,
                     event_topics: set[str] | None) -> None:
        """One action of an event (``owner`` None) or of a fallback (``owner`` set)."""
        ref = parse_action(act, owner)
        if ref is None:
            return
        name, npath = ref.action, path if ref.bare else path + ("action",)
        params = {} if ref.bare else {k: v for k, v in act.items() if k != "action"}
        self.check_live(params, path, event_topics, fallback_of=owner)
        if ref.qualified:
            self.check_method(str(ref.component), str(ref.method), ref.params, npath, path,
                              bare=ref.bare)
        elif ref.is_method:  # a bare name in a fallback: the owner's own action
            info = self.infos.get(owner)
            if info is None:
                return
            if name not in info.actions:
                self.error(npath, f"'{name}' is not an action of component '{owner}' "
                                  f"({info.type_name})", did_you_mean(name, info.actions) or
                           "its actions: " + ", ".join(sorted(info.actions)))
                return
            self.check_method(owner, name, {}, npath, path, bare=True)
        elif name in BUILTIN_ACTIONS:
            if ref.bare:
                need = [p.name for p in BUILTIN_ACTIONS[name][1] if p.required]
                if owner is None and name in TARGETED_ACTIONS:
                    self.error(npath, f"'{name}' needs a component in an event",
                               f"write <component>.{name} or {{action: {name}, component: ...}}")
                else:
                    self.error(npath, f"'{name}' needs parameters: {', '.join(need)}",
                               f"write {{action: {name}, {need[0] if need else 'x'}: ...}}")
                return
            self.check_builtin(name, params, path, owner)
        else:
            try:
                if self.registry.plugin_action(name):
                    return
            except ComponentError as exc:
                self.error(npath, exc.message, exc.hint)
                return
            owners = [c for c, i in self.infos.items() if name in i.actions]
            if owner in owners:
                owners = [owner]
            hint = (f"did you mean '{owners[0]}.{name}'?" if owners else
                    did_you_mean(name, self.registry.action_names()) or
                    "write component.method or one of: " + ", ".join(sorted(BUILTIN_ACTIONS)))
            self.error(npath, f"unknown action '{name}'", hint)

    def check_method(self, comp: str, method: str, args: dict[str, Any], npath: PathT,
                     path: PathT, bare: bool) -> None:
        """``component.method``: the component, the method, and its arguments."""
        if comp not in self.components:
            self.error(npath, f"unknown component '{comp}'",
                       self.suggest(comp, self.components, "components"))
            return
        info = self.infos.get(comp)
        if info is None:
            return
        act = info.actions.get(method)
        if act is None:
            self.error(npath, f"component '{comp}' ({info.type_name}) has no action '{method}'",
                       did_you_mean(method, info.actions) or
                       "its actions: " + ", ".join(sorted(info.actions)))
            return
        known = {p.name: p for p in act.params}
        for key, value in args.items():
            if key not in known:
                if not act.var_kwargs:
                    self.error(path + ("args", key), f"unknown argument '{key}' of {comp}."
                               f"{method}", did_you_mean(key, known) or
                               f"its arguments: {', '.join(known) or '(none)'}", key=True)
                continue
            p = known[key]
            kind = {float: "float", int: "int", str: "str", bool: "bool"}.get(p.py_type)
            live = isinstance(value, str) and LIVE_VALUE.fullmatch(value)
            if kind and not live and not fits(kind, value):
                self.error(path + ("args", key), f"argument '{key}' of {comp}.{method} is "
                           f"{p.annotation}; got {short_repr(value)}", stage="types")
        missing = [p for p in act.required if p not in args]
        if missing:
            hint = (f"write {{action: {comp}.{method}, args: {{{missing[0]}: ...}}}}" if bare
                    else None)
            self.error(npath, f"{comp}.{method} needs argument(s): {', '.join(missing)}", hint)

    def check_builtin(self, name: str, params: dict[str, Any], path: PathT,
                      owner: str | None) -> None:
        """A built-in system action: its target component and parameters."""
        target = params.get("component", owner)
        if name in TARGETED_ACTIONS:
            if "component" in params:
                if isinstance(target, str) and target not in self.components:
                    self.error(path + ("component",), f"unknown component '{target}'",
                               self.suggest(target, self.components, "components"))
                    return
            elif owner is None:
                self.error(path, f"'{name}' needs a 'component'")
                return
        info = self.infos.get(target) if isinstance(target, str) else None
        if name == "publish_message" and "topic" in params:
            found = self.topic_ref(params["topic"], path + ("topic",))
            if found:
                self.action_pubs.add(found[0])
                if found[1] is not None:
                    for sub, msg, hint in check_msg_fields(found[1][1], params.get("msg")):
                        self.error(path + ("msg",) + sub, msg, hint, stage="types")
        elif name in ("reconfigure", "set_param", "set_params") and info is not None:
            comp_cfg = _m(_m(self.components.get(target)).get("config"))
            if name == "reconfigure" and isinstance(params.get("config"), dict):
                self.structure(info, {**comp_cfg, **params["config"]}, path,
                               params["config"])
            elif name == "reconfigure" and isinstance(params.get("config_file"), str):
                if not (self.base / params["config_file"]).is_file():
                    self.error(path + ("config_file",),
                               f"config file '{params['config_file']}' not found",
                               f"looked for {self.base / params['config_file']}", stage="config")
            elif name == "set_param" and isinstance(params.get("name"), str):
                value = params.get("value")
                if not (isinstance(value, str) and LIVE_VALUE.fullmatch(value)):
                    self._param(info, comp_cfg, {params["name"]: value}, path + ("name",))
            elif name == "set_params" and isinstance(params.get("params"), dict):
                self._param(info, comp_cfg, params["params"], path + ("params",))
        elif name in ("call_service", "send_goal"):
            self.check_interface(params, path, "request" if name == "call_service" else "goal")

    def _param(self, info: ComponentInfo, comp_cfg: dict[str, Any], values: dict[str, Any],
               path: PathT) -> None:
        from sugarcoat.config import structure

        try:
            structure(info.config_class, {**comp_cfg, **values}, path="config")
        except ConfigError as exc:
            for issue in exc.issues or [exc]:
                sub = issue_path(issue.path)
                msg = issue_message(issue).replace("unknown key", "unknown parameter")
                self.error(path, f"{msg} of {info.type_name}" if sub else msg, issue.hint,
                           stage="config")
        except Exception as exc:  # noqa: BLE001
            self.error(path, f"invalid parameter: {exc}", stage="config")

    def check_interface(self, params: dict[str, Any], path: PathT, body: str) -> None:
        """``call_service``/``send_goal``: the interface type and the request fields."""
        type_name = params.get("type")
        if not isinstance(type_name, str):
            return
        m = _IFACE.match(type_name)
        if m is None:
            self.error(path + ("type",), f"{short_repr(type_name)} is not an interface name",
                       "e.g. std_srvs/srv/Trigger", stage="types")
            return
        from sugarcoat.io.introspection import msg_class_from_name

        try:  # checks the package is an installed interface package before importing
            cls = msg_class_from_name(type_name)
        except SugarcoatError as exc:
            self.error(path + ("type",), f"unknown interface type '{type_name}'",
                       exc.message + (f"; {exc.hint}" if exc.hint else ""), stage="types")
            return
        except Exception as exc:  # noqa: BLE001
            self.error(path + ("type",), f"unknown interface type '{type_name}': {exc}",
                       stage="types")
            return
        part = getattr(cls, "Request" if m.group(2) == "srv" else "Goal", None)
        if part is not None:
            for sub, msg, hint in check_msg_fields(part, params.get(body)):
                self.error(path + (body,) + sub, msg, hint, stage="types")

    def check_live(self, params: dict[str, Any], path: PathT,
                   event_topics: set[str] | None, fallback_of: str | None = None) -> None:
        """Live values ``${topic.field}``: a watched topic (a fallback: an input of its
        component, whose latest message it reads) and a real field."""
        for sub, ref in live_refs(params):
            where = path + sub
            ref, spec = split_format_spec(ref)
            if spec is not None and not FORMAT_SPEC.match(spec):
                self.error(where, f"bad format spec '{spec}' in live value '${{{ref}:{spec}}}'",
                           "a Python format spec, e.g. ${topic.field:.2f} (width and "
                           "precision at most 3 digits)")
                continue
            try:
                node = parse_condition(ref)
            except ConditionSyntaxError:
                node = None
            if not isinstance(node, (FieldTruth, TopicFresh)):
                self.error(where, f"bad live value '${{{ref}}}'", "write ${topic.field.path}")
                continue
            if event_topics is None:
                self.error(where, f"live value '${{{ref}}}' outside an event",
                           "live values take a field of the message that fired an event")
                continue
            if node.topic not in self.topics:
                self.error(where, f"unknown topic '{node.topic}' in live value",
                           did_you_mean(node.topic, self.topics))
                continue
            if node.topic not in event_topics:
                if fallback_of is not None:
                    self.error(where, f"live value '${{{ref}}}' reads topic '{node.topic}', "
                               f"which component '{fallback_of}' does not subscribe to",
                               "a fallback's live values read the latest message of one of "
                               "its component's inputs")
                else:
                    self.error(where, f"live value '${{{ref}}}' reads topic '{node.topic}', "
                               f"which the event's condition does not watch")
                continue
            resolved = self.topic_types.get(node.topic)
            name = _m(self.topics[node.topic]).get("name")
            if isinstance(name, str):
                self.reads.add(name)
            if resolved is not None and isinstance(node, FieldTruth):
                try:
                    field_info(resolved[1], node.path)
                except ConditionError as exc:
                    self.error(where, exc.message, exc.hint, stage="types")

