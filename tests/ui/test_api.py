"""The JSON API (the framework's test client) against a real running system."""

from __future__ import annotations

import json
import struct
import threading
import time
from typing import Any

import pytest

from sugarcoat.testing import wait_until
from tests.ui.conftest import all_active, components_of
from tests.ui.harness import FILE

pytestmark = [pytest.mark.ros, pytest.mark.timeout(240), pytest.mark.xdist_group("ui")]


def test_systems_and_state_show_every_component(api: Any) -> None:
    rows = api.get("/api/systems").json()
    assert [r["system"] for r in rows] == ["ui_demo"]
    assert rows[0]["components"] == rows[0]["components_up"] == 2
    assert rows[0]["file"] == str(FILE.resolve())
    comps = components_of(api.get("/api/state").json())
    for c in comps.values():
        assert c["lifecycle_state"] == "active" and c["health"] == "healthy"
        assert c["host"] and c["restarts"] >= 0 and c["phase"] == "running"


def test_system_info_has_graph_config_fields_and_actions(api: Any) -> None:
    info = api.get("/api/systems/ui_demo").json()
    assert info["error"] == ""
    assert '"c:driver"' in info["graph"]["dot"] and "flowchart LR" in info["graph"]["mermaid"]
    import shutil

    if shutil.which("dot"):
        assert "<svg" in info["graph"]["svg"] and "c:battery" in info["graph"]["svg"]
    driver = info["components"]["driver"]
    speed = next(f for f in driver["config"] if f["name"] == "speed")
    assert speed["value"] == 0.3 and speed["type"] == "float"
    battery = info["components"]["battery"]
    recharge = next(a for a in battery["actions"] if a["name"] == "recharge")
    assert [p["name"] for p in recharge["params"]] == ["level"]
    assert {t["name"] for t in info["topics"]} >= {"/ui_demo/alarm", "/ui_demo/camera"}
    assert api.get("/api/systems/nope").status_code == 404


def test_openapi_documents_the_api(api: Any) -> None:
    paths = api.get("/openapi.json").json()["paths"]
    for p in ("/api/systems", "/api/state", "/api/systems/{system}/events",
              "/api/systems/{system}/topics",
              "/api/systems/{system}/components/{component}/{verb}",
              "/api/systems/{system}/components/{component}/actions/{action}",
              "/api/systems/{system}/components/{component}/config/{field}",
              "/api/systems/{system}/events/{event}/trigger",
              "/api/systems/{system}/params", "/api/systems/{system}/logs"):
        assert p in paths, p


def test_a_firing_is_pushed_on_the_websocket_and_kept_in_events(api: Any, peer: Any) -> None:
    peer.wait_monitor_matched()
    got: list[dict[str, Any]] = []
    done = threading.Event()
    with api.websocket_connect("/api/ws") as ws:
        hello = ws.receive_json()
        assert hello["type"] == "hello" and "ui_demo" in hello["state"]

        def read() -> None:
            while not done.is_set():
                msg = ws.receive_json()
                if msg["type"] == "firing" and msg["firing"]["event"] == "alarm_high":
                    got.append(msg)
                    done.set()

        reader = threading.Thread(target=read, daemon=True)
        reader.start()
        peer.send_alarm(0.0)
        sent = peer.send_alarm(9.5)
        assert done.wait(10.0), "no firing pushed on the WebSocket"
        latency = time.monotonic() - sent
    firing = got[0]["firing"]
    assert firing["values"]["/ui_demo/alarm.data"] == pytest.approx(9.5)
    assert [a["action"] for a in firing["actions"]] == ["log"] and firing["actions"][0]["ok"]
    assert latency < 2.0, latency
    events = api.get("/api/systems/ui_demo/events", params={"last": 200}).json()
    assert any(e["event"] == "alarm_high" for e in events)
    peer.send_alarm(0.0)


def test_topics_sampled_numbers_and_images(api: Any, peer: Any) -> None:
    def sampled() -> Any:
        peer.send_image(8, 6)
        views = {t["topic"]: t for t in api.get("/api/systems/ui_demo/topics").json()}
        cam, bat = views.get("/ui_demo/camera"), views.get("/ui_demo/battery")
        return views if cam and cam["image_seq"] and bat and bat["series"] else None

    views = wait_until(sampled, 20.0, 0.2)
    assert views, "no image or battery value sampled"
    assert views["/ui_demo/battery"]["kind"] == "number"
    assert 40.0 < views["/ui_demo/battery"]["value"] <= 50.0
    res = api.get("/api/systems/ui_demo/topics/image", params={"name": "/ui_demo/camera"})
    assert res.status_code == 200 and res.headers["content-type"] == "image/png"
    width, height = struct.unpack(">II", res.content[16:24])
    assert (width, height) == (8, 6)
    missing = api.get("/api/systems/ui_demo/topics/image", params={"name": "/ui_demo/nope"})
    assert missing.status_code == 404


def test_set_config_changes_the_ros_parameter_and_shows_refusals(api: Any, peer: Any) -> None:
    url = "/api/systems/ui_demo/components/driver/config/speed"
    ok = api.put(url, json={"value": 0.7}).json()
    assert ok["ok"], ok
    assert peer.parameter("driver", "speed") == pytest.approx(0.7)
    bad = api.put(url, json={"value": -3}).json()
    assert not bad["ok"] and "in_range" in bad["error"]
    assert peer.parameter("driver", "speed") == pytest.approx(0.7)
    unknown = api.put("/api/systems/ui_demo/components/driver/config/sped",
                      json={"value": 1}).json()
    assert not unknown["ok"] and "speed" in unknown["error"]  # did-you-mean
    api.put(url, json={"value": 0.3})


def test_params_show_the_live_value_set_from_elsewhere(api: Any, peer: Any) -> None:
    url = "/api/systems/ui_demo/params"

    def speed() -> Any:
        driver = api.get(url).json().get("driver", {})
        return driver.get("values", {}).get("speed") if driver.get("live") else None

    assert wait_until(lambda: speed() == pytest.approx(0.3), 20.0, 0.1), api.get(url).json()
    assert api.get(url).json()["driver"]["node"] == "/driver"
    got: list[dict[str, Any]] = []
    done = threading.Event()
    with api.websocket_connect("/api/ws") as ws:
        assert ws.receive_json()["type"] == "hello"

        def read() -> None:
            while not done.is_set():
                msg = ws.receive_json()
                if msg["type"] == "params" and msg["component"] == "driver" and \
                        msg["values"].get("speed") == pytest.approx(0.65):
                    got.append(msg)
                    done.set()

        reader = threading.Thread(target=read, daemon=True)
        reader.start()
        peer.set_parameter("driver", "speed", 0.65)  # as ros2 param set: not through us
        assert done.wait(10.0), "no params update pushed on the WebSocket"
    assert speed() == pytest.approx(0.65)
    assert set(api.get(url).json()["battery"]["values"]) >= {"loop_rate", "initial_level"}
    peer.set_parameter("driver", "speed", 0.3)
    assert wait_until(lambda: speed() == pytest.approx(0.3), 10.0, 0.1)


def test_logs_keep_each_components_lines_with_their_level(api: Any) -> None:
    res = api.post("/api/systems/ui_demo/components/battery/actions/recharge",
                   json={"args": {"level": 150}}).json()
    assert not res["ok"] and "returned False" in res["error"], res  # and it logged why

    def line() -> Any:
        lines = api.get("/api/systems/ui_demo/logs", params={"component": "battery"}).json()
        return next((x for x in lines if "level 150 not in 0..100" in x["msg"]), None)

    got = wait_until(line, 10.0, 0.1)
    assert got, api.get("/api/systems/ui_demo/logs").json()
    assert got["level_name"] == "warn" and got["logger"] == "battery"
    assert got["component"] == "battery"
    driver = api.get("/api/systems/ui_demo/logs", params={"component": "driver"}).json()
    assert not [x for x in driver if "level 150" in x["msg"]]
    assert len(api.get("/api/systems/ui_demo/logs", params={"last": 1}).json()) == 1
    assert api.get("/api/systems/ui_demo/logs", params={"last": 10**6}).status_code == 422


def test_call_an_action_returns_its_result(api: Any) -> None:
    res = api.post("/api/systems/ui_demo/components/battery/actions/recharge",
                   json={"args": {"level": 45}}).json()
    assert res["ok"] and res["result"] is True, res
    bad = api.post("/api/systems/ui_demo/components/battery/actions/recharge",
                   json={"args": {"levle": 45}}).json()
    assert not bad["ok"] and bad["error"]


def test_trigger_runs_an_events_actions(api: Any) -> None:
    before = len(api.get("/api/systems/ui_demo/events", params={"last": 200}).json())
    res = api.post("/api/systems/ui_demo/events/low_battery/trigger").json()
    assert res["ok"], res
    assert wait_until(lambda: len(api.get("/api/systems/ui_demo/events",
                                          params={"last": 200}).json()) > before, 10.0, 0.1)
    api.post("/api/systems/ui_demo/components/driver/actions/resume", json={})


def test_restart_a_component(api: Any) -> None:
    res = api.post("/api/systems/ui_demo/components/driver/restart").json()
    assert res["ok"], res
    assert all_active(api.get)
    assert api.post("/api/systems/ui_demo/components/driver/jump").status_code == 404
    nope = api.post("/api/systems/ui_demo/components/drivr/restart").json()
    assert not nope["ok"] and "driver" in nope["error"]


def test_a_token_guards_commands_not_reads(hub: Any) -> None:
    from fastapi.testclient import TestClient

    from sugarcoat.ui.app import create_app

    with TestClient(create_app(hub, token="s3cret")) as client:
        url = "/api/systems/ui_demo/components/battery/actions/recharge"
        assert client.get("/api/state").status_code == 200
        assert client.get("/api/auth").json() == {"token_required": True,
                                                  "commands_allowed": False}
        assert client.post(url, json={"args": {"level": 48}}).status_code == 403
        wrong = client.post(url, json={"args": {"level": 48}},
                            headers={"Authorization": "Bearer nope"})
        assert wrong.status_code == 403
        good = client.post(url, json={"args": {"level": 48}},
                           headers={"Authorization": "Bearer s3cret"})
        assert good.status_code == 200 and good.json()["ok"]
        alt = client.post(url, json={"args": {"level": 48}}, headers={"X-Sugar-Token": "s3cret"})
        assert alt.json()["ok"]


def test_bodies_are_bounded(api: Any) -> None:
    big = json.dumps({"value": "x" * 70000})
    res = api.put("/api/systems/ui_demo/components/driver/config/speed", content=big,
                  headers={"content-type": "application/json"})
    assert res.status_code == 413


def test_sugar_run_ui_serves_the_same_api_from_a_child_process(ui_run: Any) -> None:
    import httpx

    assert len(ui_run.children) == 1, ui_run.children  # threads mode: the dashboard only
    child = next(iter(ui_run.children))
    argv = open(f"/proc/{child}/cmdline", "rb").read().split(b"\0")
    assert b"ui" in argv and b"--parent-pid" in argv, argv

    with httpx.Client(base_url=ui_run.url, timeout=10.0) as http:
        state = all_active(http.get)
        assert set(components_of(state)) == {"battery", "driver"}
        assert http.get("/").status_code == 200
        assert "app.js" in http.get("/").text
        assert http.get("/static/app.js").status_code == 200


def test_sugar_ui_beyond_loopback_prints_a_token_that_commands_need(
        ui_run: Any, tmp_path: Any) -> None:
    import re
    import signal
    import subprocess

    import httpx

    from tests.ui.harness import SUGAR

    log = tmp_path / "sugar-ui.log"
    with open(log, "wb") as out:
        proc = subprocess.Popen([SUGAR, "ui", "--bind", "0.0.0.0:0"],  # noqa: S603
                                stdout=out, stderr=subprocess.STDOUT)
    try:
        def printed() -> Any:
            text = log.read_text()
            return re.search(r"dashboard: http://0\.0\.0\.0:(\d+)/#token=(\S+)", text) \
                and re.search(r"commands need the token (\S+) \(generated", text)

        assert wait_until(lambda: printed() or proc.poll() is not None, 30.0, 0.05)
        text = log.read_text()
        assert proc.poll() is None, text
        port, token = re.search(r"0\.0\.0\.0:(\d+)/#token=(\S+)", text).groups()
        assert f"the token {token} (generated" in text
        with httpx.Client(base_url=f"http://127.0.0.1:{port}", timeout=40.0) as http:
            assert all_active(http.get)
            url = "/api/systems/ui_demo/components/battery/actions/recharge"
            assert http.post(url, json={"args": {"level": 47}}).status_code == 403
            ok = http.post(url, json={"args": {"level": 47}},
                           headers={"Authorization": f"Bearer {token}"})
            assert ok.status_code == 200 and ok.json()["ok"], ok.text
    finally:
        proc.send_signal(signal.SIGINT)
        try:
            code = proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
            code = proc.wait(timeout=10)
    assert code == 0, log.read_text()


def test_a_dashboard_process_ends_when_its_sugar_run_is_killed(tmp_path: Any) -> None:
    import os
    import signal
    import subprocess
    import sys

    from sugarcoat.testing import pid_alive
    from tests.ui.harness import SUGAR

    log = tmp_path / "ui.log"
    code = ("import os, subprocess, sys, time\n"
            f"out = open({str(log)!r}, 'wb')\n"
            f"p = subprocess.Popen([{SUGAR!r}, 'ui', '--bind', '127.0.0.1:0', '--parent-pid',"
            " str(os.getpid())], stdout=out, stderr=out)\n"
            "print(p.pid, flush=True)\n"
            "time.sleep(120)\n")
    parent = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE)  # noqa: S603
    try:
        child = int(parent.stdout.readline())
        assert wait_until(lambda: "dashboard: http" in log.read_text(), 30.0, 0.05), \
            log.read_text()
        assert pid_alive(child)
        os.kill(parent.pid, signal.SIGKILL)
        parent.wait(timeout=10)
        assert wait_until(lambda: not pid_alive(child), 20.0, 0.1), "the dashboard outlived it"
    finally:
        if parent.poll() is None:
            parent.kill()
