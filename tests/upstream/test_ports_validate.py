"""`sugar validate` with the real demo.battery: a String output is a located error."""

from __future__ import annotations

from sugarcoat.cli.app import app
from typer.testing import CliRunner

FILE = """version: 1
name: t
topics:
  alerts: {name: /alerts, type: String}
components:
  battery:
    type: demo.battery
    outputs: [alerts]
"""


def test_battery_output_bound_to_a_string_topic(tmp_path) -> None:
    path = tmp_path / "sys.yaml"
    path.write_text(FILE)
    result = CliRunner().invoke(app, ["validate", str(path)])
    assert result.exit_code == 1, result.output
    out = result.output
    assert f"{path}:8:15" in out and "components.battery.outputs[0]" in out
    assert "std_msgs/msg/String is not accepted" in out and "Traceback" not in out
