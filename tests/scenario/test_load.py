"""Scenario files: located errors (FILE:LINE:COL, path, hint) like system files."""

from __future__ import annotations

from pathlib import Path

import pytest

from sugarcoat.scenario import ScenarioError, load_scenario
from sugarcoat.system.load import UnreadableFileError

DATA = Path(__file__).parent / "data"
EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _diags(path: Path, system: str | None = None) -> list[str]:
    with pytest.raises(ScenarioError) as info:
        load_scenario(path, system)
    return [d.to_text() for d in info.value.diagnostics]


def test_schema_errors_are_located_with_hints() -> None:
    diags = _diags(DATA / "invalid.yaml")
    text = "\n".join(diags)
    assert f"{DATA / 'invalid.yaml'}:6:50: error: the string 'broken' is not one of" in text
    assert "@ steps[3].status.level" in text


def test_reference_errors_are_located_with_did_you_mean(tmp_path: Path) -> None:
    src = (DATA / "invalid.yaml").read_text().replace("broken", "component_fail")
    f = tmp_path / "s.yaml"
    f.write_text(src.replace("../../../examples", str(EXAMPLES)))
    text = "\n".join(_diags(f))
    assert f"{f}:3:32: error: unknown topic 'batery' @ steps[0].publish.topic" in text
    assert "hint: did you mean 'battery'?" in text
    assert f"{f}:4:46: error: not a Float32 message: unknown field 'dat'" in text
    assert f"{f}:5:31: error: unknown event 'low_batery' @ steps[2].expect.event" in text
    assert "component 'driver' has no action 'hallt' @ expect[0].action" in text
    assert "hint: did you mean 'halt'?" in text
    assert "an expectation has exactly one of event, action, published, log (got event, log)" \
        in text


def test_a_step_needs_exactly_one_kind_and_a_time_inside_the_run(tmp_path: Path) -> None:
    f = tmp_path / "s.yaml"
    f.write_text(f"system: {EXAMPLES}/systems/battery_patrol.yaml\nduration: 2\nsteps:\n"
                 "  - {at: 5.0, publish: {topic: battery}, status: {component: driver, "
                 "level: healthy}}\n")
    text = "\n".join(_diags(f))
    assert "a step has exactly one of publish, status, expect (got publish, status)" in text
    assert "step at 5 s is after the end of the scenario (2 s)" in text


def test_an_invalid_system_reports_the_system_files_errors(tmp_path: Path) -> None:
    system = tmp_path / "sys.yaml"
    system.write_text("version: 1\nname: x\ncomponents: {}\n")
    f = tmp_path / "s.yaml"
    f.write_text("system: sys.yaml\nsteps: []\n")
    with pytest.raises(ScenarioError) as info:
        load_scenario(f)
    assert info.value.message.startswith("invalid system file")
    assert all(str(system) == d.file for d in info.value.diagnostics)


def test_missing_files_are_unreadable(tmp_path: Path) -> None:
    with pytest.raises(UnreadableFileError):
        load_scenario(tmp_path / "nope.scenario.yaml")
    f = tmp_path / "s.yaml"
    f.write_text("system: missing.yaml\n")
    text = "\n".join(_diags(f))
    assert f"{f}:1:9: error: no such file" in text


def test_system_on_the_command_line_wins(tmp_path: Path) -> None:
    f = tmp_path / "s.yaml"
    f.write_text("steps: [{at: 0, publish: {topic: battery, msg: {data: 1.0}}}]\n")
    assert "no system file" in "\n".join(_diags(f))
    loaded = load_scenario(f, EXAMPLES / "systems" / "battery_patrol.yaml")
    assert loaded.system.name == "battery_patrol"
    assert loaded.scenario.end_time() == 1.0


def test_importing_the_scenario_package_does_not_import_rclpy() -> None:
    import subprocess
    import sys

    code = ("import sys, sugarcoat.scenario, sugarcoat.scenario.load, "
            "sugarcoat.scenario.report; print('rclpy' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, timeout=60)
    assert out.stdout.strip() == "False"


def test_results_name_existing_component_actions(tmp_path: Path) -> None:
    f = tmp_path / "s.yaml"
    f.write_text(f"system: {EXAMPLES}/systems/self_healing.yaml\n"
                 "results: {flaky.fx: false, flaky.restart: []}\n")
    text = "\n".join(_diags(f))
    assert "component 'flaky' has no action 'fx' @ results.flaky.fx" in text
    assert "hint: did you mean 'fix'?" in text
    assert "an empty list of results @ results.flaky.restart" in text


def test_repeats_are_bounded(tmp_path: Path) -> None:
    f = tmp_path / "s.yaml"
    f.write_text(f"system: {EXAMPLES}/systems/battery_patrol.yaml\nduration: 86400\n"
                 "steps:\n  - {at: 0, publish: {topic: battery, msg: {data: 1.0}, "
                 "every: 0.001}}\n")
    text = "\n".join(_diags(f))
    assert f"{f}:4:64: error: more than 1000000 messages in this scenario" in text
