"""The JSON Schema: generated from the model, committed, fresh, and usable by editors."""

from __future__ import annotations

import json
from pathlib import Path

import jsonschema
import pytest

from sugarcoat.system.fastschema import fast_validator
from sugarcoat.system.load import load_document
from sugarcoat.system.schema import DEFAULT_SCHEMA_PATH, main, schema_text, system_schema

ROOT = Path(__file__).resolve().parents[2]
CASES = sorted(p for p in (ROOT / "tests" / "system" / "cases").glob("**/*") if p.is_file()) \
    + sorted(
    (ROOT / "examples" / "systems").glob("*.*"))


def test_committed_schema_is_fresh() -> None:
    committed = DEFAULT_SCHEMA_PATH.read_text(encoding="utf-8")
    assert committed == schema_text(), (
        "schemas/system.schema.json is stale: run `python -m sugarcoat.system.schema`")


def test_schema_is_valid_draft_2020_12_with_descriptions_everywhere() -> None:
    schema = system_schema()
    jsonschema.Draft202012Validator.check_schema(schema)
    assert schema["$schema"].endswith("2020-12/schema")

    def walk(node: object, path: str) -> None:
        if isinstance(node, dict):
            if node.get("type") == "object" and "properties" in node:
                closed = node.get("additionalProperties") is False
                assert closed or path.endswith("Action/else"), f"open object at {path}"
                for key, sub in node["properties"].items():
                    assert "description" in sub, f"no description: {path}/{key}"
            for k, v in node.items():
                walk(v, f"{path}/{k}")
        elif isinstance(node, list):
            for i, v in enumerate(node):
                walk(v, f"{path}/{i}")

    walk(schema, "#")
    launch = schema["$defs"]["LaunchSpec"]["properties"]
    assert launch["mode"]["default"] == "threads"
    assert launch["activation_timeout"]["default"] == 10.0


def test_main_writes_the_schema(tmp_path: Path) -> None:
    out = tmp_path / "s.json"
    assert main([str(out)]) == 0
    assert json.loads(out.read_text()) == system_schema()


def _parsed_cases() -> list[tuple[Path, object]]:
    """The case files that parse to a map (the schema stage only sees those)."""
    out = []
    for path in CASES:
        doc, _ = load_document(path)
        if doc is not None and isinstance(doc.data, dict):
            out.append((path, doc))
    return out


PARSED = _parsed_cases()


def test_most_cases_reach_the_schema_stage() -> None:
    # the files of multi-file cases (folders) are in CASES too; this counts the single ones
    single = [p for p in CASES if p.parent.name in ("cases", "systems")]
    # (12: the TOML cases refused while parsing, e.g. huge integers and deep keys)
    assert len([p for p, _ in PARSED if p in single]) >= len(single) - 12


@pytest.mark.parametrize(("path", "doc"), PARSED, ids=[p.name for p, _ in PARSED])
def test_fast_validator_agrees_with_the_committed_schema(path: Path, doc: object) -> None:
    slow = jsonschema.Draft202012Validator(system_schema())

    def key(e: jsonschema.ValidationError) -> tuple:
        return tuple(map(str, e.absolute_path)), e.validator, e.message

    assert sorted(map(key, fast_validator().iter_errors(doc.data))) == sorted(
        map(key, slow.iter_errors(doc.data)))


@pytest.mark.parametrize("mutation", [
    {"version": "1"}, {"name": 3}, {"launch": {"mode": 1}}, {"launch": []},
    {"topics": {"t": {"name": "/t", "type": "Float32", "qos": {"depth": 1.5}}}},
    {"events": {"e": {"when": "", "do": "a.b"}}},
    {"events": {"e": {"when": {"all": []}, "do": [{"action": "log"}]}}},
    {"events": {"e": {"when": "a", "do": [{"action": "publish_message", "topic": 3}]}}},
    {"events": {"e": {"when": "a", "do": [{"action": "x.y", "args": [], "k": 1}]}}},
    {"events": {"e": {"when": "a", "do": [{"action": "plugin", "anything": 1}]}}},
    {"events": {"e": {"when": "a", "do": {"action": 5}}}},
])
def test_fast_validator_agrees_on_mutations(mutation: dict) -> None:
    data = {"version": 1, "name": "x", "components": {"a": {"type": "demo.battery"}}}
    data.update(mutation)
    slow = jsonschema.Draft202012Validator(system_schema())

    def key(e: jsonschema.ValidationError) -> tuple:
        return tuple(map(str, e.absolute_path)), e.validator, e.message

    fast = sorted(map(key, fast_validator().iter_errors(data)))
    assert fast == sorted(map(key, slow.iter_errors(data)))


def _paths(node: object, prefix: tuple = ()) -> list[tuple]:
    out = [prefix]
    if isinstance(node, dict):
        for k, v in node.items():
            out += _paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            out += _paths(v, prefix + (i,))
    return out


def _replace(node: object, path: tuple, value: object) -> object:
    if not path:
        return value
    head, rest = path[0], path[1:]
    if isinstance(node, dict):
        return {**node, head: _replace(node[head], rest, value)}
    copy = list(node)  # type: ignore[arg-type]
    copy[head] = _replace(copy[head], rest, value)
    return copy


def _base_documents() -> list[object]:
    import yaml

    root = ROOT / "examples" / "systems"
    return [yaml.safe_load((root / n).read_text()) for n in
            ("battery_patrol.yaml", "threshold_alerts.yaml", "self_healing.yaml")]


_BASES = _base_documents()


def _json_values():  # noqa: ANN202
    from hypothesis import strategies as st

    leaves = st.one_of(st.none(), st.booleans(), st.integers(-3, 3), st.floats(-2, 2),
                       st.sampled_from(["", "log", "driver.halt", "x", "/t", "Float32",
                                        "threads", "1a", "a.b < 1", "restart"]))
    return st.recursive(leaves, lambda kids: st.one_of(
        st.lists(kids, max_size=3),
        st.dictionaries(st.sampled_from(["action", "msg", "topic", "do", "when", "type",
                                         "name", "all", "field", "x", "component"]), kids,
                        max_size=3)), max_leaves=6)


def test_fast_validator_agrees_on_random_perturbations() -> None:
    from hypothesis import given, settings
    from hypothesis import strategies as st

    slow = jsonschema.Draft202012Validator(system_schema())

    def key(e: jsonschema.ValidationError) -> tuple:
        return tuple(map(str, e.absolute_path)), e.validator, e.message

    @settings(max_examples=200, deadline=None)
    @given(st.integers(0, len(_BASES) - 1), st.data())
    def check(which: int, data: st.DataObject) -> None:
        doc = _BASES[which]
        for _ in range(data.draw(st.integers(1, 3))):
            path = data.draw(st.sampled_from(_paths(doc)))
            doc = _replace(doc, path, data.draw(_json_values()))
        assert sorted(map(key, fast_validator().iter_errors(doc))) == sorted(
            map(key, slow.iter_errors(doc)))

    check()
