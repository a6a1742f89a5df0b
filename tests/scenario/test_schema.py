"""schemas/scenario.schema.json: generated from the model, committed, fresh, usable."""

from __future__ import annotations

import json
from pathlib import Path

import jsonschema
import yaml

from sugarcoat.scenario.schema import DEFAULT_SCHEMA_PATH, main, scenario_schema, schema_text

ROOT = Path(__file__).resolve().parents[2]


def test_committed_schema_is_fresh() -> None:
    assert DEFAULT_SCHEMA_PATH.read_text(encoding="utf-8") == schema_text(), (
        "schemas/scenario.schema.json is stale: run `python -m sugarcoat.scenario.schema`")


def test_schema_is_draft_2020_12_closed_and_described() -> None:
    schema = scenario_schema()
    jsonschema.Draft202012Validator.check_schema(schema)

    def walk(node: object, path: str) -> None:
        if isinstance(node, dict):
            if node.get("type") == "object" and "properties" in node:
                assert node.get("additionalProperties") is False, f"open object at {path}"
                for key, sub in node["properties"].items():
                    assert "description" in sub or path.endswith("published"), \
                        f"no description: {path}/{key}"
            for k, v in node.items():
                walk(v, f"{path}/{k}")

    walk(schema, "#")


def test_example_scenarios_validate_against_the_committed_schema() -> None:
    validator = jsonschema.Draft202012Validator(json.loads(DEFAULT_SCHEMA_PATH.read_text()))
    files = sorted((ROOT / "examples" / "scenarios").glob("*.scenario.yaml"))
    assert files
    for f in files:
        errors = list(validator.iter_errors(yaml.safe_load(f.read_text())))
        assert not errors, f"{f.name}: {errors[0].message}"


def test_main_writes_the_schema(tmp_path: Path) -> None:
    out = tmp_path / "s.json"
    assert main([str(out)]) == 0
    assert out.read_text() == schema_text()
