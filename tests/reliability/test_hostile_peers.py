"""Hostile peers and hostile surroundings at run time (SECURITY.md, issue "Hostile input").

A real system (tests/reliability/systems/hostile.yaml, threads mode) is driven from an
outside node (tests/reliability/observer.py) through the components' real services:
ExecuteMethod, SetParameters, ReplaceTopic, ConfigureFromFile. Each refused request must
leave the component exactly as it was (still ACTIVE, still publishing at its rate).
(Runs of their own are in test_hostile_runs.py.)
"""

from __future__ import annotations

import math
import os
import time
from typing import Any

import pytest

from tests.reliability.harness import SystemRun, observed_run
from tests.reliability.observer import Observer
from tests.reliability.procs import wait_until

pytestmark = [pytest.mark.ros, pytest.mark.slow, pytest.mark.timeout(240)]

COMPONENTS = ["stepper", "sink"]
ACTIVE, INACTIVE = 3, 2
STEPS = "/hostile/steps"


@pytest.fixture(scope="module")
def env() -> Any:
    obs = Observer(COMPONENTS, topics={STEPS: "std_msgs/msg/Float32",
                                       "/hostile/seen": "std_msgs/msg/String"},
                   name="hostile_observer")
    with observed_run(obs, lambda: SystemRun("hostile.yaml", "threads", COMPONENTS)) as (run, _):
        t0 = time.monotonic() - 5.0
        for c in COMPONENTS:
            obs.wait_for(lambda c=c: any(s.lifecycle_state == ACTIVE for s in obs.status[c]
                                         if s.t >= t0), 20.0, f"{c} ACTIVE on its status")
        yield run, obs


def _count_steps(obs: Observer, seconds: float) -> int:
    """Steps published by stepper during ``seconds`` from now (counted from their values)."""
    first = obs.wait_for(lambda: obs.topic_msgs[STEPS] and obs.topic_msgs[STEPS][-1].data,
                         5.0, "a step")
    end = time.monotonic() + seconds
    while time.monotonic() < end:  # a measuring window, not a wait for an event
        time.sleep(0.05)
    with obs._lock:
        last = obs.topic_msgs[STEPS][-1].data
    return int(last - first)


def _still_active_and_stepping(run: SystemRun, obs: Observer) -> None:
    """stepper is ACTIVE on its status and still publishes at its 10 Hz."""
    t = time.monotonic()
    obs.wait_for(lambda: any(s.lifecycle_state == ACTIVE for s in obs.status["stepper"]
                             if s.t >= t), 5.0, "stepper ACTIVE on its status")
    steps = _count_steps(obs, 1.0)
    assert 5 <= steps <= 20, f"stepper made {steps} steps in 1 s (10 Hz expected)"
    assert not [s for s in obs.statuses("stepper", t) if s.lifecycle_state != ACTIVE]
    assert run.proc.poll() is None, run.output()[-3000:]


# ------------------------------------------------------------------ ExecuteMethod


def test_restart_with_a_bad_wait_is_refused_and_changes_nothing(env: Any) -> None:
    """wait_time NaN, inf, negative, above an hour or not a number: refused before anything
    happens (stepper never leaves ACTIVE); a good wait still restarts it."""
    run, obs = env
    t0 = time.monotonic()
    for bad in (-1.0, math.inf, math.nan, 1e9, 3600.5, "x", True):
        resp = obs.execute_method("stepper", "restart", {"wait_time": bad}, timeout=5.0)
        assert resp is not None, f"restart({bad!r}) did not answer"
        assert resp.success is False, (bad, resp)
        assert "wait_time" in resp.error_msg, (bad, resp.error_msg)
    _still_active_and_stepping(run, obs)
    assert not [s for s in obs.statuses("stepper", t0) if s.lifecycle_state != ACTIVE]
    t1 = time.monotonic()
    resp = obs.execute_method("stepper", "restart", {"wait_time": 0.3}, timeout=10.0)
    assert resp is not None and resp.success, resp
    assert any(s.lifecycle_state == INACTIVE for s in obs.statuses("stepper", t1))
    _still_active_and_stepping(run, obs)


def test_names_with_nul_or_junk_are_refused(env: Any) -> None:
    """``stop\\x00x`` never runs ``stop``: Sugarcoat's client refuses it before sending
    (rosidl would cut the name at the NUL) and the server refuses any name that is not an
    identifier."""
    from sugarcoat.core.action_context import ActionContext
    from sugarcoat.errors import ActionError

    run, obs = env
    ctx = ActionContext(obs.node)
    try:
        with pytest.raises(ActionError, match="NUL"):
            ctx.execute_method("stepper", "stop\x00x", timeout=5.0)
    finally:
        ctx.close()
    for name in ("stop x", "stop.x", "stop()", "stöp", " stop"):
        resp = obs.execute_method("stepper", name, timeout=5.0)
        assert resp is not None and resp.success is False, name
        assert resp.error_msg.startswith("unknown action"), (name, resp.error_msg)
    resp = obs.execute_method("stepper", "restart", {"wait_time": 0.0, "x": "\x00" * 10})
    assert resp is not None and not resp.success and resp.error_msg.startswith("bad arguments")
    _still_active_and_stepping(run, obs)


# ------------------------------------------------------------------ SetParameters


def test_refused_rates_leave_the_component_at_its_old_rate(env: Any) -> None:
    """loop_rate 1e-300 (overflowed the timer), inf, NaN, 1e9 (busy loop), 0, -1 and the
    string "10": refused with the reason; stepper keeps stepping at 10 Hz."""
    run, obs = env
    for name, bad in [("loop_rate", 1e-300), ("loop_rate", math.inf), ("loop_rate", math.nan),
                      ("loop_rate", 1e9), ("loop_rate", 0.0), ("loop_rate", -1.0),
                      ("heartbeat_rate", 1e6), ("fallback_rate", math.inf),
                      ("loop_rate", "10")]:
        r = obs.set_parameter("stepper", name, bad)
        assert not r.successful, (name, bad)
        assert name in r.reason, (name, bad, r.reason)
    for name in ("", "loop_rat"):
        r = obs.set_parameter("stepper", name, 5.0)
        assert not r.successful, name
    assert "did you mean 'loop_rate'" in obs.set_parameter("stepper", "loop_rat", 5.0).reason
    _still_active_and_stepping(run, obs)


# ------------------------------------------------------------------ ReplaceTopic


def _replace(obs: Observer, old: str, new: str, msg_type: str = "", comp: str = "stepper",
             direction: str = "output") -> Any:
    from sugarcoat_interfaces.srv import ReplaceTopic

    resp = obs.call(ReplaceTopic, f"/{comp}/replace_topic", ReplaceTopic.Request(
        direction=direction, old_name=old, new_name=new, new_msg_type=msg_type,
        keep_alive=True), timeout=10.0)
    assert resp is not None, "replace_topic did not answer"
    return resp


def test_refused_replace_topic_changes_nothing(env: Any) -> None:
    """A type change the middleware refuses (String, then Image on the live Float32 name)
    leaves stepper publishing Float32 on its topic, HEALTHY; later replacements work."""
    run, obs = env
    t0 = time.monotonic()
    for msg_type in ("String", "sensor_msgs/msg/Image", "Bogus"):
        resp = _replace(obs, STEPS, STEPS, msg_type)
        assert not resp.success, msg_type
    assert "is kept" in _replace(obs, STEPS, STEPS, "String").error_msg
    _still_active_and_stepping(run, obs)
    assert all(s.status == 0 for s in obs.statuses("stepper", t0)), obs.statuses("stepper", t0)
    assert _replace(obs, STEPS, "/hostile/steps_b").success
    assert _replace(obs, "/hostile/steps_b", STEPS, "Float32").success
    _still_active_and_stepping(run, obs)
    assert all(s.status == 0 for s in obs.statuses("stepper", t0))
    assert "KeyError" not in run.output()
    # an input: sink's String subscription survives a refused change and still reads
    mark = obs.rosout_mark()
    resp = _replace(obs, "/hostile/big", "/hostile/big", "Float32", "sink", "input")
    if not resp.success:  # refused: the String subscription is still there
        assert "is kept" in resp.error_msg, resp.error_msg
    else:  # accepted: put it back
        assert _replace(obs, "/hostile/big", "/hostile/big", "String", "sink", "input").success
    from std_msgs.msg import String

    obs.publish("/hostile/big", "std_msgs/msg/String", String(data="x" * 10), subscribers=2)
    obs.wait_for(lambda: any(m.data.startswith("/hostile/big|") for m in
                             obs.topic_msgs["/hostile/seen"]), 10.0, "sink still reading")
    obs.wait_for(lambda: obs.logged("big seen", mark), 10.0, "the event on it")


# ------------------------------------------------------------------ ConfigureFromFile


def test_configure_from_special_files_is_refused_fast(env: Any, tmp_path: Any) -> None:
    """A FIFO (hung the component), /dev/zero (read until out of memory), a directory and
    a 2 GB sparse file: each answered as failed within seconds, RSS unchanged, stepper
    still stepping; then a real file works."""
    from sugarcoat_interfaces.srv import ConfigureFromFile

    from tests.reliability.procs import rss_kb

    run, obs = env
    fifo = tmp_path / "pipe.yaml"
    os.mkfifo(fifo)
    sparse = tmp_path / "sparse.yaml"
    with open(sparse, "wb") as fh:
        fh.truncate(2 * 1024**3)
    rss0 = rss_kb(run.proc.pid)
    cases = {str(fifo): "FIFO", "/dev/zero": "", "/dev/urandom": "", str(tmp_path): "",
             str(sparse): "too large", "": ""}
    for path, why in cases.items():
        t = time.monotonic()
        resp = obs.call(ConfigureFromFile, "/stepper/configure_from_file",
                        ConfigureFromFile.Request(path=path, keep_alive=True), timeout=10.0)
        took = time.monotonic() - t
        assert resp is not None, f"{path}: no answer in 10 s"
        assert not resp.success and why in resp.error_msg, (path, resp.error_msg)
        assert took < 5.0, (path, took)
    resp = obs.execute_method("stepper", "reconfigure", {"new_config": "/dev/zero"})
    assert resp is not None and not resp.success and "config file" in resp.error_msg, resp
    assert rss_kb(run.proc.pid) - rss0 < 50_000, (rss0, rss_kb(run.proc.pid))
    _still_active_and_stepping(run, obs)
    good = tmp_path / "good.yaml"
    good.write_text("/**:\n  fallback_rate: 5.0\nstepper:\n  loop_rate: 10.0\n")
    resp = obs.call(ConfigureFromFile, "/stepper/configure_from_file",
                    ConfigureFromFile.Request(path=str(good), keep_alive=True), timeout=10.0)
    assert resp is not None and resp.success, resp
    _still_active_and_stepping(run, obs)


# ------------------------------------------------------------------ retention


def test_huge_strings_on_a_watched_topic_are_not_retained(env: Any) -> None:
    """40 × 20 MB strings on a topic an event watches (and logs) and a component reads: the
    trace keeps bounded copies (file lines ≤ 64 KB, a marker with the original size), the
    log action writes at most 4096 characters of it, and once
    they stop the launcher's RSS comes back down to its start plus the latest message per
    reader (was: +840 MB, a 540 MB trace file)."""
    from std_msgs.msg import String

    from tests.reliability.procs import rss_kb

    run, obs = env
    pid = run.proc.pid
    rss0 = rss_kb(pid)
    mark = obs.rosout_mark()
    size = 20_000_000
    pub = obs.publisher("/hostile/big", "std_msgs/msg/String", depth=2)
    obs.wait_for(lambda: pub.get_subscription_count() >= 2, 15.0, "2 readers of /hostile/big")
    before = len(run.trace_records("big_seen"))
    for i in range(40):
        pub.publish(String(data=f"x{i:02d}" + "y" * size))
        # paced on the trace: each message is handled before the next one is sent
        recs = run.wait_trace("big_seen", 30.0, count=before + i + 1)
    value = recs[-1]["values"]["/hostile/big.data"]
    assert len(value) < 2048 and f"[truncated: {size + 3} chars]" in value, value[-80:]
    lines = run.trace.read_text(encoding="utf-8").splitlines()
    assert max(len(line) for line in lines) < 64 * 1024
    assert run.trace.stat().st_size < 4 * 1024 * 1024, run.trace.stat().st_size
    obs.wait_for(lambda: obs.logged(f"…[truncated: {size + 12} chars]", mark), 10.0,
                 "the log action's message, cut")
    assert max(len(m) for m in obs.rosout[mark:]) < 8192
    budget_kb = 200_000  # DDS histories (depth 2) + the latest message of each reader
    ok = wait_until(lambda: rss_kb(pid) - rss0 < budget_kb, 20.0, 0.5)
    assert ok, f"RSS {rss_kb(pid)} KB, started at {rss0} KB"
    _still_active_and_stepping(run, obs)
