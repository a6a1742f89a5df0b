"""Graphs: DOT and Mermaid per the spec, deterministic, accepted by Graphviz."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

from sugarcoat.system.graph import GraphError, build_graph, render_graph, to_dot, to_mermaid
from sugarcoat.system.validate import load_system, validate_text
from tests.system.fakes import fake_registry

ROOT = Path(__file__).resolve().parents[2]
PATROL = ROOT / "examples" / "systems" / "battery_patrol.yaml"


def test_dot_shapes_and_edge_styles() -> None:
    dot = to_dot(load_system(PATROL))
    assert dot.startswith('digraph "battery_patrol" {')
    assert '"c:driver" [shape=box, label="driver\\ndemo.driver"];' in dot
    assert '"t:/battery_level" [shape=ellipse, label="/battery_level\\nFloat32"];' in dot
    assert ('"e:low_battery" [shape=diamond, label="low_battery\\nbattery.data < 20.0'
            '\\non_change"];') in dot
    assert '"c:battery" -> "t:/battery_level";' in dot  # publish: solid
    assert '"t:/battery_level" -> "c:driver";' in dot  # subscribe: solid
    assert '"t:/battery_level" -> "e:low_battery" [style=dashed];' in dot  # watched
    assert '"e:low_battery" -> "c:driver" [style=dashed, label="halt"];' in dot
    assert '"e:low_battery" -> "t:/alerts" [style=dashed, label="publish_message"];' in dot
    # depends_on is drawn but does not drive the ranks (data flow does)
    assert ('"c:driver" -> "c:battery" [style=dotted, label="depends_on", '
            'constraint=false];') in dot


FALLBACKS = """\
version: 1
name: fb
topics:
  level: {name: /level, type: Float32}
  alerts: {name: /alerts, type: String}
components:
  battery: {type: demo.battery, outputs: [level]}
  driver:
    type: demo.driver
    inputs: [level]
    fallbacks:
      on_component_fail: {do: [restart, stop], max_retries: 2}
      on_algorithm_fail: {do: {action: restart, component: battery}}
      on_giveup:
        do: [{action: publish_message, topic: alerts, msg: {data: "driver gave up"}}]
events:
  low:
    when: level.data < 20.0
    for: 2.0
    keep_event_delay: 5
    handle_once: true
    do: [driver.halt]
"""


def test_fallbacks_are_drawn_with_their_level() -> None:
    system = validate_text(FALLBACKS, "fb.yaml", registry=fake_registry()).model
    assert system is not None
    dot = to_dot(system)
    assert '"f:driver:1:0" [shape=hexagon, label="restart\\non_component_fail[0], ' \
           'max_retries 2"];' in dot
    assert '"f:driver:1:1" [shape=hexagon, label="stop\\non_component_fail[1], ' \
           'max_retries 2"];' in dot
    assert '"c:driver" -> "f:driver:1:0" [style=bold, label="on_component_fail[0]"];' in dot
    assert '"c:driver" -> "f:driver:1:1" [style=bold, label="on_component_fail[1]"];' in dot
    # a fallback acting on another component, and one publishing: edges to what they touch
    assert '"c:driver" -> "f:driver:2:0" [style=bold, label="on_algorithm_fail"];' in dot
    assert '"f:driver:2:0" -> "c:battery" [style=dashed, label="restart"];' in dot
    assert '"f:driver:4:0" [shape=hexagon, label="publish_message\\non_giveup"];' in dot
    assert '"c:driver" -> "f:driver:4:0" [style=bold, label="on_giveup"];' in dot
    assert '"f:driver:4:0" -> "t:/alerts" [style=dashed, label="publish_message"];' in dot
    # the event's options are in its label
    assert ('"e:low" [shape=diamond, label="low\\nlevel.data < 20.0\\nfor 2 s, handle_once, '
            'keep_event_delay 5 s"];') in dot
    lines = to_mermaid(system).splitlines()
    assert '  f0{{"restart<br/>on_component_fail#91;0#93;, max_retries 2"}}' in lines
    assert '  f3{{"publish_message<br/>on_giveup"}}' in lines
    assert "  c1 ==>|on_component_fail#91;0#93;| f0" in lines
    assert "  c1 ==>|on_giveup| f3" in lines
    assert "  f3 -.->|publish_message| t0" in lines
    assert '  e0{"low<br/>level.data #lt; 20.0<br/>for 2 s, handle_once, ' \
           'keep_event_delay 5 s"}' in lines
    again = validate_text(FALLBACKS, "fb.yaml", registry=fake_registry()).model
    assert to_dot(again) == dot and to_mermaid(again) == to_mermaid(system)


@pytest.mark.skipif(shutil.which("dot") is None, reason="graphviz not installed")
def test_graphviz_accepts_fallback_nodes() -> None:
    system = validate_text(FALLBACKS, "fb.yaml", registry=fake_registry()).model
    proc = subprocess.run(["dot", "-Tsvg"], input=to_dot(system).encode(),
                          capture_output=True, check=False, timeout=60)
    assert proc.returncode == 0, proc.stderr.decode()


def test_output_is_deterministic_and_independent_of_key_order() -> None:
    system = load_system(PATROL)
    assert to_dot(system) == to_dot(load_system(PATROL))
    assert to_mermaid(system) == to_mermaid(load_system(PATROL))
    text = PATROL.read_text()
    a, b = text.index("  battery:\n    type"), text.index("  driver:\n")
    c = text.index("\nevents:")
    swapped = text[:a] + text[b:c] + "\n" + text[a:b].rstrip("\n") + text[c:]
    other = validate_text(swapped, "x.yaml", registry=fake_registry()).model
    assert other is not None and list(other.components) == ["driver", "battery"]
    assert to_dot(other) == to_dot(system)


def test_mermaid_shapes_and_dotted_depends_on() -> None:
    text = to_mermaid(load_system(PATROL))
    lines = text.splitlines()
    assert lines[0] == "flowchart LR"
    assert '  c1["driver<br/>demo.driver"]' in lines
    assert '  t1(["/battery_level<br/>Float32"])' in lines
    assert '  e0{"low_battery<br/>battery.data #lt; 20.0<br/>on_change"}' in lines
    assert "  c1 -.->|depends_on| c0" in lines
    assert any(line.startswith("  linkStyle ") for line in lines)
    graph = build_graph(load_system(PATROL))
    assert [n.kind for n in graph.nodes] == sorted(
        (n.kind for n in graph.nodes), key=["component", "topic", "event", "fallback"].index)


@pytest.mark.skipif(shutil.which("dot") is None, reason="graphviz not installed")
@pytest.mark.parametrize("path", sorted((ROOT / "examples" / "systems").glob("*.yaml")),
                         ids=lambda p: p.name)
def test_graphviz_accepts_every_example(path: Path) -> None:
    dot = to_dot(load_system(path))
    proc = subprocess.run(["dot", "-Tsvg"], input=dot.encode(), capture_output=True,
                          check=False, timeout=60)
    assert proc.returncode == 0, proc.stderr.decode()
    assert proc.stdout.lstrip().startswith(b"<?xml") and b"<svg" in proc.stdout


def test_render_graph_errors(monkeypatch: pytest.MonkeyPatch) -> None:
    with pytest.raises(GraphError, match="cannot render"):
        render_graph("digraph {}", "pdf")
    monkeypatch.setattr(shutil, "which", lambda _name: None)
    with pytest.raises(GraphError, match="not installed") as info:
        render_graph("digraph {}", "svg")
    assert "--format dot" in (info.value.hint or "")


@pytest.mark.skipif(shutil.which("dot") is None, reason="graphviz not installed")
def test_render_graph_png_and_bad_dot() -> None:
    assert render_graph(to_dot(load_system(PATROL)), "png").startswith(b"\x89PNG")
    with pytest.raises(GraphError, match="failed"):
        render_graph("digraph { -> }", "svg")
