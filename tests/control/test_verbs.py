"""The control-plane verbs against a real ``sugar run`` in another process, both modes.

One system per mode (module scope); the tests run in order, the last one shuts it down.
"""

from __future__ import annotations

import json
import subprocess
import time
from pathlib import Path
from typing import Any

import pytest

from tests.control.harness import SUGAR, SYSTEMS, RunningSystem, sugar, wait_until

FILE = SYSTEMS / "control_demo.yaml"

pytestmark = [pytest.mark.timeout(300), pytest.mark.xdist_group("control_verbs")]


@pytest.fixture(scope="module", params=["threads", "processes"])
def system(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> Any:
    log = Path(tmp_path_factory.mktemp("run")) / "sugar-run.log"
    run = RunningSystem(FILE, request.param, log)
    try:
        run.wait_active()
        yield run
    finally:
        run.stop()


def _json(res: Any) -> Any:
    assert res.exit_code == 0, (res.exit_code, res.stdout, res.stderr)
    return json.loads(res.stdout)


def _components(state: dict[str, Any]) -> dict[str, dict[str, Any]]:
    return {c["name"]: c for h in state["hosts"].values() for c in h["components"]}


def test_ls_and_status_see_the_running_system(system: RunningSystem) -> None:
    rows = _json(sugar("ls", "--format", "json"))
    row = next(r for r in rows if r["system"] == "control_demo")
    assert row["components_up"] == row["components"] == 2
    assert row["mode"] == system.mode
    assert row["file"] == str(FILE.resolve())
    state = _json(sugar("status", "--format", "json"))  # SYSTEM left out: the only one
    comps = _components(state)
    assert set(comps) == {"battery", "driver"}
    assert all(c["lifecycle_state"] == "active" and c["health"] == "healthy"
               for c in comps.values())
    host = next(iter(state["hosts"].values()))
    assert host["mode"] == system.mode and host["phase"] == "running"
    assert set(host["events"]) == {"low_battery", "recovered"}
    if system.mode == "processes":
        assert comps["battery"]["pid"] != comps["driver"]["pid"]
        assert set(system.children) >= {comps["battery"]["pid"], comps["driver"]["pid"]}
    text = sugar("status", "control_demo")
    assert text.exit_code == 0 and "battery" in text.stdout and "active" in text.stdout


def test_trigger_then_events_and_logs_show_the_firing(system: RunningSystem) -> None:
    res = sugar("trigger", "control_demo", "low_battery")
    assert res.exit_code == 0, res.stderr

    def fired() -> Any:
        got = _json(sugar("events", "control_demo", "--event", "low_battery",
                          "--format", "json"))
        return got or None

    firings = wait_until(fired, 15)
    assert firings, "the triggered firing never reached the history"
    f = firings[-1]
    assert [a["action"] for a in f["actions"]] == ["driver.halt", "log"]
    assert all(a["ok"] for a in f["actions"]), f
    assert 49.0 < f["values"]["/control_demo/battery.data"] <= 50.0
    text = sugar("events", "control_demo", "--last", "5")
    assert "low_battery fired" in text.stdout
    # the log action's line, with the live value's format spec applied, on /rosout
    logs = wait_until(lambda: (r := sugar("logs", "control_demo")).exit_code == 0
                      and "battery at 4" in r.stdout and r.stdout, 15)
    assert logs, "the log action's line is not in sugar logs"
    line = next(x for x in logs.splitlines() if "battery at" in x)
    assert line.split("battery at ")[1][:5].replace(".", "").isdigit()
    assert len(line.split("battery at ")[1].split(" ")[0]) == 5  # 49.99: two decimals


def test_call_returns_the_result_and_hosted_event_reaches_events(system: RunningSystem
                                                                 ) -> None:
    res = sugar("call", "control_demo", "battery.recharge", "--args", '{"level": 90.0}')
    assert res.exit_code == 0, res.stderr
    assert json.loads(res.stdout) is True
    # `recovered` is hosted by the driver (in its own process in processes mode)
    got = wait_until(lambda: _json(sugar("events", "control_demo", "--event", "recovered",
                                         "--format", "json")), 15)
    assert got, "the hosted event's firing never reached the control plane"
    assert got[-1]["owner"].endswith("driver")
    assert got[-1]["actions"][0]["action"] == "driver.resume"
    bad = sugar("call", "control_demo", "battery.recharg")
    assert bad.exit_code == 1 and "did you mean 'recharge'" in bad.stderr
    wrong = sugar("call", "control_demo", "battery.recharge", "--args", '{"levl": 1}')
    assert wrong.exit_code == 1 and "bad arguments" in wrong.stderr
    usage = sugar("call", "control_demo", "battery.recharge", "--args", "[1]")
    assert usage.exit_code == 2


def test_set_changes_the_ros_parameter(system: RunningSystem) -> None:
    res = sugar("set", "control_demo", "driver.speed", "0.7")
    assert res.exit_code == 0, res.stderr
    assert _read_parameter("driver", "speed") == pytest.approx(0.7)
    refused = sugar("set", "control_demo", "driver.speed", "fast")
    assert refused.exit_code == 1 and "speed" in refused.stderr
    assert _read_parameter("driver", "speed") == pytest.approx(0.7)
    unknown = sugar("set", "control_demo", "driver.sped", "1")
    assert unknown.exit_code == 1 and "did you mean 'speed'" in unknown.stderr


def _read_parameter(node: str, name: str) -> Any:
    import rclpy
    from rcl_interfaces.srv import GetParameters
    from rclpy.context import Context

    ctx = Context()
    rclpy.init(context=ctx)
    try:
        n = rclpy.create_node("control_test_params", context=ctx)
        cli = n.create_client(GetParameters, f"/{node}/get_parameters")
        assert cli.wait_for_service(timeout_sec=10)
        req = GetParameters.Request()
        req.names = [name]
        fut = cli.call_async(req)
        from rclpy.executors import SingleThreadedExecutor

        executor = SingleThreadedExecutor(context=ctx)
        executor.add_node(n)
        executor.spin_until_future_complete(fut, timeout_sec=10)
        assert fut.result() is not None
        value = fut.result().values[0]
        return value.double_value if value.type == 3 else value.integer_value
    finally:
        ctx.try_shutdown()


def test_restart_is_seen_active_again(system: RunningSystem) -> None:
    before = _components(_json(sugar("status", "control_demo", "--format", "json")))
    res = sugar("restart", "control_demo", "driver")
    assert res.exit_code == 0, res.stderr
    assert "active" in res.stdout
    after = _components(_json(sugar("status", "control_demo", "--format", "json")))
    assert after["driver"]["lifecycle_state"] == "active"
    assert after["driver"]["pid"] == before["driver"]["pid"]  # lifecycle, not a new process
    stop = sugar("stop", "control_demo", "driver")
    assert stop.exit_code == 0, stop.stderr
    assert wait_until(lambda: _components(_json(sugar(
        "status", "control_demo", "--format", "json")))["driver"]["lifecycle_state"]
        == "inactive", 10)
    start = sugar("start", "control_demo", "driver")
    assert start.exit_code == 0, start.stderr
    assert wait_until(lambda: _components(_json(sugar(
        "status", "control_demo", "--format", "json")))["driver"]["lifecycle_state"]
        == "active", 10)
    unknown = sugar("restart", "control_demo", "drivr")
    assert unknown.exit_code == 1 and "did you mean 'driver'" in unknown.stderr
    ev = sugar("trigger", "control_demo", "low_batery")
    assert ev.exit_code == 1 and "did you mean 'low_battery'" in ev.stderr


def test_trigger_an_event_hosted_by_a_component(system: RunningSystem) -> None:
    def recovered() -> list[Any]:
        return _json(sugar("events", "control_demo", "--event", "recovered", "--format",
                           "json", "--last", "0"))

    before = len(recovered())
    res = sugar("trigger", "control_demo", "recovered")  # hosted by the driver
    assert res.exit_code == 0, res.stderr
    assert json.loads(sugar("trigger", "control_demo", "recovered", "--format", "json")
                      .stdout)["result"]["run_by"] == "driver"
    assert wait_until(lambda: len(recovered()) >= before + 2, 15), recovered()
    assert recovered()[-1]["owner"].endswith("driver")


def test_a_second_run_is_refused_and_the_first_keeps_running(system: RunningSystem) -> None:
    second = subprocess.run([SUGAR, "run", str(FILE), "--mode", system.mode, "--no-live"],
                            capture_output=True, text=True, timeout=60)
    assert second.returncode == 1, second.stdout + second.stderr
    assert "already running" in second.stderr
    assert system.proc.poll() is None
    comps = _components(_json(sugar("status", "control_demo", "--format", "json")))
    assert all(c["lifecycle_state"] == "active" for c in comps.values()), comps


def _follow(tmp: Path, name: str, *args: str) -> tuple[subprocess.Popen[bytes], Path]:
    out = tmp / f"{name}.out"
    with open(out, "wb") as fh:
        proc = subprocess.Popen([SUGAR, *args], stdout=fh, stderr=subprocess.STDOUT)  # noqa: S603
    return proc, out


def test_follow_then_shutdown_ends_sugar_run_with_exit_0_and_no_child_left(
        system: RunningSystem, tmp_path: Path) -> None:
    # a firing to show as "the last one" (run alone, no earlier test of the module fired it)
    assert sugar("trigger", "control_demo", "low_battery").exit_code == 0
    events, events_out = _follow(tmp_path, "events", "events", "control_demo", "--follow",
                                 "--format", "json", "--last", "1", "--event", "low_battery")
    logs, logs_out = _follow(tmp_path, "logs", "logs", "control_demo", "--follow")
    watch, watch_out = _follow(tmp_path, "watch", "status", "control_demo", "--watch")
    followers = {"events": (events, events_out), "logs": (logs, logs_out),
                 "watch": (watch, watch_out)}
    try:
        # connected: each printed what there was (the last firing, the table)
        assert wait_until(lambda: events_out.read_text().count("low_battery") >= 1, 20), \
            events_out.read_text()
        assert wait_until(lambda: "driver" in watch_out.read_text(), 20)
        assert sugar("trigger", "control_demo", "low_battery").exit_code == 0
        assert wait_until(lambda: len(events_out.read_text().splitlines()) >= 2, 15), \
            events_out.read_text()
        new = json.loads(events_out.read_text().splitlines()[-1])
        assert new["event"] == "low_battery" and new["ok"]
        # (a line published before `logs` matched the node comes from /rosout's history)
        assert wait_until(lambda: "battery at" in logs_out.read_text(), 15), \
            logs_out.read_text()
        children = set(system.children)
        res = sugar("shutdown", "control_demo")
        assert res.exit_code == 0, res.stderr
        code = system.proc.wait(timeout=30)
        assert code == 0, system.output()
        for name, (proc, out) in followers.items():  # they end when the system is gone
            assert proc.wait(timeout=20) == 0, (name, out.read_text())
    finally:
        for proc, _out in followers.values():
            if proc.poll() is None:
                proc.kill()
                proc.wait(timeout=10)
    left = [p for p in children if Path(f"/proc/{p}").exists()
            and "Z" not in Path(f"/proc/{p}/stat").read_text().split(")")[1][:3]]
    assert not left, f"children left: {left}"
    gone = sugar("status", "control_demo", "--timeout", "1")
    assert gone.exit_code == 2


def test_a_verb_against_no_system_answers_2_within_its_timeout() -> None:
    for args in (["status", "no_such_system"], ["restart", "no_such_system", "x"],
                 ["events", "no_such_system"], ["shutdown", "no_such_system"]):
        t0 = time.monotonic()
        res = sugar(*args, "--timeout", "1.5")
        elapsed = time.monotonic() - t0
        assert res.exit_code == 2, (args, res.stdout, res.stderr)
        assert "no running system 'no_such_system'" in res.stderr
        assert elapsed < 1.5 + 3.0, (args, elapsed)
