"""Faults, in both modes: each ends in its documented state and the rest keeps running.

One real system (tests/reliability/systems/faults.yaml) per mode, started as a subprocess
(``sugar run --no-live --trace``) and observed from outside through ROS (``<node>/status``, /rosout,
/faults/seen), the trace file (JSON lines) and /proc. Every wait has a deadline; no test
sleeps a fixed time to let something happen. The last test of each mode SIGKILLs the
launcher and checks its children die too.
"""

from __future__ import annotations

import math
import os
import signal
import time
from typing import Any

import pytest

from tests.reliability.harness import SystemRun
from tests.reliability.observer import Observer
from tests.reliability.procs import pid_alive, proc_state, wait_until

pytestmark = [pytest.mark.ros, pytest.mark.slow, pytest.mark.timeout(240)]

COMPONENTS = ["sink", "stepper", "fragile", "hanger", "victim"]
HEALTHY, COMPONENT_FAIL = 0, 2
ACTIVE = 3


@pytest.fixture(scope="module", params=[
    pytest.param("threads", marks=pytest.mark.xdist_group("rel-faults-threads")),
    pytest.param("processes", marks=pytest.mark.xdist_group("rel-faults-processes")),
])
def env(request: pytest.FixtureRequest) -> Any:
    mode = request.param
    obs = Observer(COMPONENTS, topics={"/faults/seen": "std_msgs/msg/String",
                                       "/faults/steps": "std_msgs/msg/Float32"},
                   name=f"observer_{mode}")
    obs.serve_black_hole()
    run = None
    try:
        run = SystemRun("faults.yaml", mode, COMPONENTS)
        # seen from outside: every component beats with lifecycle_state ACTIVE
        t0 = time.monotonic() - 5.0
        for c in COMPONENTS:
            obs.wait_for(lambda c=c: any(s.lifecycle_state == ACTIVE for s in obs.status[c]
                                         if s.t >= t0), 20.0, f"{c} ACTIVE on its status")
        yield mode, run, obs
    finally:
        try:
            if run is not None:
                run.close()
                SystemRun.shm_clean()
        finally:
            obs.close()


def _seen(obs: Observer, prefix: str) -> Any:
    return lambda: any(m.data.startswith(prefix) for m in obs.topic_msgs["/faults/seen"])


def _alive_and_working(obs: Observer, run: SystemRun, value: float) -> None:
    """The rest of the system still works: sink answers a message, others beat."""
    t = time.monotonic()
    obs.publish("/faults/num", "std_msgs/msg/Float32", _float32(value))
    obs.wait_for(_seen(obs, f"/faults/num|{value!r}"), 10.0, f"sink to see {value}")
    for c in ("sink", "victim"):
        obs.wait_for(lambda c=c: obs.beating(c, t, 2), 5.0, f"{c} heartbeats")
    assert run.proc.poll() is None, run.output()[-3000:]


def _float32(v: float) -> Any:
    from std_msgs.msg import Float32

    return Float32(data=v)


def _string(s: str) -> Any:
    from std_msgs.msg import String

    return String(data=s)


def test_exception_in_subscription_callback(env: Any) -> None:
    """A poison message makes the input callback raise: component failure, the fallback
    ``fix`` runs, HEALTHY again, and the next messages are processed."""
    mode, run, obs = env
    t0 = time.monotonic()
    mark = obs.rosout_mark()
    obs.publish("/faults/cmd", "std_msgs/msg/String", _string("boom"), subscribers=2)
    fail = obs.wait_for(lambda: [s for s in obs.status["sink"] if s.t >= t0
                                 and s.status == COMPONENT_FAIL], 10.0, "sink failure status")
    assert "input /faults/cmd: RuntimeError: poison message" in fail[0].msg
    obs.wait_for(lambda: obs.logged("sink: fixed", mark), 10.0, "the fix fallback")
    tf = fail[0].t
    obs.wait_for(lambda: any(s.status == HEALTHY for s in obs.status["sink"] if s.t > tf),
                 10.0, "sink HEALTHY again")
    _alive_and_working(obs, run, 1.5)


def test_exception_in_execution_step(env: Any) -> None:
    """stepper's ``_execution_step`` raises (armed by a hosted event): the status says so,
    the fallback ``fix`` recovers it, and it keeps stepping."""
    mode, run, obs = env
    t0 = time.monotonic()
    mark = obs.rosout_mark()
    obs.publish("/faults/cmd", "std_msgs/msg/String", _string("step_boom"), subscribers=2)
    fail = obs.wait_for(lambda: [s for s in obs.status["stepper"] if s.t >= t0
                                 and s.status == COMPONENT_FAIL], 10.0, "stepper failure")
    assert "_execution_step: RuntimeError: stepper: fault in step" in fail[0].msg
    tf = fail[0].t
    obs.wait_for(lambda: any(s.status == HEALTHY for s in obs.status["stepper"] if s.t > tf),
                 10.0, "stepper HEALTHY after fix")
    obs.wait_for(lambda: obs.logged("stepper: fixed (1)", mark), 10.0, "the fix logged")
    n = len(obs.topic_msgs["/faults/steps"])
    obs.wait_for(lambda: len(obs.topic_msgs["/faults/steps"]) >= n + 3, 5.0, "steps again")
    _alive_and_working(obs, run, 2.5)


def test_exception_in_an_action(env: Any) -> None:
    """An action that raises is recorded as failed (hosted event and Monitor event); the
    Monitor runs the next action of the list; the component keeps working."""
    mode, run, obs = env
    mark = obs.rosout_mark()
    obs.publish("/faults/cmd", "std_msgs/msg/String", _string("act_boom"), subscribers=2)
    (rec,) = run.wait_trace("act_boom", 10.0)
    assert rec["ok"] is False and rec["owner"] == "sink"
    assert "explode() on purpose" in rec["actions"][0]["message"]
    obs.publish("/faults/cmd", "std_msgs/msg/String", _string("act_boom2"))
    (rec,) = run.wait_trace("act_boom_mixed", 10.0)
    first, second = rec["actions"]
    assert first["ok"] is False and "explode() on purpose" in first["message"], first
    assert second["ok"] is True, second
    obs.wait_for(lambda: obs.logged("after explode", mark), 10.0, "the log after the failure")
    _alive_and_working(obs, run, 3.5)


def test_exception_in_a_fallback(env: Any) -> None:
    """fragile's only fallback raises: 2 attempts, then give-up and its on_giveup log; the
    failure stays reported (no retry storm) and the rest of the system keeps running."""
    mode, run, obs = env
    mark = obs.rosout_mark()
    t0 = time.monotonic()
    obs.publish("/faults/cmd", "std_msgs/msg/String", _string("fragile"), subscribers=2)
    obs.wait_for(lambda: any(s.status == COMPONENT_FAIL for s in obs.status["fragile"]
                             if s.t >= t0), 10.0, "fragile failure")
    obs.wait_for(lambda: obs.logged("fragile gave up", mark), 15.0, "on_giveup log")
    attempts = [line for line in obs.rosout[mark:] if "fragile: bad_fix attempt" in line]
    assert len(attempts) == 2, attempts
    assert wait_until(lambda: obs.statuses("fragile", time.monotonic() - 0.6), 5.0)
    assert obs.statuses("fragile")[-1].status == COMPONENT_FAIL
    _alive_and_working(obs, run, 4.5)


def test_nan_empty_and_huge_messages(env: Any) -> None:
    """NaN, an empty String and a ~20 MB Image reach a component and event conditions:
    the component decodes them and stays HEALTHY; on-any events fire, comparisons with NaN
    are false, and the system works normally afterwards."""
    import numpy as np
    from sensor_msgs.msg import Image

    mode, run, obs = env
    mark = obs.rosout_mark()
    t0 = time.monotonic()
    obs.publish("/faults/num", "std_msgs/msg/Float32", _float32(math.nan), subscribers=2)
    obs.wait_for(_seen(obs, "/faults/num|nan"), 10.0, "sink to decode NaN")
    obs.wait_for(lambda: obs.logged("num any nan", mark), 10.0, "on-any event with NaN")
    obs.publish("/faults/cmd", "std_msgs/msg/String", _string(""))
    obs.wait_for(_seen(obs, "/faults/cmd|''"), 10.0, "sink to see the empty String")
    obs.wait_for(lambda: obs.logged("empty string seen", mark), 10.0, "empty-string event")
    h, w = 2500, 2800  # rgb8: 21 MB
    img = Image(height=h, width=w, encoding="rgb8", step=w * 3)
    img.data = np.full(h * w * 3, 7, dtype=np.uint8).tobytes()
    obs.publish("/faults/img", "sensor_msgs/msg/Image", img, subscribers=2)
    obs.wait_for(_seen(obs, f"/faults/img|shape={h}x{w}x3"), 30.0, "sink to decode 21 MB")
    obs.wait_for(lambda: obs.logged(f"image {h}x{w} rgb8", mark), 30.0, "image event")
    obs.publish("/faults/num", "std_msgs/msg/Float32", _float32(5.0))
    obs.wait_for(lambda: obs.logged("num low 5.0", mark), 10.0, "normal firing after junk")
    assert not obs.logged("num low nan", mark), "NaN < 20 must be false"
    assert [r for r in run.trace_records("num_low") if "nan" in str(r["values"]).lower()] == []
    assert all(s.status == HEALTHY for s in obs.statuses("sink", t0)), obs.statuses("sink", t0)
    _alive_and_working(obs, run, 6.5)


def test_service_that_never_answers(env: Any) -> None:
    """call_service to a server that accepts and never replies: the Monitor keeps
    handling other events meanwhile, the call ends in a timeout error in the trace, and
    the next action of the event still runs."""
    mode, run, obs = env
    mark = obs.rosout_mark()
    obs.publish("/faults/cmd", "std_msgs/msg/String", _string("call"), subscribers=2)
    obs.wait_for(lambda: obs.black_hole_calls >= 1, 15.0, "the call to reach the server")
    t_call = time.monotonic()
    obs.publish("/faults/cmd", "std_msgs/msg/String", _string("after"))
    obs.wait_for(lambda: obs.logged("monitor still alive", mark), 3.0,
                 "another event while the call hangs")
    (rec,) = run.wait_trace("call_black_hole", 15.0)
    waited = time.monotonic() - t_call
    first, second = rec["actions"]
    assert first["ok"] is False and "no answer within 5 s" in first["message"], first
    assert 4.5 <= first["duration"] < 8.0 and waited < 10.0, (first, waited)
    assert second["ok"] is True
    obs.wait_for(lambda: obs.logged("black hole call ended", mark), 5.0, "the next action")


def test_hung_component(env: Any) -> None:
    """hanger blocks its executor. threads: its heartbeat stops, the others keep beating,
    ExecuteMethod to it times out (from outside and from a Monitor event, whose next action
    still runs). processes: the supervisor sees the silence, SIGKILLs and restarts it."""
    mode, run, obs = env
    old_pid = run.pid_of("hanger")
    mark = obs.rosout_mark()
    obs.publish("/faults/cmd", "std_msgs/msg/String", _string("hang"), subscribers=2)
    obs.wait_for(lambda: obs.logged("hanger: blocking the executor", mark), 10.0, "the hang")
    if mode == "threads":
        t_hang = time.monotonic()
        obs.wait_for(lambda: obs.beating("victim", t_hang + 1.5, 2), 10.0, "victim beating")
        assert obs.statuses("hanger", t_hang + 0.5) == [], "a hung executor cannot beat"
        t0 = time.monotonic()
        assert obs.execute_method("hanger", "ping", timeout=2.0) is None
        assert time.monotonic() - t0 < 4.0
        obs.publish("/faults/cmd", "std_msgs/msg/String", _string("poke"))
        (rec,) = run.wait_trace("poke", 15.0)
        first, second = rec["actions"]
        assert first["ok"] is False and "hanger.ping" in first["action"], first
        assert second["ok"] is True
        obs.wait_for(lambda: obs.logged("poked hanger", mark), 5.0, "the log after it")
    else:
        new_pid = wait_until(lambda: (p := run.pid_of("hanger")) != old_pid and p, 20.0)
        assert new_pid and new_pid != old_pid, run.output()[-3000:]
        assert wait_until(lambda: not pid_alive(old_pid), 5.0), "the hung process was killed"
        t1 = time.monotonic()
        obs.wait_for(lambda: [s for s in obs.status["hanger"] if s.t >= t1
                              and s.lifecycle_state == ACTIVE], 20.0, "hanger ACTIVE again")
        obs.publish("/faults/cmd", "std_msgs/msg/String", _string("poke"))
        (rec,) = run.wait_trace("poke", 15.0)
        assert rec["ok"] is True, (rec, run.output()[-3000:])
    _alive_and_working(obs, run, 7.5)


def _restarted(run: SystemRun, obs: Observer, name: str, old_pid: int) -> int:
    new_pid = wait_until(lambda: (p := run.pid_of(name)) not in (None, old_pid) and p, 20.0)
    assert new_pid, f"{name} not restarted:\n{run.output()[-3000:]}"
    t1 = time.monotonic()
    obs.wait_for(lambda: [s for s in obs.status[name] if s.t >= t1
                          and s.lifecycle_state == ACTIVE], 20.0, f"{name} ACTIVE again")
    assert wait_until(lambda: not pid_alive(old_pid), 5.0)
    return new_pid


def test_sigstop_then_kill9_of_a_component(env: Any) -> None:
    """processes: SIGSTOP (hang) → killed and restarted; kill -9 → restarted; the other
    components keep their processes and keep beating. threads: not applicable (one
    process); checked that the victim's pid is the launcher's."""
    mode, run, obs = env
    pid = run.pid_of("victim")
    if mode == "threads":
        assert pid in (None, run.proc.pid)
        return
    sink_pid = run.pid_of("sink")
    assert pid and pid != run.proc.pid
    os.kill(pid, signal.SIGSTOP)
    assert wait_until(lambda: proc_state(pid) in ("T", ""), 2.0)
    pid2 = _restarted(run, obs, "victim", pid)
    os.kill(pid2, signal.SIGKILL)
    _restarted(run, obs, "victim", pid2)
    assert run.pid_of("sink") == sink_pid and pid_alive(sink_pid)
    _alive_and_working(obs, run, 8.5)


def test_execute_method_reaches_only_registered_actions(env: Any) -> None:
    """Over ROS, names that are methods but not registered actions are refused."""
    mode, run, obs = env
    for name in ("__init__", "destroy_node", "_execution_step", "get_logger",
                 "_report_exception", "__class__", "trigger_shutdown", ""):
        resp = obs.execute_method("sink", name, timeout=5.0)
        assert resp is not None, name
        assert resp.success is False and resp.error_msg.startswith("unknown action"), (
            name, resp.error_msg)
    resp = obs.execute_method("sink", "ping", timeout=5.0)
    assert resp is not None and resp.success and resp.response_json == "true"
    assert run.pid_of("sink") in (None, run.proc.pid) or pid_alive(run.pid_of("sink") or 0)


def test_topic_data_is_text_not_code(env: Any, tmp_path: Any) -> None:
    """A message carrying code and ``${...}`` is logged verbatim by a live-value action."""
    mode, run, obs = env
    mark = obs.rosout_mark()
    flag = tmp_path / "pwned"
    payload = f"echo:__import__('os').system('touch {flag}') ${{cmd.data}} {{0.__class__}}"
    obs.publish("/faults/cmd", "std_msgs/msg/String", _string(payload), subscribers=2)
    obs.wait_for(lambda: obs.logged(f"echo {payload}", mark), 10.0, "the verbatim echo")
    assert not flag.exists()


def _cmdline(pid: int) -> list[str]:
    try:
        with open(f"/proc/{pid}/cmdline", "rb") as fh:
            return [a.decode(errors="replace") for a in fh.read().split(b"\0") if a]
    except OSError:
        return []


def test_zz_kill9_of_the_launcher_takes_everything_down(env: Any) -> None:
    """Last (it ends the system): SIGKILL the launcher; every process of its tree is
    gone within a deadline (PDEATHSIG in processes mode)."""
    mode, run, obs = env
    tree = run.alive_tree()
    if mode == "processes":
        assert len(tree) >= 1 + len(COMPONENTS), tree
    for pid in tree:  # subprocesses never go through a shell
        argv = _cmdline(pid)
        assert argv and os.path.basename(argv[0]) not in {"sh", "bash", "dash", "zsh"}, argv
        assert "-c" not in argv[1:2], argv
    os.kill(run.proc.pid, signal.SIGKILL)
    run.proc.wait(timeout=10)
    left = wait_until(lambda: not [p for p in tree if pid_alive(p)], 10.0)
    assert left, f"survived the launcher: {[p for p in tree if pid_alive(p)]}"
