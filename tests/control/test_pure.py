"""The pure parts of the control plane: names, bounds, records, the run lock, formatting."""

from __future__ import annotations

import json
import struct
from pathlib import Path

import pytest

from sugarcoat.control.lock import RunLock
from sugarcoat.control.names import (
    MAX_RECORD,
    did_you_mean,
    events_topic,
    ros_token,
    service_name,
    state_topic,
    system_of_state_topic,
)
from sugarcoat.control.records import record_json, short_text
from sugarcoat.core.formatting import FORMAT_SPEC, format_value, short_value, split_format_spec
from sugarcoat.errors import ControlError


def test_names_of_the_namespace() -> None:
    assert state_topic("bp") == "/_sugar/bp/state"
    assert events_topic("bp") == "/_sugar/bp/events"
    assert service_name("bp", "robot1", "restart") == "/_sugar/bp/robot1/restart"
    assert system_of_state_topic("/_sugar/bp/state") == "bp"
    assert system_of_state_topic("/_sugar/bp/events") is None
    assert ros_token("my-laptop.local") == "my_laptop_local"
    assert ros_token("9lives") == "h9lives"


def test_did_you_mean() -> None:
    assert did_you_mean("drivr", ["driver", "battery"]) == " (did you mean 'driver'?)"
    assert did_you_mean("zzz", ["driver", "battery"]) == "; known: battery, driver"
    assert did_you_mean("zzz", []) == ""


def test_a_record_is_capped_with_a_marker() -> None:
    big = {"event": "e", "time": 1.0, "owner": "m", "latency": 0.0, "ok": True,
           "values": {"/t.data": "x" * (4 * MAX_RECORD)}, "actions": []}
    text = record_json(big)
    assert len(text.encode()) <= MAX_RECORD
    data = json.loads(text)
    assert data["event"] == "e" and "_truncated" in data["values"]
    small = dict(big, values={"/t.data": 1.5})
    assert json.loads(record_json(small))["values"] == {"/t.data": 1.5}


def test_float32_prints_short() -> None:
    f32 = struct.unpack("f", struct.pack("f", 0.44254803))[0]
    assert f32 == 0.4425480365753174
    assert short_value(f32) == 0.44254804
    assert short_value(1 / 3) == 1 / 3  # a float64 keeps its digits
    assert short_text({"a": f32}) == '{"a": 0.44254804}'
    assert short_value([f32, {"b": f32}]) == [0.44254804, {"b": 0.44254804}]


def test_format_spec_of_live_values() -> None:
    assert split_format_spec("distance.data:.2f") == ("distance.data", ".2f")
    assert split_format_spec("distance.data") == ("distance.data", None)
    assert format_value(0.4425480365753174, ".2f") == "0.44"
    assert format_value("text", ".2f") == "text"  # a spec that does not fit: as without
    for ok in (".2f", "8.3f", ">10", "+.1e", ",d", "%", "x"):
        assert FORMAT_SPEC.match(ok), ok
    for bad in ("1000000000d", ".2q", "{x}", ".9999f"):
        assert not FORMAT_SPEC.match(bad), bad


def test_action_text_applies_the_spec() -> None:
    from sugarcoat.core.action import _Template
    from sugarcoat.errors import ActionError

    class Msg:
        data = 0.4425480365753174

    t = _Template("at ${distance.data:.2f} raw ${distance.data}")
    assert t.render({"/distance": Msg()}, {}) == "at 0.44 raw 0.44254804"
    with pytest.raises(ActionError, match="bad format spec"):
        _Template("at ${distance.data:.2q}")


def test_validate_refuses_a_bad_format_spec(tmp_path: Path) -> None:
    from sugarcoat.cli.app import app
    from typer.testing import CliRunner

    src = (Path(__file__).parent / "systems" / "control_demo.yaml").read_text()
    bad = tmp_path / "bad.yaml"
    bad.write_text(src.replace("${battery.data:.2f}", "${battery.data:.2q}"))
    res = CliRunner().invoke(app, ["validate", str(bad)])
    assert res.exit_code == 1
    assert "bad format spec '.2q'" in res.stdout + res.stderr
    assert "bad.yaml:" in res.stdout + res.stderr


def test_the_run_lock_refuses_a_second_holder() -> None:
    first = RunLock("lock_test_system", "h1", domain="231")
    second = RunLock("lock_test_system", "h1", domain="231")
    other_host = RunLock("lock_test_system", "h2", domain="231")
    first.acquire()
    try:
        with pytest.raises(ControlError, match="already running"):
            second.acquire()
        other_host.acquire()  # another host part of the same system: no clash
        other_host.release()
    finally:
        first.release()
    second.acquire()  # free again once released
    second.release()


# ----------------------------------------------------------------------- command routing
def _routing_client(states: dict[str, dict]) -> object:
    """A ControlClient's routing state without a node: ``state()`` returns what arrived."""
    import threading
    import time

    from sugarcoat.control import client as mod

    cli = mod.ControlClient.__new__(mod.ControlClient)
    cli._cond = threading.Condition()
    cli._states = {"sd": states}
    cli.state = lambda system, timeout=5.0: mod._public(  # type: ignore[method-assign]
        {h: s for h, s in cli._states[system].items() if mod._alive(s, time.monotonic())})
    return cli


def _host_state(host: str, events: list[str], components: list[str]) -> dict:
    import time

    return {"host": host, "phase": "running", "received": time.monotonic(),
            "events": events, "components": [{"name": c} for c in components]}


def test_a_command_waits_for_the_host_that_names_its_target() -> None:
    """Hosts' states arrive one by one: robot's first, base's (which runs the events)
    0.3 s later; a trigger of a base event is sent to base, not to the first host heard."""
    import threading
    import time

    cli = _routing_client({"robot": _host_state("robot", [], ["battery"])})

    def base_arrives() -> None:
        time.sleep(0.3)
        with cli._cond:  # type: ignore[attr-defined]
            cli._states["sd"]["base"] = _host_state("base", ["park"], ["driver"])  # type: ignore[attr-defined]
            cli._cond.notify_all()  # type: ignore[attr-defined]

    threading.Thread(target=base_arrives, daemon=True).start()
    deadline = time.monotonic() + 5.0
    assert cli._host_of("sd", "trigger", "park", deadline) == "base"  # type: ignore[attr-defined]
    assert cli._host_of("sd", "call", "battery.recharge", deadline) == "robot"  # type: ignore[attr-defined]
    assert cli._host_of("sd", "restart", "driver", deadline) == "base"  # type: ignore[attr-defined]


def test_a_target_no_host_names_goes_to_the_first_host_after_the_grace(
        monkeypatch: pytest.MonkeyPatch) -> None:
    import time

    from sugarcoat.control import client as mod

    monkeypatch.setattr(mod, "ROUTE_GRACE", 0.2)
    cli = _routing_client({"robot": _host_state("robot", [], ["battery"]),
                           "base": _host_state("base", ["park"], ["driver"])})
    start = time.monotonic()
    assert cli._host_of("sd", "trigger", "prak", start + 5.0) == "base"  # type: ignore[attr-defined]
    assert 0.2 <= time.monotonic() - start < 2.0
