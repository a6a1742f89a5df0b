"""Offline runs: the examples' scenarios pass, and each event option is pinned down.

Every option test mutates the one option in a copy of the example system and checks that
the example's scenario then fails: the scenarios would catch a change of the semantics.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
import yaml

from sugarcoat.scenario import load_scenario, run_loaded, run_scenario
from sugarcoat.scenario.offline import OfflineRun
from sugarcoat.scenario.report import render_text

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "examples" / "scenarios"
SYSTEMS = ROOT / "examples" / "systems"
EXAMPLES = sorted(SCENARIOS.glob("*.scenario.yaml"))


def test_every_example_system_has_a_scenario() -> None:
    used = {Path(load_scenario(f).scenario.system_path).stem for f in EXAMPLES}
    systems = {p.stem for p in SYSTEMS.glob("*.*")}
    assert systems <= used, f"example systems without a scenario: {sorted(systems - used)}"


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_the_toml_spelling_of_a_system_passes_the_same_scenarios(path: Path) -> None:
    system = Path(load_scenario(path).scenario.system_path)
    twin = system.with_suffix(".toml")
    if system.suffix == ".toml" or not twin.exists():
        pytest.skip("no TOML twin")
    result = run_scenario(path, system=str(twin))
    assert result.ok, render_text([result])


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_example_scenarios_pass_offline(path: Path) -> None:
    result = run_scenario(path)
    assert result.ok, render_text([result])
    assert result.checks and all(c.ok for c in result.checks)
    assert result.mode == "offline"


def _mutated(tmp_path: Path, system: str, event: str, option: str, value: Any) -> Path:
    data = yaml.safe_load((SYSTEMS / system).read_text())
    assert option in data["events"][event] or value not in (None, False, 0)
    if value is None:
        data["events"][event].pop(option)
    else:
        data["events"][event][option] = value
    out = tmp_path / system
    out.write_text(yaml.safe_dump(data))
    return out


@pytest.mark.parametrize(("scenario", "system", "event", "option", "value"), [
    ("battery_patrol_on_change", "battery_patrol.yaml", "low_battery", "on_change", False),
    ("self_healing", "self_healing.yaml", "flaky_alive", "handle_once", False),
    ("threshold_alerts", "threshold_alerts.yaml", "alert_raised", "keep_event_delay", 0.0),
    ("threshold_alerts", "threshold_alerts.yaml", "alert_raised", "keep_event_delay", 1.0),
    ("threshold_alerts_for", "threshold_alerts.yaml", "still_low", "for", 0.0),
    ("threshold_alerts_for", "threshold_alerts.yaml", "still_low", "for", 1.2),
    ("threshold_alerts_for", "threshold_alerts.yaml", "still_low", "for", 0.5),
])
def test_each_event_option_is_pinned_by_a_scenario(tmp_path: Path, scenario: str, system: str,
                                                   event: str, option: str, value: Any) -> None:
    path = SCENARIOS / f"{scenario}.scenario.yaml"
    assert run_scenario(path).ok
    changed = run_scenario(path, system=str(_mutated(tmp_path, system, event, option, value)))
    assert not changed.ok, f"{scenario} does not notice {event}.{option} = {value}"
    assert any(c.expectation.kind == "event" and c.expectation.event == event
               for c in changed.failures)


def test_a_failing_scenario_reports_what_fired_instead_with_times_and_values() -> None:
    result = run_scenario(ROOT / "tests" / "scenario" / "data" / "failing.yaml")
    assert not result.ok
    text = render_text([result])
    lines = text.splitlines()
    assert lines[0].startswith("FAIL failing (")
    assert "[offline, 3 s simulated]" in lines[0]
    expected = """\
  at t=0.500 (steps[1].expect):
    expected: event low_battery, at least once
    got: 0 match(es) by t=0.500 (wanted at least once)
      low_battery never fired; fired: nothing
  at t=3.000 (expect[0]):
    expected: event low_battery, 2 time(s)
    got: 1 match(es) by t=3.000 (wanted exactly 2)
      low_battery fired at t=1.000 values={'/battery_level.data': 19.0}
  at t=3.000 (expect[1]):
    expected: action driver.resume, at least once
    got: 0 match(es) by t=3.000 (wanted at least once)
      driver.resume never called; called: driver.halt at t=1.000
  at t=3.000 (expect[2]):
    expected: published on alerts {'data': 'battery empty'}, at least once
    got: 0 match(es) by t=3.000 (wanted at least once)
      published on /alerts at t=1.000: {'data': 'battery low'}
0 passed, 1 failed"""
    assert "\n".join(lines[1:]) == expected
    assert [c.ok for c in result.checks] == [False, False, False, False, True]


def test_chained_publish_and_live_values_go_through_the_real_actions() -> None:
    """publish_message's message reaches the system's own topics (recovered reads
    ``not alerts``: a fresh alert blocks it), and ``${battery.data}`` is resolved by the
    Action's live values."""
    run = OfflineRun(load_scenario(SCENARIOS / "battery_patrol.scenario.yaml"))
    obs = run.run()
    assert [(m.topic, m.time, m.msg) for m in obs.messages] == [
        ("/alerts", 1.0, {"data": "battery low"})]
    owners = {f.event: f.owner for f in obs.firings}
    assert owners == {"low_battery": "monitor", "recovered": "driver"}  # sugar run's split
    assert [c.name for c in obs.calls] == ["driver.halt", "driver.resume"]
    assert any(g.text == "battery at 19.0" for g in obs.logs)
    assert not obs.errors


def test_a_fresh_alert_blocks_recovered_in_the_same_instant(tmp_path: Path) -> None:
    f = tmp_path / "s.yaml"
    f.write_text(f"""system: {SYSTEMS}/battery_patrol.yaml
steps:
  - {{at: 0.0, publish: {{topic: alerts, msg: {{data: "x"}}}}}}
  - {{at: 0.1, publish: {{topic: battery, msg: {{data: 90.0}}}}}}
  - {{at: 2.0, publish: {{topic: battery, msg: {{data: 10.0}}}}}}
  - {{at: 2.1, publish: {{topic: battery, msg: {{data: 90.0}}}}}}
expect:
  - {{event: recovered, times: 1}}
  - {{event: low_battery, times: 1}}
""")
    result = run_scenario(f)
    assert not result.ok
    fired = [c for c in result.checks if c.expectation.event == "recovered"][0]
    # at 0.1 the given alert is fresh; at 2.1 the one low_battery published at 2.0 is
    assert fired.count == 0


def test_timed_publish_message_runs_on_the_virtual_clock(tmp_path: Path) -> None:
    system = tmp_path / "sys.yaml"
    system.write_text("""version: 1
name: timed
topics:
  level: {name: /level, type: Float32}
  beat: {name: /beat, type: String}
components:
  battery: {type: demo.battery, outputs: [level]}
events:
  low:
    when: level.data < 10.0
    on_change: true
    do:
      - {action: publish_message, topic: beat, msg: {data: "b"}, rate: 2.0, duration: 2.0}
  beat_seen:
    when: beat
    do: {action: log, msg: "beat ${beat.data}"}
""")
    f = tmp_path / "s.yaml"
    f.write_text("system: sys.yaml\nduration: 10\nsteps:\n"
                 "  - {at: 1.0, publish: {topic: level, msg: {data: 5.0}}}\n"
                 "expect:\n  - {published: {topic: beat}, times: 4}\n"
                 "  - {event: beat_seen, times: 4}\n")
    result = run_scenario(f)
    assert result.ok, render_text([result])
    run = OfflineRun(load_scenario(f))
    obs = run.run()
    # once at once, then at 2 Hz until the 2 s period ends (the tick at its end publishes not)
    assert [m.time for m in obs.messages] == [1.0, 1.5, 2.0, 2.5]


def test_runs_are_deterministic() -> None:
    a = run_loaded(load_scenario(SCENARIOS / "threshold_alerts_for.scenario.yaml"))
    b = run_loaded(load_scenario(SCENARIOS / "threshold_alerts_for.scenario.yaml"))
    assert [c.to_dict() for c in a.checks] == [c.to_dict() for c in b.checks]


@pytest.mark.parametrize("change", [
    {"max_retries": 1},
    {"do": ["restart", "fix"]},
])
def test_the_self_healing_scenario_pins_the_fallbacks(tmp_path: Path, change: dict) -> None:
    """The real FallbackRunner runs offline: retries and order are what the file says."""
    data = yaml.safe_load((SYSTEMS / "self_healing.yaml").read_text())
    data["components"]["flaky"]["fallbacks"]["on_component_fail"].update(change)
    out = tmp_path / "self_healing.yaml"
    out.write_text(yaml.safe_dump(data))
    path = SCENARIOS / "self_healing.scenario.yaml"
    assert run_scenario(path).ok
    changed = run_scenario(path, system=str(out))
    assert not changed.ok
    assert any(c.expectation.kind == "action" for c in changed.failures)
