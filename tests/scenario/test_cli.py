"""``sugar test``: one line per scenario, diffs, exit codes 0/1/2, JUnit and JSON."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from pathlib import Path

from sugarcoat.cli.app import build_app
from typer.testing import CliRunner

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "examples" / "scenarios"
DATA = Path(__file__).parent / "data"
runner = CliRunner()


def _sugar(*args: str):
    return runner.invoke(build_app(), ["test", *args])


def test_a_directory_of_passing_scenarios_exits_0_one_line_each() -> None:
    res = _sugar(str(SCENARIOS))
    assert res.exit_code == 0, res.output
    lines = res.stdout.strip().splitlines()
    n = len(list(SCENARIOS.glob("*.scenario.yaml")))
    assert len(lines) == n + 1
    assert all(line.startswith("PASS ") and " s [offline, " in line for line in lines[:-1])
    assert lines[-1] == f"{n} passed, 0 failed"


def test_a_failure_exits_1_with_the_diff() -> None:
    res = _sugar(str(SCENARIOS / "battery_patrol.scenario.yaml"), str(DATA / "failing.yaml"))
    assert res.exit_code == 1
    assert res.stdout.startswith("PASS battery_patrol ")
    assert "\nFAIL failing (" in res.stdout
    assert "    expected: event low_battery, 2 time(s)\n" in res.stdout
    assert "      low_battery fired at t=1.000 values={'/battery_level.data': 19.0}" \
        in res.stdout
    assert res.stdout.rstrip().endswith("1 passed, 1 failed")


def test_an_invalid_scenario_exits_2_with_located_errors() -> None:
    res = _sugar(str(DATA / "invalid.yaml"))
    assert res.exit_code == 2
    assert f"{DATA / 'invalid.yaml'}:6:50: error: " in res.stderr
    assert "Traceback" not in res.output


def test_a_missing_file_exits_2() -> None:
    res = _sugar("/nonexistent/x.scenario.yaml")
    assert res.exit_code == 2
    assert "error: no such file" in res.stderr


def test_junit_report_has_one_testcase_per_scenario(tmp_path: Path) -> None:
    out = tmp_path / "report.xml"
    res = _sugar(str(SCENARIOS / "battery_patrol.scenario.yaml"), str(DATA / "failing.yaml"),
                 "--format", "junit", "-o", str(out))
    assert res.exit_code == 1
    suite = ET.parse(out).getroot()
    assert suite.tag == "testsuite" and suite.get("tests") == "2"
    assert suite.get("failures") == "1"
    cases = {c.get("name"): c for c in suite.iter("testcase")}
    assert set(cases) == {"battery_patrol", "failing"}
    assert cases["battery_patrol"].find("failure") is None
    failure = cases["failing"].find("failure")
    assert failure is not None
    assert "low_battery fired at t=1.000" in (failure.text or "")


def test_junit_to_stdout_and_invalid_scenarios_as_errors() -> None:
    res = _sugar(str(SCENARIOS / "self_healing.scenario.yaml"), str(DATA / "invalid.yaml"),
                 "--format", "junit")
    assert res.exit_code == 2
    suite = ET.fromstring(res.stdout)
    assert suite.get("errors") == "1" and suite.get("tests") == "2"


def test_json_report() -> None:
    res = _sugar(str(DATA / "failing.yaml"), "--format", "json")
    assert res.exit_code == 1
    data = json.loads(res.stdout)
    assert data["passed"] == 0 and data["failed"] == 1
    (sc,) = data["scenarios"]
    assert sc["name"] == "failing" and sc["mode"] == "offline" and sc["duration"] == 3.0
    failed = [c for c in sc["checks"] if not c["ok"]]
    assert failed[0]["path"] == "steps[1].expect" and failed[0]["at"] == 0.5


def test_system_option_overrides_the_scenarios_system(tmp_path: Path) -> None:
    f = tmp_path / "s.scenario.yaml"
    f.write_text("steps: [{at: 0, publish: {topic: battery, msg: {data: 5.0}}}]\n"
                 "expect: [{action: driver.halt}]\n")
    assert _sugar(str(f)).exit_code == 2
    res = _sugar(str(f), "--system", str(ROOT / "examples" / "systems" / "battery_patrol.yaml"))
    assert res.exit_code == 0, res.output
