"""Shutdown while components are stuck: Ctrl-C (SIGINT) to ``sugar run`` still ends
everything within a deadline, without a traceback, leaving no process behind.

threads: a component's executor thread blocked for good (it ignores deactivate, destroy
and shutdown). processes: the same, plus a SIGSTOPped component process.
"""

from __future__ import annotations

import os
import signal
import time
from typing import Any

import pytest

from tests.reliability.harness import SystemRun
from tests.reliability.observer import Observer
from tests.reliability.procs import pid_alive, wait_until

pytestmark = [pytest.mark.ros, pytest.mark.slow, pytest.mark.timeout(120)]

COMPONENTS = ["hanger", "victim"]


@pytest.mark.parametrize("mode", [
    pytest.param("threads", marks=pytest.mark.xdist_group("rel-shutdown-threads")),
    pytest.param("processes", marks=pytest.mark.xdist_group("rel-shutdown-processes")),
])
def test_sigint_with_stuck_components(mode: str) -> None:
    from std_msgs.msg import String

    obs = Observer(COMPONENTS, name=f"shutdown_observer_{mode}")
    run: Any = None
    try:
        run = SystemRun("stuck.yaml", mode, COMPONENTS)
        mark = obs.rosout_mark()
        obs.publish("/stuck/cmd", "std_msgs/msg/String", String(data="hang"))
        obs.wait_for(lambda: obs.logged("hanger: blocking the executor", mark), 10.0,
                     "the hang")
        if mode == "processes":
            victim = run.pid_of("victim")
            assert victim
            os.kill(victim, signal.SIGSTOP)
        tree = run.alive_tree()
        t0 = time.monotonic()
        os.kill(run.proc.pid, signal.SIGINT)
        rc = run.proc.wait(timeout=30)
        took = time.monotonic() - t0
        out = run.final_output()
        assert rc in (0, 1), (rc, out[-3000:])
        assert took < 20.0, took
        assert "Traceback" not in out, out[-3000:]
        assert "stuck: stopped" in out, out[-3000:]
        assert wait_until(lambda: not [p for p in tree if pid_alive(p)], 10.0), (
            [p for p in tree if pid_alive(p)])
    finally:
        try:
            if run is not None:
                run.close()
                SystemRun.shm_clean()
        finally:
            obs.close()
