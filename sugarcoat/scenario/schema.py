"""The JSON Schema of scenario files, generated from :mod:`sugarcoat.scenario.model`.

``python -m sugarcoat.scenario.schema [OUT]`` writes it (default:
``schemas/scenario.schema.json`` of the source tree); a test fails when the committed file
is stale. Every object is closed (``additionalProperties: false``).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import attrs

from sugarcoat.scenario import model
from sugarcoat.system.schema import write_schema

__all__ = ["DEFAULT_SCHEMA_PATH", "SCHEMA_ID", "main", "scenario_schema", "schema_text"]

SCHEMA_ID = "https://sugarcoat.dev/schemas/scenario.schema.json"
DEFAULT_SCHEMA_PATH = Path(__file__).resolve().parents[2] / "schemas" / "scenario.schema.json"


def _object(cls: type) -> dict[str, Any]:
    props: dict[str, Any] = {}
    required: list[str] = []
    for f in attrs.fields(cls):
        if f.metadata.get("internal"):
            continue
        props[f.name] = {**f.metadata["schema"], "description": f.metadata["doc"]}
        if f.default is attrs.NOTHING:
            required.append(f.name)
    out: dict[str, Any] = {"type": "object", "description": (cls.__doc__ or "").split("\n")[0],
                           "properties": props, "additionalProperties": False}
    if required:
        out["required"] = required
    return out


def scenario_schema() -> dict[str, Any]:
    """The schema as a dict (Draft 2020-12)."""
    defs = {c.__name__: _object(c) for c in (model.Expectation, model.LiveOptions, model.Publish,
                                             model.StatusChange, model.Step)}
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": SCHEMA_ID,
        "title": "Sugarcoat scenario file",
        **_object(model.Scenario),
        "$defs": dict(sorted(defs.items())),
    }


def schema_text() -> str:
    """The schema as committed: indented JSON with a final newline."""
    return json.dumps(scenario_schema(), indent=2) + "\n"


def main(argv: list[str] | None = None) -> int:
    """Write the schema to ``argv[0]`` (default :data:`DEFAULT_SCHEMA_PATH`)."""
    return write_schema(schema_text(), DEFAULT_SCHEMA_PATH, argv)


if __name__ == "__main__":
    raise SystemExit(main())
