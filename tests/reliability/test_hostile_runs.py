"""Runs of their own for the hostile-peer cases (see test_hostile_peers.py): a module in
the current directory of ``sugar run`` (processes mode), two SIGINTs during a long restart
wait (threads mode), and the Python API's bounds.
"""

from __future__ import annotations

import math
import os
import signal
import subprocess
import time
from pathlib import Path

import pytest

from tests.reliability.harness import SystemRun, observed_run
from tests.reliability.observer import Observer
from tests.reliability.procs import SYSTEMS, pid_alive

pytestmark = [pytest.mark.ros, pytest.mark.slow, pytest.mark.timeout(240)]

COMPONENTS = ["stepper", "sink"]
INACTIVE = 2


def test_children_do_not_import_from_the_current_directory(tmp_path: Path) -> None:
    """A json.py in the directory ``sugar run`` starts in is never imported by a component
    process (they run with ``python -P``)."""
    marker = tmp_path / "shadowed"
    (tmp_path / "json.py").write_text(
        f"open({str(marker)!r}, 'a').write('imported\\n')\n"
        "raise ImportError('the shadowing json.py ran')\n")
    run = SystemRun(SYSTEMS / "hostile.yaml", "processes", COMPONENTS, cwd=tmp_path)
    try:
        assert all(run.pid_of(c) for c in COMPONENTS), run.output()[-2000:]
    finally:
        run.close()
    assert not marker.exists(), "a component imported json.py from the current directory"


def test_two_sigints_end_a_long_restart_wait() -> None:
    """threads mode: stepper is inside ``restart(wait_time=3000)``; two SIGINTs end
    ``sugar run`` within a few seconds."""
    with observed_run(Observer(COMPONENTS, name="hostile_sigint_observer"),
                      lambda: SystemRun("hostile.yaml", "threads", COMPONENTS)) as (run, obs):
        t0 = time.monotonic()
        resp = obs.execute_method("stepper", "restart", {"wait_time": 3000.0}, timeout=1.0,
                                  discovery_timeout=15.0)
        assert resp is None, resp  # it is waiting
        obs.wait_for(lambda: any(s.lifecycle_state == INACTIVE
                                 for s in obs.status["stepper"] if s.t >= t0), 10.0,
                     "stepper INACTIVE (inside the restart wait)")
        os.kill(run.proc.pid, signal.SIGINT)
        time.sleep(0.3)  # two distinct signals, as a user's two Ctrl-C
        t1 = time.monotonic()
        if run.proc.poll() is None:
            os.kill(run.proc.pid, signal.SIGINT)
        try:
            run.proc.wait(timeout=8.0)
        except subprocess.TimeoutExpired:
            pytest.fail(f"sugar run still alive 8 s after the second SIGINT:\n"
                        f"{run.output()[-3000:]}")
        took = time.monotonic() - t1
        assert took < 8.0, took
        assert "Traceback" not in run.final_output(), run.output()[-3000:]
        assert not pid_alive(run.proc.pid)


def test_python_api_refuses_bad_restart_waits() -> None:
    """``sugarcoat.actions.restart(..., wait_time=)`` refuses what a peer is refused."""
    from sugarcoat.actions import restart
    from sugarcoat.errors import ActionError

    for bad in (-1, math.inf, math.nan, 1e9, "1"):
        with pytest.raises(ActionError, match="wait_time"):
            restart("stepper", wait_time=bad)
    assert restart("stepper", wait_time=3600).kwargs["wait_time"] == 3600.0


def test_python_api_refuses_nan_and_unbounded_timeouts_and_rates() -> None:
    """NaN passed ``timeout <= 0`` checks and behaved as 0; inf/1e9 rates busy-looped."""
    from sugarcoat.actions import publish_message, start
    from sugarcoat.errors import ActionError
    from sugarcoat.io.topic import Topic

    for bad in (math.nan, math.inf, -1.0, 0.0, 1e9):
        with pytest.raises(ActionError, match="timeout"):
            start("stepper", timeout=bad)
    topic = Topic(name="/hostile/x", msg_type="Float32")
    for rate in (math.nan, math.inf, 1e9, 0.0, 1e-300):
        with pytest.raises(ActionError, match="publish_rate"):
            publish_message(topic, 1.0, publish_rate=rate)
    for period in (math.nan, math.inf, -2.0, 1e12):
        with pytest.raises(ActionError, match="publish_period"):
            publish_message(topic, 1.0, publish_rate=1.0, publish_period=period)
    assert start("stepper", timeout=5).kwargs["timeout"] == 5.0


STUCK_DEACTIVATE = """
version: 1
name: stuck_deactivate
launch: {activation_timeout: 30.0, restart: {policy: never}}
components:
  hanger:
    type: tests.reliability.faulty:Hanger
    config: {loop_rate: 10.0, block_deactivate: true}
  victim:
    type: demo.flaky
    config: {loop_rate: 5.0, fail_after: 0.0}
"""


@pytest.mark.parametrize("stuck", ["step", "deactivate"])
def test_two_sigints_end_threads_mode_whatever_a_worker_does(stuck: str,
                                                               tmp_path: Path) -> None:
    """threads mode, a thread of the launcher blocked for good in user code (a step that
    ignores deactivate, destroy and shutdown, or a deactivation that never returns, in a
    non-daemon worker the interpreter would join at exit): the second SIGINT ends
    ``sugar run`` within a few seconds (the process exits 3 s after the escalation)."""
    system: str | Path = "stuck.yaml"
    if stuck == "deactivate":
        system = tmp_path / "stuck_deactivate.yaml"
        system.write_text(STUCK_DEACTIVATE)
    with observed_run(Observer(["hanger", "victim"], name=f"hostile_stuck_observer_{stuck}"),
                      lambda: SystemRun(system, "threads", ["hanger", "victim"])) as (run, obs):
        resp = obs.execute_method("hanger", "hang_now", discovery_timeout=15.0)
        assert resp is not None and resp.success, resp
        mark = obs.rosout_mark()
        os.kill(run.proc.pid, signal.SIGINT)
        if stuck == "deactivate":
            obs.wait_for(lambda: obs.logged("hanger: blocking the deactivation", mark),
                         10.0, "the blocked deactivation")
        else:
            time.sleep(0.3)  # two distinct signals, as a user's two Ctrl-C
        t1 = time.monotonic()
        if run.proc.poll() is None:
            os.kill(run.proc.pid, signal.SIGINT)
        try:
            run.proc.wait(timeout=8.0)
        except subprocess.TimeoutExpired:
            pytest.fail("sugar run still alive 8 s after the second SIGINT")
        assert time.monotonic() - t1 < 8.0
        assert "Traceback" not in run.final_output(), run.output()[-3000:]


def test_a_restart_wait_in_processes_mode_is_not_a_hang() -> None:
    """processes mode: ``restart(wait_time=3)`` over ExecuteMethod runs in the component's
    only executor thread; it keeps beating, so the supervisor (1 s hang timeout) does not
    kill it, and it is ACTIVE again afterwards in the same process."""
    with observed_run(Observer(COMPONENTS, name="hostile_wait_observer"),
                      lambda: SystemRun(SYSTEMS / "hostile.yaml", "processes",
                                        COMPONENTS)) as (run, obs):
        pid = run.pid_of("stepper")
        assert pid
        t0 = time.monotonic()
        resp = obs.execute_method("stepper", "restart", {"wait_time": 3.0}, timeout=15.0,
                                  discovery_timeout=15.0)
        assert resp is not None and resp.success, resp
        assert time.monotonic() - t0 >= 2.9
        waiting = [s for s in obs.statuses("stepper", t0) if s.lifecycle_state == INACTIVE]
        assert len(waiting) >= 4, waiting  # it beat while it waited
        assert run.pid_of("stepper") == pid, run.output()[-3000:]
        obs.wait_for(lambda: any(s.lifecycle_state == 3 for s in obs.status["stepper"]
                                 if s.t >= t0 + 2.9), 10.0, "stepper ACTIVE again")


@pytest.mark.parametrize("mode", ["threads", "processes"])
def test_a_system_file_restart_waits_and_a_long_wait_does_not_delay_shutdown(
        mode: str) -> None:
    """``{action: restart, wait_time: 2.0}`` under ``sugar run`` waits 2 s between
    deactivate and activate (the wait was dropped on the way to the launcher); one SIGINT
    during a 3000 s wait still ends the run within the usual shutdown time."""
    from std_msgs.msg import String

    with observed_run(Observer(COMPONENTS, name=f"hostile_filewait_observer_{mode}"),
                      lambda: SystemRun(SYSTEMS / "hostile.yaml", mode, COMPONENTS)) as (run, obs):
        # "ready" is the launcher's word: the observer hears a new process only once DDS
        # discovery matched them, which can be after the restart below has begun; without
        # its ACTIVE beats first, the deactivation's status could be missed and the gap
        # measured from a later INACTIVE beat
        obs.wait_for(lambda: sum(s.lifecycle_state == 3 for s in obs.status["stepper"]) >= 2,
                     15.0, "stepper ACTIVE heartbeats")
        t0 = time.monotonic()
        obs.publish("/hostile/big", "std_msgs/msg/String", String(data="restart-wait"),
                    subscribers=2)
        obs.wait_for(lambda: any(s.lifecycle_state == INACTIVE for s in obs.status["stepper"]
                                 if s.t >= t0), 15.0, "stepper INACTIVE")
        off = next(s for s in obs.statuses("stepper", t0) if s.lifecycle_state == INACTIVE)
        obs.wait_for(lambda: any(s.lifecycle_state == 3 for s in obs.status["stepper"]
                                 if s.t > off.t), 15.0, "stepper ACTIVE again")
        on = next(s for s in obs.statuses("stepper", off.t) if s.lifecycle_state == 3)
        # on the stepper's own send times: an arrival here may be late, the sending not
        assert off.stamp is not None and on.stamp is not None, (off, on)
        assert on.stamp - off.stamp >= 1.8, (on.stamp - off.stamp, on.t - off.t)
        t1 = time.monotonic()
        obs.publish("/hostile/big", "std_msgs/msg/String", String(data="restart-long"))
        obs.wait_for(lambda: any(s.lifecycle_state == INACTIVE for s in obs.status["stepper"]
                                 if s.t >= t1), 15.0, "stepper INACTIVE (long wait)")
        t2 = time.monotonic()
        os.kill(run.proc.pid, signal.SIGINT)
        try:
            run.proc.wait(timeout=15.0)
        except subprocess.TimeoutExpired:
            pytest.fail(f"sugar run still alive 15 s after SIGINT:\n{run.output()[-3000:]}")
        assert time.monotonic() - t2 < 15.0
        assert "Traceback" not in run.final_output(), run.output()[-3000:]
