"""Expansion: arguments, substitutions and includes (beyond the table-driven cases).

The same system through the expanded view (``sugar config``'s data) and back gives an
equal model, in YAML, TOML and JSON; the expansion is bounded (include depth and count,
substituted characters); names and ROS names are qualified as documented.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from sugarcoat.system.expand import MAX_INCLUDE_DEPTH, MAX_INCLUDES
from sugarcoat.system.expanded import dump, expanded_data
from sugarcoat.system.substitute import (
    MAX_RESULT_CHARS,
    SubstitutionError,
    map_back,
    substitute,
)
from sugarcoat.system.validate import validate_file, validate_text
from tests.system.fakes import fake_registry

ROOT = Path(__file__).resolve().parents[2]
CASES = ROOT / "tests" / "system" / "cases"
REGISTRY = fake_registry()
ROUNDTRIP = [
    (CASES / "valid-include-twice" / "main.yaml", {"rear_start": "60"}),
    (CASES / "valid-args-substitutions.yaml", {"speed": "1.5"}),
    (CASES / "valid-args.toml", {"start": "80"}),
    (CASES / "valid-include-toml" / "main.toml", {"left_start": "42"}),
    (ROOT / "examples" / "systems" / "two_batteries.yaml", {"threshold": "30"}),
    (ROOT / "examples" / "systems" / "battery_patrol.yaml", {}),
    (ROOT / "examples" / "systems" / "odometry_geofence.toml", {}),
]


def _model(path: Path, args: dict[str, str], env: dict[str, str] | None = None):  # noqa: ANN202
    result = validate_file(path, REGISTRY, args=args, env=env or {"ROBOT": "r2"})
    assert result.errors == [], "\n".join(d.to_text() for d in result.errors)
    return result


@pytest.mark.parametrize("fmt", ["yaml", "toml", "json"])
@pytest.mark.parametrize(("path", "args"), ROUNDTRIP, ids=lambda v: getattr(v, "name", ""))
def test_the_expanded_view_gives_an_equal_model(path: Path, args: dict[str, str], fmt: str,
                                                tmp_path: Path) -> None:
    first = _model(path, args)
    text = dump(expanded_data(first.expansion.doc.data, path.parent), fmt)
    assert "$(var" not in text and "include" not in text.split("name", 1)[0]
    out = tmp_path / f"expanded.{fmt}"
    out.write_text(text)
    second = _model(out, {}, env={})
    assert second.model == first.model
    assert second.warnings == [] or [d.message for d in second.warnings] == [
        d.message for d in first.warnings]
    again = dump(expanded_data(second.expansion.doc.data, tmp_path), fmt)
    assert again == text  # the expanded view of the expanded view is itself


def test_qualified_names_and_namespaced_ros_names() -> None:
    model = _model(CASES / "valid-include-twice" / "main.yaml", {}).model
    assert set(model.components) == {"driver", "front_battery", "front_watcher",
                                     "rear_battery", "rear_watcher"}
    assert model.topics["front_level"].name == "/front/battery_level"
    assert model.topics["rear_alerts"].name == "/rear/alerts"
    assert model.components["rear_battery"].config == {"initial_level": 50.0,
                                                       "drain_per_second": 1.0}
    assert model.components["front_watcher"].depends_on == ["front_battery"]
    assert model.components["rear_watcher"].config_file == str(
        CASES / "valid-include-twice" / "watcher.yaml")
    fb = model.components["rear_watcher"].fallbacks.on_any_fail.do
    assert [(a.component, a.method) for a in fb] == [("rear_watcher", "restart"),
                                                     ("rear_battery", "recharge")]
    low = model.events["rear_low"]
    assert [a.params for a in low.do][0] == {"msg": "low: ${rear_level.data}"}
    assert low.do[1].params["topic"].key == "rear_alerts"
    assert low.do[2].component == "rear_battery"
    assert model.events["both_low"].source == "front_level.data < 20 and rear_level.data < 20"


def test_relative_names_become_absolute_under_the_launch_namespace() -> None:
    text = """
version: 1
name: rel
launch: {namespace: /robot1}
topics:
  t: {name: level, type: Float32}
  p: {name: ~/private, type: Float32}
components:
  b: {type: demo.battery, outputs: [t, p, {name: raw, type: Float32}]}
events:
  e: {when: t.data < 1, do: [{action: call_service, service: reset, type: std_srvs/srv/Trigger}]}
"""
    result = validate_text(text, registry=REGISTRY)
    assert result.errors == []
    data = expanded_data(result.expansion.doc.data, ".")
    assert data["topics"]["t"]["name"] == "/robot1/level"
    assert data["topics"]["p"]["name"] == "~/private"
    assert data["components"]["b"]["outputs"][2]["name"] == "/robot1/raw"
    assert data["events"]["e"]["do"][0]["service"] == "/robot1/reset"


def test_an_escaped_substitution_stays_literal_through_the_expanded_view() -> None:
    text = ("version: 1\nname: esc\ncomponents: {b: {type: demo.battery}}\n"
            "events: {e: {when: x, do: [{action: log, msg: 'cost $$(none)'}]}}\n"
            "topics: {x: {name: /x, type: Float32}}\n")
    first = validate_text(text, registry=REGISTRY)
    assert first.model.events["e"].do[0].params["msg"] == "cost $(none)"
    again = validate_text(dump(expanded_data(first.expansion.doc.data, "."), "yaml"),
                          registry=REGISTRY)
    assert again.model == first.model


def test_toml_cannot_hold_null() -> None:
    from sugarcoat.errors import SystemFileError

    with pytest.raises(SystemFileError, match="null"):
        dump({"a": {"b": None}}, "toml")
    assert json.loads(dump({"a": None}, "json")) == {"a": None}


def test_substitution_offsets_map_back() -> None:
    value, segs = substitute("a.data < $(var t) or b.x", lambda p: 12.5)
    assert value == "a.data < 12.5 or b.x"
    assert map_back([segs], value.index("b.x")) == "a.data < $(var t) or b.x".index("b.x")
    assert map_back([segs], value.index("12.5") + 2) == 9  # inside: the $( itself
    assert substitute("$(var t)", lambda p: 3) == (3, [])


def _chain(tmp_path: Path, n: int) -> Path:
    for i in range(n):
        nxt = f"include: [{{file: f{i + 1}.yaml, namespace: n{i + 1}}}]\n" if i < n - 1 else ""
        (tmp_path / f"f{i}.yaml").write_text(
            f"version: 1\nname: f{i}\n{nxt}components: {{c{i}: {{type: demo.battery}}}}\n")
    return tmp_path / "f0.yaml"


def test_include_depth_is_bounded(tmp_path: Path) -> None:
    ok = validate_file(_chain(tmp_path, MAX_INCLUDE_DEPTH + 1), REGISTRY)
    assert ok.errors == []
    deep = validate_file(_chain(tmp_path, MAX_INCLUDE_DEPTH + 2), REGISTRY)
    assert [d.message for d in deep.errors] == [
        f"includes nested deeper than {MAX_INCLUDE_DEPTH} levels"]
    assert deep.errors[0].file.endswith(f"f{MAX_INCLUDE_DEPTH}.yaml")


def test_include_count_is_bounded(tmp_path: Path) -> None:
    # each level includes the next twice: 2 + 4 + ... + 128 instances > MAX_INCLUDES
    for i in range(7):
        inc = (f"include: [{{file: g{i + 1}.yaml, namespace: a}}, "
               f"{{file: g{i + 1}.yaml, namespace: b}}]\n")
        (tmp_path / f"g{i}.yaml").write_text(
            f"version: 1\nname: g\n{inc}components: {{c: {{type: demo.battery}}}}\n")
    (tmp_path / "g7.yaml").write_text("version: 1\ncomponents: {c: {type: demo.battery}}\n")
    result = validate_file(tmp_path / "g0.yaml", REGISTRY)
    assert [d.message for d in result.errors] == [
        f"more than {MAX_INCLUDES} includes in one system"]
    assert result.errors[0].file == str(tmp_path / "g0.yaml")


def test_substituted_text_is_bounded() -> None:
    big = "x" * 4000
    refs = " ".join(["$(var big)"] * 20)
    text = (f"version: 1\nname: big\nargs: {{big: {{default: {big}}}}}\n"
            f"components: {{b: {{type: demo.battery, config: {{log_level: '{refs}'}}}}}}\n")
    result = validate_text(text, registry=REGISTRY)
    assert [d.message for d in result.errors] == [
        f"a substituted string is longer than {MAX_RESULT_CHARS} characters"]
    msg = " ".join(["$(var big)"] * 15)
    many = "\n".join(f"  e{i}: {{when: t, do: [{{action: log, msg: '{msg}'}}]}}"
                     for i in range(300))
    text = (f"version: 1\nname: big\nargs: {{big: {{default: {big}}}}}\n"
            "topics: {t: {name: /t, type: Float32}}\n"
            f"components: {{b: {{type: demo.battery}}}}\nevents:\n{many}\n")
    result = validate_text(text, registry=REGISTRY)
    assert [d.message for d in result.errors] == [
        "substitutions produce more than 16777216 characters"]


def test_a_required_argument_given_by_the_include_and_args_from_the_library() -> None:
    path = CASES / "valid-include-twice" / "main.yaml"
    from sugarcoat.system.args import ArgUsageError

    with pytest.raises(ArgUsageError, match="did you mean 'rear_start'"):
        validate_file(path, REGISTRY, args={"rear_strt": "1"})
    with pytest.raises(ArgUsageError, match="expected a finite number"):
        validate_file(path, REGISTRY, args={"rear_start": "nan"})
    model = _model(path, {"rear_start": "12"}).model
    assert model.args["rear_start"].value == 12.0
    assert model.components["rear_battery"].config["initial_level"] == 12.0


def test_yaml_includes_toml_from_a_subfolder_with_its_own_dirname() -> None:
    case = CASES / "valid-include-mixed"
    result = _model(case / "main.yaml", {})
    comp = result.model.components["left_battery"]
    assert comp.config_file == str(case / "parts" / "pack_config.yaml")
    assert comp.config == {"initial_level": 40.0, "log_level": "info"}
    assert result.model.topics["left_level"].name == "left/level"
    data = expanded_data(result.expansion.doc.data, case)
    assert data["topics"]["left_level"]["name"] == "/robot/left/level"
    assert result.expansion.files == [str(case / "parts" / "pack.toml")]


def test_an_included_system_equals_the_same_system_written_flat(tmp_path: Path) -> None:
    (tmp_path / "part.yaml").write_text(
        "version: 1\nargs:\n  start: {type: float, default: 50.0}\n"
        "topics:\n  l: {name: /level, type: Float32}\n  a: {name: /alerts, type: String}\n"
        "components:\n  b: {type: demo.battery, outputs: [l], config: {initial_level: "
        "$(var start)}}\n  w: {type: demo.watcher, inputs: [l], outputs: [a], "
        "depends_on: [b]}\n"
        "events:\n  e: {when: 'l.data < $(var start) and not a', do: [b.recharge, "
        "{action: log, msg: 'at ${l.data}'}]}\n")
    inc = "".join(f"  - {{file: part.yaml, namespace: n{i}, args: {{start: {i}.5}}}}\n"
                  for i in range(3))
    (tmp_path / "main.yaml").write_text(f"version: 1\nname: big\ninclude:\n{inc}")
    flat = ["version: 1", "name: big", "topics:"]
    flat += [f"  n{i}_l: {{name: /n{i}/level, type: Float32}}\n"
             f"  n{i}_a: {{name: /n{i}/alerts, type: String}}" for i in range(3)]
    flat += ["components:"]
    flat += [f"  n{i}_b: {{type: demo.battery, outputs: [n{i}_l], config: {{initial_level: "
             f"{i}.5}}, node: n{i}/b}}\n  n{i}_w: {{type: demo.watcher, inputs: [n{i}_l], "
             f"outputs: [n{i}_a], depends_on: [n{i}_b], node: n{i}/w}}" for i in range(3)]
    flat += ["events:"]
    flat += [f"  n{i}_e: {{when: 'n{i}_l.data < {i}.5 and not n{i}_a', do: [n{i}_b.recharge, "
             f"{{action: log, msg: 'at ${{n{i}_l.data}}'}}]}}" for i in range(3)]
    (tmp_path / "flat.yaml").write_text("\n".join(flat) + "\n")
    included = _model(tmp_path / "main.yaml", {}).model
    assert included == _model(tmp_path / "flat.yaml", {}).model
    assert len(included.components) == 6


@given(st.text(alphabet="$() varenvdirnamex_'1{}.", max_size=60),
       st.one_of(st.integers(), st.text(max_size=5), st.booleans()))
def test_the_substitution_scanner_only_ever_refuses_cleanly(text: str, value: object) -> None:
    try:
        result, segs = substitute(text, lambda piece: value)
    except SubstitutionError as exc:
        assert 0 <= exc.offset <= len(text)
        return
    if isinstance(result, str) and segs:
        for offset in range(len(result) + 1):
            assert 0 <= map_back([segs], offset) <= len(text)
    if "$(" not in text:
        assert (result, segs) == (text, [])


def test_an_included_launch_section_is_ignored_with_a_warning() -> None:
    case = CASES / "invalid-include-stages"
    result = validate_file(case / "main.yaml", REGISTRY)
    warned = [d for d in result.warnings if "launch settings" in d.message]
    assert [(d.file, d.line, d.col) for d in warned] == [(str(case / "sensor.yaml"), 3, 1)]
