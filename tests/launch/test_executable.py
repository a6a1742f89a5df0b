"""The component executable as a real process: arguments, parent checks, signals."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import pytest

from sugarcoat.launch.executable import load_description_text, set_parent_death_signal
from tests.launch.helpers import REPO, TEST_NODE, pid_alive, wait_until

pytestmark = pytest.mark.ros


def _run(args: list[str], **kw) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=str(REPO))
    return subprocess.Popen(  # noqa: S603
        [sys.executable, "-m", "sugarcoat.launch.executable", *args], cwd=REPO, env=env,
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, **kw)


def test_prctl_available():
    assert set_parent_death_signal(0) is True  # 0 clears it again for this test process


def test_description_from_file(tmp_path):
    path = tmp_path / "d.json"
    path.write_text('{"a": 1}')
    assert load_description_text(f"@{path}") == '{"a": 1}'
    assert load_description_text('{"b": 2}') == '{"b": 2}'


def test_wrong_parent_pid_exits_at_once():
    desc = json.dumps({"name": "exe_orphan", "component_type": TEST_NODE})
    proc = _run(["--description", desc, "--parent-pid", "1"])
    assert proc.wait(10) == 0


@pytest.mark.parametrize(("desc", "code", "text"), [
    ("{not json", 2, "not valid JSON"),
    (json.dumps({"name": "x", "component_type": "tests.launch.nope:X"}), 3, "cannot import"),
])
def test_bad_descriptions_exit_codes(desc, code, text):
    proc = _run(["--description", desc])
    _, err = proc.communicate(timeout=20)
    assert proc.returncode == code
    assert text in err.decode()


def test_sigterm_ends_a_running_component(tmp_path):
    rec = tmp_path / "rec.jsonl"
    desc = json.dumps({"name": "exe_term", "component_type": TEST_NODE,
                       "config": {"record": str(rec)}})
    proc = _run(["--description", desc, "--parent-pid", str(os.getpid())])
    try:
        # the node is up when its first heartbeat can be produced; we just wait for
        # the interpreter to have built the node (a record is written on shutdown)
        assert wait_until(lambda: proc.poll() is None and _has_node_thread(proc.pid), 15.0)
        proc.send_signal(signal.SIGTERM)
        t0 = time.monotonic()
        assert proc.wait(10) == 0
        assert time.monotonic() - t0 < 5.0
        assert '"cb": "shutdown"' in rec.read_text()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(5)


def _has_node_thread(pid: int) -> bool:
    """Fast DDS threads exist once the node (its participant) is built."""
    try:
        return len(os.listdir(f"/proc/{pid}/task")) >= 10
    except OSError:
        return False


def test_parent_death_kills_component(tmp_path):
    """An intermediate parent starts the component, then dies by SIGKILL."""
    desc = json.dumps({"name": "exe_orphan2", "component_type": TEST_NODE})
    code = (
        "import os, subprocess, sys, time\n"
        "p = subprocess.Popen([sys.executable, '-m', 'sugarcoat.launch.executable',"
        f" '--description', {desc!r}, '--parent-pid', str(os.getpid())])\n"
        "print(p.pid, flush=True)\n"
        "time.sleep(60)\n"
    )
    env = dict(os.environ, PYTHONPATH=str(REPO))
    mid = subprocess.Popen([sys.executable, "-c", code], cwd=REPO, env=env,  # noqa: S603
                           stdout=subprocess.PIPE)
    child = int(mid.stdout.readline())
    try:
        assert wait_until(lambda: _has_node_thread(child), 15.0)
        mid.kill()
        mid.wait(5)
        assert wait_until(lambda: not pid_alive(child), 5.0)
    finally:
        if pid_alive(child):
            os.kill(child, signal.SIGKILL)


def test_exit_now_runs_atexit_handlers_flushes_and_keeps_the_code(tmp_path) -> None:
    """The component process skips the interpreter's teardown, not what must run."""
    import subprocess
    import sys

    mark = tmp_path / "atexit.txt"
    code = (
        "import atexit, logging, sys\n"
        "from sugarcoat.launch.executable import exit_now\n"
        f"atexit.register(lambda: open({str(mark)!r}, 'w').write('ran'))\n"
        "logging.basicConfig(stream=sys.stderr)\n"
        "logging.getLogger('x').warning('logged')\n"
        "print('buffered', end='')\n"
        "exit_now(3)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=60, check=False)
    assert out.returncode == 3, out.stderr
    assert out.stdout == "buffered"
    assert "logged" in out.stderr
    assert mark.read_text() == "ran"
