"""Graphs of a system: Graphviz DOT and Mermaid, deterministic; SVG/PNG through ``dot``.

Components are boxes, topics ellipses, publish and subscribe solid edges; events are
diamonds (their condition and ``on_change`` / ``for`` / ``handle_once`` /
``keep_event_delay`` in the label) with dashed edges from the topics they watch to the
components or topics their actions touch; each fallback action is a hexagon, linked from
its component by a bold edge labelled with its level (``on_component_fail``...), with
dashed edges to what it touches (another component, a topic it publishes on);
``depends_on`` is a dotted edge (from the dependent to what it depends on) that does not
constrain the layout. Nodes and edges are sorted, so the same system gives the same bytes.
"""

from __future__ import annotations

import shutil
import subprocess
from collections.abc import Callable
from typing import Any

import attrs

from sugarcoat.errors import SugarcoatError
from sugarcoat.protocol.health import FALLBACK_LEVELS
from sugarcoat.system.conditions import to_text, topics_of
from sugarcoat.system.model import SystemFile

__all__ = ["GraphError", "Graph", "build_graph", "to_dot", "to_mermaid", "render_graph"]


class GraphError(SugarcoatError):
    """A graph could not be rendered (e.g. Graphviz ``dot`` is not installed)."""


@attrs.frozen
class _Node:
    id: str
    kind: str  # component | topic | event | fallback
    label: str
    detail: str


@attrs.frozen(order=True)
class _Edge:
    src: str
    dst: str
    style: str  # solid | dashed | dotted | bold
    label: str = ""


@attrs.define
class Graph:
    """The neutral graph both renderers draw."""

    name: str
    nodes: list[_Node]
    edges: list[_Edge]


def build_graph(system: SystemFile) -> Graph:
    """Nodes and edges of a system, sorted."""
    nodes: dict[str, _Node] = {}
    edges: set[_Edge] = set()
    topic_names = {key: t.name for key, t in system.topics.items()}

    def topic(name: str, type_name: str) -> str:
        nid = f"t:{name}"
        nodes.setdefault(nid, _Node(nid, "topic", name, type_name))
        return nid

    for t in system.all_topics():
        topic(t.name, t.type)
    for name, comp in system.components.items():
        cid = f"c:{name}"
        nodes[cid] = _Node(cid, "component", name, comp.type)
        for t in comp.outputs:
            edges.add(_Edge(cid, topic(t.name, t.type), "solid"))
        for t in comp.inputs:
            edges.add(_Edge(topic(t.name, t.type), cid, "solid"))
        for dep in comp.depends_on:
            edges.add(_Edge(cid, f"c:{dep}", "dotted", "depends_on"))
    for name, comp in system.components.items():
        _add_fallbacks(name, comp.fallbacks, nodes, edges, topic)
    for name, event in system.events.items():
        eid = f"e:{name}"
        flags = _event_flags(event)
        nodes[eid] = _Node(eid, "event", name,
                           to_text(event.when) + (f"\n{flags}" if flags else ""))
        for key in topics_of(event.when):
            if key in topic_names:
                edges.add(_Edge(f"t:{topic_names[key]}", eid, "dashed"))
        for act in event.do:
            target = act.params.get("topic")
            if act.action == "publish_message" and target is not None:
                edges.add(_Edge(eid, topic(target.name, target.type), "dashed", act.action))
            elif act.component:
                label = act.method if act.method else act.action
                edges.add(_Edge(eid, f"c:{act.component}", "dashed", label))
    order = {"component": 0, "topic": 1, "event": 2, "fallback": 3}
    return Graph(system.name, sorted(nodes.values(), key=lambda n: (order[n.kind], n.id)),
                 sorted(edges))


#: fallback levels in the order they are drawn
_LEVELS = FALLBACK_LEVELS


def _seconds(value: float) -> str:
    return f"{value:g} s"


def _event_flags(event: Any) -> str:
    """``on_change, for 2 s, handle_once, keep_event_delay 5 s`` (what is set)."""
    flags = []
    if event.on_change:
        flags.append("on_change")
    if event.for_:
        flags.append(f"for {_seconds(event.for_)}")
    if event.handle_once:
        flags.append("handle_once")
    if event.keep_event_delay:
        flags.append(f"keep_event_delay {_seconds(event.keep_event_delay)}")
    return ", ".join(flags)


def _add_fallbacks(owner: str, fallbacks: Any, nodes: dict[str, _Node], edges: set[_Edge],
                   topic: Callable[[str, str], str]) -> None:
    """One node per fallback action, linked from its component with its level."""
    if fallbacks is None:
        return
    for rank, level in enumerate(_LEVELS):
        spec = getattr(fallbacks, level)
        if spec is None:
            continue
        retries = "" if spec.max_retries is None else f", max_retries {spec.max_retries}"
        for i, act in enumerate(spec.do):
            fid = f"f:{owner}:{rank}:{i}"
            where = f"{level}[{i}]" if len(spec.do) > 1 else level
            nodes[fid] = _Node(fid, "fallback", act.method or act.action, where + retries)
            edges.add(_Edge(f"c:{owner}", fid, "bold", where))
            target = act.params.get("topic")
            if act.action == "publish_message" and target is not None:
                edges.add(_Edge(fid, topic(target.name, target.type), "dashed", act.action))
            elif act.component and act.component != owner:
                edges.add(_Edge(fid, f"c:{act.component}", "dashed", act.action))


def _dq(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


_DOT_SHAPES = {"component": "box", "topic": "ellipse", "event": "diamond",
               "fallback": "hexagon"}


def to_dot(system: SystemFile) -> str:
    """Graphviz DOT text of a system (ends with a newline)."""
    g = build_graph(system)
    lines = [f"digraph {_dq(g.name)} {{", "  rankdir=LR;",
             '  node [fontname="Helvetica", fontsize=11];',
             '  edge [fontname="Helvetica", fontsize=9];']
    for n in g.nodes:
        label = f"{n.label}\n{n.detail}" if n.detail else n.label
        lines.append(f"  {_dq(n.id)} [shape={_DOT_SHAPES[n.kind]}, label={_dq(label)}];")
    for e in g.edges:
        attrs_ = [] if e.style == "solid" else [f"style={e.style}"]
        if e.label:
            attrs_.append(f"label={_dq(e.label)}")
        if e.style == "dotted":  # depends_on: drawn, but data flow drives the layout
            attrs_.append("constraint=false")
        suffix = f" [{', '.join(attrs_)}]" if attrs_ else ""
        lines.append(f"  {_dq(e.src)} -> {_dq(e.dst)}{suffix};")
    lines.append("}")
    return "\n".join(lines) + "\n"


def _mq(text: str) -> str:
    for a, b in (("&", "#amp;"), ('"', "#quot;"), ("<", "#lt;"), (">", "#gt;"),
                 ("|", "#124;"), ("[", "#91;"), ("]", "#93;")):
        text = text.replace(a, b)
    return text


def to_mermaid(system: SystemFile) -> str:
    """Mermaid flowchart text of a system (ends with a newline)."""
    g = build_graph(system)
    ids: dict[str, str] = {}
    counters = {"component": 0, "topic": 0, "event": 0, "fallback": 0}
    lines = ["flowchart LR"]
    for n in g.nodes:
        prefix = n.kind[0]
        ids[n.id] = f"{prefix}{counters[n.kind]}"
        counters[n.kind] += 1
        label = _mq(n.label) + (f"<br/>{_mq(n.detail)}" if n.detail else "")
        label = label.replace("\n", "<br/>")
        shape = {"component": '["{}"]', "topic": '(["{}"])', "event": '{{"{}"}}',
                 "fallback": '{{{{"{}"}}}}'}[n.kind]
        lines.append(f"  {ids[n.id]}{shape.format(label)}")
    dotted: list[int] = []
    for i, e in enumerate(g.edges):
        arrow = {"solid": "-->", "bold": "==>"}.get(e.style, "-.->")
        label = f"|{_mq(e.label)}|" if e.label else ""
        lines.append(f"  {ids[e.src]} {arrow}{label} {ids[e.dst]}")
        if e.style == "dotted":
            dotted.append(i)
    if dotted:
        lines.append(f"  linkStyle {','.join(map(str, dotted))} stroke-dasharray: 2 4")
    return "\n".join(lines) + "\n"


def render_graph(dot_text: str, fmt: str, timeout: float = 60.0) -> bytes:
    """Render DOT text to ``svg`` or ``png`` through Graphviz's ``dot`` (argv, no shell).

    Raises:
        GraphError: ``dot`` is not installed, or it failed.
    """
    if fmt not in ("svg", "png"):
        raise GraphError(f"cannot render format {fmt!r}", expected="svg or png", got=fmt)
    exe = shutil.which("dot")
    if exe is None:
        raise GraphError("Graphviz 'dot' is not installed, so svg/png cannot be drawn",
                         hint="install graphviz (e.g. apt install graphviz), or use "
                              "--format dot or --format mermaid")
    try:
        proc = subprocess.run([exe, f"-T{fmt}"], input=dot_text.encode("utf-8"),
                              capture_output=True, timeout=timeout, check=False)
    except (OSError, subprocess.TimeoutExpired) as exc:
        raise GraphError(f"running Graphviz 'dot' failed: {exc}") from exc
    if proc.returncode != 0:
        raise GraphError("Graphviz 'dot' failed: " + proc.stderr.decode("utf-8", "replace"))
    return proc.stdout
