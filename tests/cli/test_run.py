"""`sugar run`: plan (--dry-run), --only, bad input, exit codes; one real bring-up in-process.

The real subprocess runs of every example live in tests/examples/test_examples_run.py.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

from sugarcoat.cli.app import app
from typer.testing import CliRunner

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples" / "systems"
runner = CliRunner()


def test_dry_run_prints_waves_processes_and_event_owners() -> None:
    result = runner.invoke(app, ["run", str(EXAMPLES / "battery_patrol.yaml"), "--dry-run",
                                 "--format", "json"])
    assert result.exit_code == 0, result.output
    plan = json.loads(result.stdout)
    assert plan["waves"] == [["battery"], ["driver"]]  # driver depends_on battery
    owners = {e["name"]: e["owner"] for e in plan["events"]}
    # low_battery mixes a driver method with system actions -> the Monitor runs it;
    # recovered only calls driver.resume -> driver hosts it
    assert owners == {"low_battery": "monitor", "recovered": "driver"}
    assert plan["mode"] == "threads"


def test_dry_run_mode_override_and_text_table() -> None:
    result = runner.invoke(app, ["run", str(EXAMPLES / "battery_patrol.toml"), "--dry-run",
                                 "--mode", "processes"])
    assert result.exit_code == 0, result.output
    assert "mode processes" in result.stdout
    assert "own process" in result.stdout
    assert "low_battery" in result.stdout


def test_only_keeps_dependencies_and_drops_events_on_missing_components() -> None:
    result = runner.invoke(app, ["run", str(EXAMPLES / "battery_patrol.yaml"), "--dry-run",
                                 "--only", "battery", "--format", "json"])
    assert result.exit_code == 0, result.output
    plan = json.loads(result.stdout)
    assert [c["name"] for c in plan["components"]] == ["battery"]
    assert plan["events"] == []
    assert sorted(plan["skipped_events"]) == ["low_battery", "recovered"]
    result = runner.invoke(app, ["run", str(EXAMPLES / "battery_patrol.yaml"), "--dry-run",
                                 "--only", "driver", "--format", "json"])
    plan = json.loads(result.stdout)
    assert [c["name"] for c in plan["components"]] == ["battery", "driver"]


def test_only_with_an_unknown_component_is_a_usage_error_with_a_did_you_mean() -> None:
    result = runner.invoke(app, ["run", str(EXAMPLES / "battery_patrol.yaml"), "--only",
                                 "batery", "--dry-run"])
    assert result.exit_code == 2, result.output
    assert "batery" in result.output
    assert "did you mean 'battery'" in result.output
    assert "Traceback" not in result.output
    result = runner.invoke(app, ["run", str(EXAMPLES / "battery_patrol.yaml"), "--only",
                                 "driver,zzz"])
    assert result.exit_code == 2, result.output
    assert "zzz" in result.output and "battery, driver" in result.output


def test_dry_run_prints_each_warning_once(tmp_path: Path) -> None:
    for args in ([], ["--format", "json"], ["--only", "driver"]):
        result = runner.invoke(app, ["run", str(EXAMPLES / "battery_patrol.yaml"),
                                     "--dry-run", *args])
        assert result.exit_code == 0, result.output
        assert result.output.count("nothing in this system reads '/cmd_vel'") == 1, (
            args, result.output)


def test_invalid_file_exits_1_with_located_errors_and_starts_nothing(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("version: 1\nname: bad\ncomponents:\n  d: {type: demo.drivr}\n")
    result = runner.invoke(app, ["run", str(bad)])
    assert result.exit_code == 1
    assert f"{bad}:4:" in result.output
    assert "nothing started" in result.output


def test_missing_file_exits_2(tmp_path: Path) -> None:
    result = runner.invoke(app, ["run", str(tmp_path / "nope.yaml")])
    assert result.exit_code == 2
    assert "Traceback" not in result.output


def test_bad_flag_is_a_usage_error() -> None:
    result = runner.invoke(app, ["run", str(EXAMPLES / "battery_patrol.yaml"), "--mode", "x"])
    assert result.exit_code == 2


def test_unwritable_trace_file_exits_2(tmp_path: Path) -> None:
    result = runner.invoke(app, ["run", str(EXAMPLES / "battery_patrol.yaml"), "--trace",
                                 str(tmp_path / "no" / "such" / "dir" / "t.jsonl")])
    assert result.exit_code == 2


def test_activation_timeout_exits_1_naming_the_component(tmp_path: Path) -> None:
    """A component whose activation cannot finish in time: exit 1, named, nothing left."""
    system = tmp_path / "slow.yaml"
    system.write_text(
        "version: 1\nname: slow\nlaunch: {activation_timeout: 1.0}\n"
        "components:\n"
        "  sleepy:\n    type: tests.cli.slow_component:SlowActivation\n"
        "    config: {activate_delay: 5.0}\n"
    )
    result = runner.invoke(app, ["run", str(system), "--no-live", "--duration", "1"])
    assert result.exit_code == 1, result.output
    assert "sleepy" in result.output
    assert "Traceback" not in result.output


def test_real_bringup_in_process_with_duration(tmp_path: Path) -> None:
    trace = tmp_path / "t.jsonl"
    result = runner.invoke(app, ["run", str(EXAMPLES / "odometry_geofence.yaml"), "--no-live",
                                 "--duration", "8", "--trace", str(trace)])
    assert result.exit_code == 0, result.output
    assert "[status] driver: active" in result.output
    assert "[event] left_geofence fired" in result.output
    events = [json.loads(line)["event"] for line in trace.read_text().splitlines()]
    assert events.count("left_geofence") == 1  # on_change: one rising edge
    # the test's process is not the command's: no process-wide middleware settings
    assert "SUGARCOAT_OWN_PROFILE" not in os.environ
    assert "FASTRTPS_DEFAULT_PROFILES_FILE" not in os.environ


def _environ(pid: int) -> dict[str, str]:
    raw = Path(f"/proc/{pid}/environ").read_bytes().decode(errors="replace")
    return dict(kv.split("=", 1) for kv in raw.split("\0") if "=" in kv)


def test_sugar_run_children_get_their_own_profile_not_the_launchers() -> None:
    """``sugar run`` gives its own process the children's transport (announcements every
    ANNOUNCE s); its children still get a profile of their own, with a participant id, and
    the user's environment otherwise."""
    from sugarcoat.testing import children_of, wait_until

    proc = subprocess.Popen(  # noqa: S603
        [sys.executable, "-m", "sugarcoat.cli.app", "run",
         str(EXAMPLES / "battery_patrol.yaml"), "--mode", "processes", "--no-live",
         "--duration", "60"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        def kids() -> list[int] | None:
            found = [p for p in children_of(proc.pid)
                     if b"sugarcoat.launch.executable" in Path(f"/proc/{p}/cmdline").read_bytes()]
            return found if len(found) == 2 else None

        pids = wait_until(kids, timeout=60)
        assert pids, "the two component processes did not start"
        ids = set()
        for pid in pids:
            env = _environ(pid)
            assert "SUGARCOAT_OWN_PROFILE" not in env and "SUGARCOAT_OWN_RANGE" not in env
            text = Path(env["FASTRTPS_DEFAULT_PROFILES_FILE"]).read_text()
            assert "<participantID>" in text and "<leaseAnnouncement>" in text
            ids.add(text.split("<participantID>")[1].split("<")[0])
            want = "SYSTEM_DEFAULT" if os.environ.get(
                "ROS_AUTOMATIC_DISCOVERY_RANGE") == "LOCALHOST" else os.environ.get(
                "ROS_AUTOMATIC_DISCOVERY_RANGE")
            assert env.get("ROS_AUTOMATIC_DISCOVERY_RANGE") == want
        assert len(ids) == 2  # one participant id each
    finally:
        proc.send_signal(signal.SIGINT)
        try:
            out, _ = proc.communicate(timeout=30)
        except subprocess.TimeoutExpired:
            proc.kill()
            out, _ = proc.communicate()
    assert proc.returncode == 0, out
