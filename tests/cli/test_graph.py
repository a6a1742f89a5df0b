"""`sugar graph`: DOT, Mermaid, svg/png through Graphviz; exit codes."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from sugarcoat.cli.app import app
from typer.testing import CliRunner

ROOT = Path(__file__).resolve().parents[2]
PATROL = str(ROOT / "examples" / "systems" / "battery_patrol.yaml")
runner = CliRunner()


def test_dot_to_stdout_is_deterministic() -> None:
    a = runner.invoke(app, ["graph", PATROL])
    b = runner.invoke(app, ["graph", PATROL])
    assert a.exit_code == 0 and a.stdout.startswith('digraph "battery_patrol"')
    assert a.stdout == b.stdout


def test_mermaid_and_output_file(tmp_path: Path) -> None:
    out = tmp_path / "g.mmd"
    result = runner.invoke(app, ["graph", PATROL, "--format", "mermaid", "-o", str(out)])
    assert result.exit_code == 0 and result.stdout == ""
    assert out.read_text().startswith("flowchart LR\n")


@pytest.mark.skipif(shutil.which("dot") is None, reason="graphviz not installed")
def test_svg_and_png(tmp_path: Path) -> None:
    svg = tmp_path / "g.svg"
    assert runner.invoke(app, ["graph", PATROL, "-f", "svg", "-o", str(svg)]).exit_code == 0
    assert b"<svg" in svg.read_bytes()
    png = runner.invoke(app, ["graph", PATROL, "-f", "png"])
    assert png.exit_code == 0 and png.stdout_bytes.startswith(b"\x89PNG")


def test_missing_graphviz_is_a_clear_error(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(shutil, "which", lambda _name: None)
    result = runner.invoke(app, ["graph", PATROL, "-f", "svg"])
    assert result.exit_code == 1
    assert "Graphviz 'dot' is not installed" in result.stderr
    assert "--format dot" in result.stderr


def test_invalid_unreadable_and_unwritable(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("version: 1\nname: x\ncomponents: {a: {type: demo.nope}}\n")
    invalid = runner.invoke(app, ["graph", str(bad)])
    assert invalid.exit_code == 1 and "unknown component type 'demo.nope'" in invalid.stderr
    assert invalid.stdout == ""
    assert runner.invoke(app, ["graph", str(tmp_path / "nope.yaml")]).exit_code == 2
    unwritable = runner.invoke(app, ["graph", PATROL, "-o", str(tmp_path / "no" / "x.dot")])
    assert unwritable.exit_code == 2 and "cannot write" in unwritable.stderr
    assert runner.invoke(app, ["graph", PATROL, "--format", "pdf"]).exit_code == 2
