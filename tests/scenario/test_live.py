"""``--live``: the same scenarios against the real system (real rclpy, DDS, components),
with the same verdicts as offline."""

from __future__ import annotations

from pathlib import Path

import pytest
from sugarcoat.cli.app import build_app
from typer.testing import CliRunner

from sugarcoat.scenario import load_scenario, run_loaded
from sugarcoat.scenario.live import action_call_name
from sugarcoat.scenario.report import render_text

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "examples" / "scenarios"
LIVE = [f for f in sorted(SCENARIOS.glob("*.scenario.yaml"))
        if not any(s.status is not None for s in load_scenario(f).scenario.steps)]

pytestmark = [pytest.mark.ros, pytest.mark.slow]


def test_trace_action_names_map_to_the_offline_names() -> None:
    assert action_call_name("driver.halt") == "driver.halt"
    assert action_call_name("restart(driver)") == "driver.restart"
    assert action_call_name("stop(driver)") == "driver.stop"
    assert action_call_name("update_parameter(driver.speed)") == "driver.set_param"
    assert action_call_name("update_parameters(driver)") == "driver.set_params"
    assert action_call_name("trigger_service(/reset)") == "/reset"
    assert action_call_name("log") is None
    assert action_call_name("publish_message") is None


@pytest.mark.parametrize("path", LIVE, ids=lambda p: p.name)
def test_offline_and_live_agree_on_the_examples(path: Path) -> None:
    loaded = load_scenario(path)
    offline = run_loaded(loaded)
    live = run_loaded(load_scenario(path), live=True)
    assert live.mode == "live"
    assert [(c.expectation.describe(), c.ok) for c in live.checks] == \
        [(c.expectation.describe(), c.ok) for c in offline.checks], render_text([live])
    assert offline.ok and live.ok, render_text([offline, live])


def test_live_sees_a_failure_too_and_reports_it_the_same_way(tmp_path: Path) -> None:
    # failing.yaml wants low_battery exactly twice. Live, the real battery keeps draining:
    # when bring-up is slow (a loaded machine) its own level crosses 20 % inside the 3 s
    # and low_battery fires a second time, so that one check would pass live only. Three
    # times can happen in neither mode (the drain is monotonic: two crossings at most).
    text = (ROOT / "tests" / "scenario" / "data" / "failing.yaml").read_text()
    assert "{event: low_battery, times: 2}" in text
    path = tmp_path / "failing.yaml"
    path.write_text(text.replace("{event: low_battery, times: 2}",
                                 "{event: low_battery, times: 3}").replace(
        "../../../examples/systems/", f"{ROOT}/examples/systems/"))
    offline = run_loaded(load_scenario(path))
    live = run_loaded(load_scenario(path), live=True)
    assert [c.ok for c in live.checks] == [c.ok for c in offline.checks]
    text = render_text([live])
    assert "FAIL failing (" in text and "[live, 3 s in real time]" in text
    assert "low_battery fired at t=1.0" in text  # the real firing, ms after the publish


def test_cli_live_and_status_steps_refused() -> None:
    app = build_app()
    res = CliRunner().invoke(app, ["test", "--live",
                                   str(SCENARIOS / "battery_patrol_toml.scenario.yaml")])
    assert res.exit_code == 0, res.output
    assert "PASS battery_patrol_toml" in res.stdout and "[live, " in res.stdout
    res = CliRunner().invoke(app, ["test", "--live",
                                   str(SCENARIOS / "self_healing.scenario.yaml")])
    assert res.exit_code == 2
    assert "status steps run offline only" in res.stderr


def test_processes_mode_reads_the_component_processes_traces() -> None:
    """``recovered`` is hosted by the driver: in processes mode it fires in the driver's
    own process, and its record reaches the scenario through the trace file."""
    loaded = load_scenario(SCENARIOS / "battery_patrol.scenario.yaml")
    from sugarcoat.scenario.live import run_live
    from sugarcoat.scenario.runner import check_all

    final, steps = run_live(loaded, mode="processes")
    owners = {f.event: f.owner for f in final.firings}
    assert owners["recovered"] == "driver", final.firings
    assert "monitor" in owners["low_battery"]  # the launcher's Monitor
    checks = check_all(loaded, final, steps, loaded.scenario.live.tolerance)
    assert [c for c in checks if not c.ok] == []


def test_discovery_waits_for_every_subscription_the_system_makes() -> None:
    from sugarcoat.scenario.live import _expected_subscriptions
    from sugarcoat.system.build import make_plan

    loaded = load_scenario(SCENARIOS / "battery_patrol.scenario.yaml")
    model = loaded.system
    counts = _expected_subscriptions(model, make_plan(model), {"/alerts"})
    # /battery_level: the driver's input, the Monitor's watcher (low_battery), the
    # driver's watcher (recovered); /alerts: the driver's watcher and our own subscription
    assert counts == {"/battery_level": 3, "/alerts": 2}
