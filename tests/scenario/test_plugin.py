"""The pytest plugin collects ``*.scenario.yaml`` files and runs them as test items."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
pytest_plugins = ["pytester"]


def _copy(pytester: pytest.Pytester, name: str, target: str) -> None:
    src = (ROOT / "examples" / "scenarios" / name).read_text()
    system = ROOT / "examples" / "systems"
    src = src.replace("system: ../systems/", f"system: {system}/")
    (pytester.path / target).write_text(src)


def test_a_directory_of_scenarios_is_collected_and_run(pytester: pytest.Pytester) -> None:
    _copy(pytester, "battery_patrol.scenario.yaml", "a.scenario.yaml")
    _copy(pytester, "threshold_alerts_for.scenario.yaml", "b.scenario.yaml")
    failing = (ROOT / "tests" / "scenario" / "data" / "failing.yaml").read_text()
    (pytester.path / "c.scenario.yaml").write_text(failing.replace(
        "../../../examples/systems/", f"{ROOT}/examples/systems/"))
    (pytester.path / "not_a_scenario.yaml").write_text("x: 1\n")
    (pytester.path / "test_plain.py").write_text("def test_ok():\n    assert True\n")
    result = pytester.runpytest("-p", "no:cacheprovider", "-v")
    result.assert_outcomes(passed=3, failed=1)
    result.stdout.fnmatch_lines([
        "*a.scenario.yaml::a PASSED*",
        "*b.scenario.yaml::b PASSED*",
        "*c.scenario.yaml::c FAILED*",
    ])
    result.stdout.fnmatch_lines(["*expected: event low_battery, 2 time(s)*",
                                 "*low_battery fired at t=1.000*"])


def test_an_invalid_scenario_fails_with_its_located_errors(pytester: pytest.Pytester) -> None:
    bad = pytester.path / "bad.scenario.yaml"
    shutil.copy(ROOT / "tests" / "scenario" / "data" / "invalid.yaml", bad)
    bad.write_text(bad.read_text().replace("../../../examples/systems/",
                                           f"{ROOT}/examples/systems/"))
    result = pytester.runpytest("-p", "no:cacheprovider")
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines(["*bad.scenario.yaml:6:50: error: *steps?3?.status.level*"])
