"""Qualified names: an included file's topics, components and events under a namespace.

Under namespace ``front``, the key ``lidar`` becomes ``front_lidar`` (the component's key
in the system: an identifier, so it reads the same in conditions ``front_lidar.data``,
actions ``front_driver.halt``, ``depends_on`` and ``inputs``); a component's ROS node
goes under the namespace (its ``node`` becomes ``front/lidar``: node ``lidar`` in
``/front``, see :mod:`sugarcoat.protocol.address`), and the ROS names of its topics and
of the services and action servers its actions call go under ``/front/`` (``/lidar`` →
``/front/lidar``, ``lidar`` → ``front/lidar``; node-private ``~/x`` names are left alone:
they follow the node). Every reference inside the
included file is rewritten the same way, so it stays self-contained; condition strings
are rewritten token by token with an offset map, so a diagnostic still points at the
column written in the included file.
"""

from __future__ import annotations

import os
import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

from sugarcoat.protocol.actions import parse_action
from sugarcoat.system.conditions import ConditionSyntaxError, leaves, parse_condition
from sugarcoat.system.diagnostics import PathT
from sugarcoat.system.substitute import Segment

__all__ = ["SECTIONS", "qualified", "ros_name", "qualify_section_item", "rename_path",
           "absolute_paths"]

SECTIONS = ("topics", "components", "events")
_LIVE = re.compile(r"\$\{\s*([A-Za-z][A-Za-z0-9_]*)")


def qualified(namespace: str, name: str) -> str:
    """The qualified name of ``name`` included under ``namespace``: ``front_lidar``."""
    return f"{namespace}_{name}"


def ros_name(namespace: str, name: Any) -> Any:
    """``/lidar`` → ``/front/lidar``, ``lidar`` → ``front/lidar``; ``~/x`` and non-strings kept."""
    if not isinstance(name, str) or not name or name.startswith("~"):
        return name
    if name.startswith("/"):
        return f"/{namespace}{name}" if name != "/" else f"/{namespace}"
    return f"{namespace}/{name}"


def rename_path(namespace: str, path: PathT) -> PathT | None:
    """A key path of the included file in the including one (``None``: not merged)."""
    if len(path) >= 2 and path[0] in SECTIONS and isinstance(path[1], str):
        return (path[0], qualified(namespace, path[1]), *path[2:])
    return None


class _Q:
    def __init__(self, ns: str, shifts: dict[PathT, list[Any]]) -> None:
        self.ns = ns
        self.shifts = shifts

    def q(self, name: Any) -> Any:
        return qualified(self.ns, name) if isinstance(name, str) and name else name

    def topic_ref(self, value: Any) -> Any:
        if isinstance(value, str):
            return self.q(value)
        if isinstance(value, dict) and "name" in value:
            return {**value, "name": ros_name(self.ns, value["name"])}
        return value

    def refs(self, value: Any, fn: Callable[[Any], Any]) -> Any:
        return [fn(v) for v in value] if isinstance(value, list) else value

    def live(self, value: Any) -> Any:
        if isinstance(value, str):
            return _LIVE.sub(lambda m: "${" + self.q(m.group(1)), value) \
                if "${" in value else value
        if isinstance(value, dict):
            return {k: self.live(v) for k, v in value.items()}
        if isinstance(value, list):
            return [self.live(v) for v in value]
        return value

    def action(self, act: Any) -> Any:
        if isinstance(act, str):
            ref = parse_action(act, None)
            return f"{self.q(str(ref.component))}.{ref.method}" if ref and ref.qualified else act
        if not isinstance(act, dict):
            return act
        out = self.live(act)
        name = out.get("action")
        if isinstance(name, str) and "." in name:
            out["action"] = self.action(name)
        if "component" in out:
            out["component"] = self.q(out["component"])
        if "topic" in out:
            out["topic"] = self.topic_ref(out["topic"])
        for key in ("service", "server"):
            if key in out:
                out[key] = ros_name(self.ns, out[key])
        return out

    def do(self, value: Any) -> Any:
        return [self.action(a) for a in value] if isinstance(value, list) else self.action(value)

    def condition(self, when: Any, path: PathT) -> Any:
        if isinstance(when, str):
            return self.condition_text(when, path)
        if isinstance(when, dict):
            out = dict(when)
            for key in ("all", "any"):
                if isinstance(out.get(key), list):
                    out[key] = [self.condition(c, path + (key, i))
                                for i, c in enumerate(out[key])]
            if "not" in out:
                out["not"] = self.condition(out["not"], path + ("not",))
            if isinstance(out.get("topic"), str):
                out["topic"] = self.q(out["topic"])
            if isinstance(out.get("field"), str):
                out["field"] = self.q(out["field"])
            return out
        return when

    def condition_text(self, text: str, path: PathT) -> str:
        try:
            node = parse_condition(text)
        except ConditionSyntaxError:
            return text  # reported later, at the columns written (nothing moved)
        cuts = sorted({leaf.offset for leaf in leaves(node)
                       if leaf.offset >= 0 and text.startswith(leaf.topic, leaf.offset)})
        if not cuts:
            return text
        prefix = f"{self.ns}_"
        out: list[str] = []
        segs: list[Segment] = []
        last = 0
        size = 0
        for cut in cuts:
            out.append(text[last:cut])
            size += cut - last
            out.append(prefix)
            # the inserted prefix maps back to the topic's first character
            segs.append(Segment(size, size + len(prefix), cut, cut))
            size += len(prefix)
            last = cut
        out.append(text[last:])
        self.shifts.setdefault(path, []).append(segs)
        return "".join(out)

    def component(self, key: str, comp: dict[str, Any]) -> dict[str, Any]:
        out = dict(comp)
        node = out.get("node")
        out["node"] = f"{self.ns}/{node if isinstance(node, str) and node else key}"
        for key in ("inputs", "outputs"):
            if key in out:
                out[key] = self.refs(out[key], self.topic_ref)
        if "depends_on" in out:
            out["depends_on"] = self.refs(out["depends_on"], self.q)
        fbs = out.get("fallbacks")
        if isinstance(fbs, dict):
            out["fallbacks"] = {
                level: ({**fb, "do": self.do(fb["do"])} if isinstance(fb, dict) and "do" in fb
                        else fb) for level, fb in fbs.items()}
        return out


def qualify_section_item(namespace: str, section: str, key: str, value: Any,
                         shifts: dict[PathT, list[Any]]) -> tuple[str, Any]:
    """Qualify one item of ``topics``/``components``/``events`` (references inside too).

    Args:
        namespace: the include's namespace.
        section: ``topics``, ``components`` or ``events``.
        key: the item's key in the included file.
        value: its data.
        shifts: offset maps by key path (of the including file); rewritten condition
            strings add theirs.

    Returns:
        The qualified key and the rewritten value.
    """
    q = _Q(namespace, shifts)
    new_key = qualified(namespace, key)
    if not isinstance(value, dict):
        return new_key, value
    if section == "topics":
        return new_key, q.topic_ref(value) if "name" in value else value
    if section == "components":
        return new_key, q.component(key, value)
    out = dict(value)
    if "when" in out:
        out["when"] = q.condition(out["when"], ("events", new_key, "when"))
    if "do" in out:
        out["do"] = q.do(out["do"])
    return new_key, out


def _absolute(value: Any, base: Path) -> Any:
    if isinstance(value, str) and value and not os.path.isabs(value):
        return str(base / value)
    return value


def _action_paths(value: Any, base: Path) -> None:
    for act in value if isinstance(value, list) else [value]:
        if isinstance(act, dict) and act.get("action") == "reconfigure" \
                and "config_file" in act:
            act["config_file"] = _absolute(act["config_file"], base)


def absolute_paths(data: dict[str, Any], base: Path) -> None:
    """An included file's paths are relative to it: make them absolute, in place.

    ``config_file`` of its components and of its ``reconfigure`` actions (events and
    fallbacks); the top file's stay relative to it (the later stages resolve them).
    """
    comps = data.get("components")
    for comp in comps.values() if isinstance(comps, dict) else ():
        if not isinstance(comp, dict):
            continue
        if "config_file" in comp:
            comp["config_file"] = _absolute(comp["config_file"], base)
        fbs = comp.get("fallbacks")
        for fb in fbs.values() if isinstance(fbs, dict) else ():
            if isinstance(fb, dict) and "do" in fb:
                _action_paths(fb["do"], base)
    events = data.get("events")
    for event in events.values() if isinstance(events, dict) else ():
        if isinstance(event, dict) and "do" in event:
            _action_paths(event["do"], base)
