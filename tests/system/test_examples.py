"""The example systems: valid against the real demo components and against the schema;
YAML and TOML versions give the same model."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import jsonschema
import pytest
import yaml

from sugarcoat.system.validate import load_system, validate_file

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = sorted((ROOT / "examples" / "systems").glob("*.*"))
SCHEMA = json.loads((ROOT / "schemas" / "system.schema.json").read_text())
REQUIRED = {"battery_patrol.yaml", "battery_patrol.toml", "odometry_geofence.yaml",
            "odometry_geofence.toml", "threshold_alerts.yaml", "self_healing.yaml",
            "camera_brightness.yaml"}


def test_the_required_examples_exist() -> None:
    assert REQUIRED <= {p.name for p in EXAMPLES}


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_example_is_valid(path: Path) -> None:
    result = validate_file(path)
    assert result.errors == [], "\n".join(d.to_text() for d in result.errors)
    assert result.model is not None
    data = (tomllib.loads(path.read_text()) if path.suffix == ".toml"
            else yaml.safe_load(path.read_text()))
    jsonschema.Draft202012Validator(SCHEMA).validate(data)
    if path.suffix == ".yaml":
        first = path.read_text().splitlines()[0]
        assert first == "# yaml-language-server: $schema=../../schemas/system.schema.json"


@pytest.mark.parametrize("stem", ["battery_patrol", "odometry_geofence"])
def test_yaml_and_toml_give_the_same_model(stem: str) -> None:
    base = ROOT / "examples" / "systems"
    from_yaml = load_system(base / f"{stem}.yaml")
    from_toml = load_system(base / f"{stem}.toml")
    assert from_yaml == from_toml
    assert from_yaml.file != from_toml.file


def test_self_healing_runs_in_processes_with_fallbacks() -> None:
    system = load_system(ROOT / "examples" / "systems" / "self_healing.yaml")
    assert system.launch.mode == "processes"
    fb = system.components["flaky"].fallbacks
    assert fb is not None and [a.method for a in fb.on_component_fail.do] == ["fix", "restart"]
    assert fb.on_giveup.do[0].action == "log"


def test_battery_patrol_low_battery_fires_within_five_seconds() -> None:
    system = load_system(ROOT / "examples" / "systems" / "battery_patrol.yaml")
    cfg = system.components["battery"].config
    seconds = (cfg["initial_level"] - 20.0) / cfg["drain_per_second"]
    assert 0 < seconds <= 5.0
