"""`sugar schema`: prints the committed JSON Schema."""

from __future__ import annotations

import json
from pathlib import Path

from sugarcoat.cli.app import app
from typer.testing import CliRunner

ROOT = Path(__file__).resolve().parents[2]
runner = CliRunner()


def test_schema_prints_the_committed_file(tmp_path: Path) -> None:
    result = runner.invoke(app, ["schema"])
    assert result.exit_code == 0
    committed = (ROOT / "schemas" / "system.schema.json").read_text()
    assert result.stdout == committed
    assert json.loads(result.stdout)["title"] == "Sugarcoat system file"
    out = tmp_path / "s.json"
    assert runner.invoke(app, ["schema", "-o", str(out)]).exit_code == 0
    assert out.read_text() == committed
    assert runner.invoke(app, ["schema", "--nope"]).exit_code == 2
