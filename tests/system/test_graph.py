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
    assert '"e:low_battery" [shape=diamond, label="low_battery\\nbattery.data < 20.0"];' in dot
    assert '"c:battery" -> "t:/battery_level";' in dot  # publish: solid
    assert '"t:/battery_level" -> "c:driver";' in dot  # subscribe: solid
    assert '"t:/battery_level" -> "e:low_battery" [style=dashed];' in dot  # watched
    assert '"e:low_battery" -> "c:driver" [style=dashed, label="halt"];' in dot
    assert '"e:low_battery" -> "t:/alerts" [style=dashed, label="publish_message"];' in dot
    assert '"c:driver" -> "c:battery" [style=dotted, label="depends_on"];' in dot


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
    assert '  e0{"low_battery<br/>battery.data #lt; 20.0"}' in lines
    assert "  c1 -.->|depends_on| c0" in lines
    assert any(line.startswith("  linkStyle ") for line in lines)
    graph = build_graph(load_system(PATROL))
    assert [n.kind for n in graph.nodes] == sorted(
        (n.kind for n in graph.nodes), key=["component", "topic", "event"].index)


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
