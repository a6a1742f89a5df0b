"""A component's ``node`` (its ROS node: name and namespace) in the model and validation."""

from __future__ import annotations

from pathlib import Path

from sugarcoat.system.validate import validate_file


def _write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


PART = """version: 1
topics:
  level: {name: level, type: Float32}
components:
  battery: {type: demo.battery, outputs: [level]}
"""


def test_an_include_puts_the_node_under_its_namespace(tmp_path: Path) -> None:
    _write(tmp_path, "part.yaml", PART)
    inner = _write(tmp_path, "mid.yaml", "version: 1\ninclude:\n"
                   "  - {file: part.yaml, namespace: x}\n")
    assert inner.exists()
    main = _write(tmp_path, "main.yaml", "version: 1\nname: n\nlaunch: {namespace: /robot}\n"
                  "include:\n  - {file: mid.yaml, namespace: front}\n"
                  "  - {file: part.yaml, namespace: rear}\n")
    result = validate_file(main)
    assert result.errors == [], result.errors
    comps = result.model.components
    assert {k: c.node for k, c in comps.items()} == {"front_x_battery": "front/x/battery",
                                                     "rear_battery": "rear/battery"}
    addr = comps["front_x_battery"].address(result.model.launch.namespace)
    assert (addr.namespace, addr.name, addr.fqn) == ("/robot/front/x", "battery",
                                                     "/robot/front/x/battery")
    assert addr.qualified("/robot") == "front.x.battery"


def test_a_flat_file_may_name_a_components_node(tmp_path: Path) -> None:
    main = _write(tmp_path, "main.yaml", "version: 1\nname: n\ncomponents:\n"
                  "  b: {type: demo.battery, node: pack/battery}\n")
    result = validate_file(main)
    assert result.errors == []
    assert result.model.components["b"].address().fqn == "/pack/battery"


def test_two_components_with_one_node_are_an_error(tmp_path: Path) -> None:
    _write(tmp_path, "part.yaml", PART)
    main = _write(tmp_path, "main.yaml", "version: 1\nname: n\n"
                  "include:\n  - {file: part.yaml, namespace: front}\n"
                  "components:\n  other: {type: demo.battery, node: front/battery}\n")
    errors = validate_file(main).errors
    assert [(e.line, e.path) for e in errors] == [(6, "components.other.node")], errors
    assert "both the ROS node 'front/battery'" in errors[0].message
    assert "namespace" in (errors[0].hint or "")


def test_a_bad_node_is_a_located_schema_error(tmp_path: Path) -> None:
    main = _write(tmp_path, "main.yaml", "version: 1\nname: n\ncomponents:\n"
                  "  b: {type: demo.battery, node: /abs/battery}\n")
    errors = validate_file(main).errors
    assert len(errors) == 1 and errors[0].path == "components.b.node", errors
    assert errors[0].line == 4


def test_a_fallback_names_another_namespaced_component_by_its_node(tmp_path: Path) -> None:
    from sugarcoat.system.build import _fallbacks_dict

    _write(tmp_path, "part.yaml", PART + "  flaky:\n    type: demo.flaky\n    fallbacks:\n"
           "      on_component_fail: {do: [{action: restart, component: battery}]}\n")
    main = _write(tmp_path, "main.yaml", "version: 1\nname: n\n"
                  "include:\n  - {file: part.yaml, namespace: front}\n")
    model = validate_file(main).model
    nodes = {k: c.address().fqn for k, c in model.components.items() if c.node}
    fbs = _fallbacks_dict(model.components["front_flaky"], {}, nodes)
    # run in the component's process, a relative name would resolve under /front
    assert fbs["on_component_fail"]["do"] == [{"action": "restart",
                                               "component": "/front/battery"}]
