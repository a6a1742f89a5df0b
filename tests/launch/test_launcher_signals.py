"""The launcher as its own process: SIGINT/SIGTERM/SIGKILL leave nothing behind."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from sugarcoat.testing import spares_of
from tests.launch.helpers import REPO, children_of, pid_alive, wait_until

pytestmark = [pytest.mark.ros, pytest.mark.slow]
SCRIPT = Path(__file__).with_name("run_launcher.py")


class Run:
    """A launcher subprocess; killed (with everything it spawned) on close."""

    def __init__(self, tmp: Path, mode: str, **opts: object) -> None:
        self.ready = tmp / "ready.json"
        env = dict(os.environ, PYTHONPATH=str(REPO))
        self.proc = subprocess.Popen(  # noqa: S603
            [sys.executable, str(SCRIPT), mode, str(self.ready), json.dumps(opts)],
            cwd=REPO, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        self.children: list[int] = []

    def wait_ready(self, timeout: float = 30.0) -> dict:
        assert wait_until(lambda: self.ready.exists() or self.proc.poll() is not None,
                          timeout), "launcher not ready in time"
        assert self.ready.exists(), self.proc.communicate(timeout=5)
        info = json.loads(self.ready.read_text())
        self.children = [p for p in info["components"].values() if p != self.proc.pid]
        return info

    def finish(self, timeout: float = 20.0) -> tuple[int, str, str]:
        out, err = self.proc.communicate(timeout=timeout)
        return self.proc.returncode, out.decode(), err.decode()

    def close(self) -> None:
        for pid in [*self.children, *children_of(self.proc.pid)]:
            if pid_alive(pid):
                os.kill(pid, signal.SIGKILL)
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait(5)


@pytest.fixture
def run(tmp_path):
    runs: list[Run] = []

    def start(mode: str, **opts: object) -> Run:
        runs.append(Run(tmp_path, mode, **opts))
        return runs[-1]

    yield start
    for r in runs:
        r.close()


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_signal_shuts_processes_down_cleanly(run, sig):
    r = run("processes")
    info = r.wait_ready()
    # (a warm spare may be there too: it is started once the bring-up is over)
    assert len(r.children) == 3 and set(r.children) == set(children_of(info["pid"])) - set(
        spares_of(info["pid"], ready=False))
    r.proc.send_signal(sig)
    code, out, err = r.finish()
    assert code == 0, err
    assert json.loads(out.strip().splitlines()[-1]) == {"reason": "signal", "unclean": []}, err
    assert not [p for p in r.children if pid_alive(p)]


def test_sigkill_of_launcher_kills_children(run):
    r = run("processes")
    r.wait_ready()
    r.proc.kill()
    r.proc.wait(5)
    assert wait_until(lambda: not [p for p in r.children if pid_alive(p)], 5.0), \
        [p for p in r.children if pid_alive(p)]


def test_second_sigint_escalates(run, tmp_path):
    rec = tmp_path / "rec.jsonl"
    r = run("processes", shutdown_grace=30.0,
            config={"l_c": {"deactivate_delay": 60.0, "record": str(rec)}})
    r.wait_ready()
    r.proc.send_signal(signal.SIGINT)
    # the orderly shutdown is under way: l_c is stuck inside on_deactivate
    assert wait_until(lambda: '"deactivate", "phase": "begin"' in (
        rec.read_text() if rec.exists() else ""), 10.0)
    t0 = time.monotonic()
    r.proc.send_signal(signal.SIGINT)
    code, out, err = r.finish(timeout=10.0)
    assert time.monotonic() - t0 < 5.0
    assert code == 0, (code, err[-6000:])
    assert json.loads(out.strip().splitlines()[-1])["reason"] == "escalated"
    assert not [p for p in r.children if pid_alive(p)]


def test_threads_mode_sigint(run):
    r = run("threads")
    info = r.wait_ready()
    assert set(info["components"].values()) == {info["pid"]}
    r.proc.send_signal(signal.SIGINT)
    code, _, err = r.finish()
    assert code == 0, err


def test_activation_timeout_exits_1_naming_component(run):
    r = run("processes", activation_timeout=6.0, shutdown_grace=1.0,
            config={"l_c": {"activate_delay": 30.0}})
    code, _, err = r.finish(timeout=30.0)
    assert code == 1
    assert "'l_c'" in err and "activating" in err
    assert children_of(r.proc.pid) == []
