"""`sugar components`: installed component types, config fields, defaults and actions."""

from __future__ import annotations

import json

from sugarcoat.cli.app import app
from typer.testing import CliRunner

runner = CliRunner()


def test_components_json_lists_the_demo_components() -> None:
    result = runner.invoke(app, ["components", "--format", "json"])
    assert result.exit_code == 0, result.output
    by_type = {c["type"]: c for c in json.loads(result.stdout)}
    assert {"demo.battery", "demo.driver", "demo.odometry", "demo.watcher",
            "demo.flaky"} <= set(by_type)
    driver = by_type["demo.driver"]
    assert driver["class"] == "sugarcoat.demo.driver:MotionController"
    fields = {f["name"]: f for f in driver["config"]}
    assert "speed" in fields and "loop_rate" in fields
    actions = {a["name"]: a for a in driver["actions"]}
    assert {"halt", "resume", "set_speed", "start", "stop", "restart"} <= set(actions)
    assert [p["name"] for p in actions["set_speed"]["params"]] == ["speed"]
    flaky = {a["name"]: a for a in by_type["demo.flaky"]["actions"]}
    assert flaky["fix"]["kind"] == "fallback"


def test_components_table_for_one_type() -> None:
    result = runner.invoke(app, ["components", "demo.battery"])
    assert result.exit_code == 0
    out = result.stdout
    assert "demo.battery" in out and "drain_per_second" in out and "recharge" in out
    assert "demo.driver" not in out


def test_unknown_component_type_exits_1() -> None:
    result = runner.invoke(app, ["components", "demo.drivr"])
    assert result.exit_code == 1
    assert "unknown component type 'demo.drivr'" in result.stderr
    assert "did you mean 'demo.driver'?" in result.stderr


def test_components_list_port_declarations() -> None:
    result = runner.invoke(app, ["components", "--format", "json", "demo.battery",
                                 "demo.driver"])
    assert result.exit_code == 0, result.output
    by_type = {c["type"]: c for c in json.loads(result.stdout)}
    assert by_type["demo.battery"]["ports"] == {"inputs": None, "outputs": [
        {"key": "level", "types": ["Float32"], "number_required": 0, "number_optional": 8}]}
    assert by_type["demo.driver"]["ports"] == {"inputs": None, "outputs": None}
    table = runner.invoke(app, ["components", "demo.battery"]).stdout
    assert "ports" in table and "level" in table and "Float32" in table
