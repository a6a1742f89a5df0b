"""No input crashes the validator: mutated texts and random data give diagnostics."""

from __future__ import annotations

from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sugarcoat.system.validate import validate_text
from tests.system.fakes import fake_registry

ROOT = Path(__file__).resolve().parents[2]
YAML = (ROOT / "examples" / "systems" / "battery_patrol.yaml").read_text()
TOML = (ROOT / "examples" / "systems" / "battery_patrol.toml").read_text()
REGISTRY = fake_registry()


def _check(text: str, fmt: str) -> None:
    result = validate_text(text, f"f.{fmt}", fmt, registry=REGISTRY)
    for d in result.diagnostics:
        assert d.line >= 0 and d.col >= 0 and d.message
    if result.model is None:
        assert result.errors


_edits = st.lists(st.tuples(st.integers(0, 10_000), st.integers(0, 5),
                            st.text(alphabet=st.sampled_from(list(" :-[]{}#,\"'\n\t.=<>&*!|x1"
                                                                  )), max_size=4)),
                  min_size=1, max_size=6)


def _mutate(text: str, edits: list[tuple[int, int, str]]) -> str:
    for pos, cut, insert in edits:
        pos %= max(len(text), 1)
        text = text[:pos] + insert + text[pos + cut:]
    return text


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_edits)
def test_mutated_yaml_never_crashes(edits: list[tuple[int, int, str]]) -> None:
    _check(_mutate(YAML, edits), "yaml")


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_edits)
def test_mutated_toml_never_crashes(edits: list[tuple[int, int, str]]) -> None:
    _check(_mutate(TOML, edits), "toml")


_json = st.recursive(
    st.one_of(st.none(), st.booleans(), st.integers(), st.floats(allow_nan=False),
              st.text(max_size=8)),
    lambda kids: st.one_of(st.lists(kids, max_size=4),
                           st.dictionaries(st.sampled_from(
                               ["version", "name", "components", "events", "topics", "type",
                                "when", "do", "action", "inputs", "config", "fallbacks",
                                "on_any_fail", "depends_on", "launch", "x"]), kids,
                               max_size=5)),
    max_leaves=25)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_json)
def test_random_structures_never_crash(data: object) -> None:
    import json

    _check(json.dumps(data), "yaml")  # JSON is YAML


def test_config_file_is_merged_and_checked(tmp_path: Path) -> None:
    (tmp_path / "driver.yaml").write_text("/**:\n  loop_rate: 5.0\ndriver:\n  speed: 9.0\n")
    text = ("version: 1\nname: t\ncomponents:\n  driver:\n    type: demo.driver\n"
            "    config_file: driver.yaml\n")
    bad = validate_text(text, "t.yaml", registry=REGISTRY, base_dir=tmp_path)
    assert [(d.line, d.col, d.path) for d in bad.errors] == [
        (6, 18, "components.driver.config.speed")]
    good = validate_text(text + "    config: {speed: 1.0}\n", "t.yaml", registry=REGISTRY,
                         base_dir=tmp_path)
    assert good.errors == [] and good.model.components["driver"].config_file == "driver.yaml"
    (tmp_path / "driver.yaml").write_text("a: [\n")
    broken = validate_text(text, "t.yaml", registry=REGISTRY, base_dir=tmp_path)
    assert broken.errors and "cannot read config file" in broken.errors[0].message


def test_name_patterns_run_in_linear_time() -> None:
    import time

    for field, value in [("namespace", "a" * 50_000 + "!"), ("namespace", "/a" * 25_000 + "!")]:
        text = f"version: 1\nname: t\nlaunch: {{{field}: '{value}'}}\n" \
               "components: {b: {type: demo.battery}}\n"
        start = time.perf_counter()
        result = validate_text(text, "t.yaml", registry=REGISTRY)
        assert time.perf_counter() - start < 1.0
        assert [d.path for d in result.errors] == ["launch.namespace"]
    long_topic = "/a" * 25_000 + "!"
    text = ("version: 1\nname: t\ntopics: {x: {name: '" + long_topic + "', type: Float32}}\n"
            "components: {b: {type: demo.battery}}\n")
    start = time.perf_counter()
    assert validate_text(text, "t.yaml", registry=REGISTRY).errors
    assert time.perf_counter() - start < 1.0
