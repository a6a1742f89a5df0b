"""The warm spare (``launch.spare``) of a real ``sugar run`` in processes mode, seen from
outside: a kill -9 and a hang (SIGSTOP) are recovered by the spare process (the new
component pid is the spare's), which is ACTIVE and publishing again at an outside
subscriber; a new spare follows; no spare survives the end of ``sugar run`` (SIGINT,
SIGTERM, ``--duration``, SIGKILL of the launcher); ``spare: false`` starts none.

Spares are recognised by their command line (``sugarcoat.launch.executable --standby FD
--parent-pid PID``, ``--ready`` once warm); a spare that took over shows the component's
command line (``--description``), which is how the harness finds component pids.
"""

from __future__ import annotations

import os
import signal
import subprocess
import time
from pathlib import Path
from typing import Any

import pytest

from sugarcoat.testing import spares_of
from tests.reliability.harness import REPO, SystemRun
from tests.reliability.observer import Observer
from tests.reliability.procs import SUGAR, SYSTEMS, kill_tree, pid_alive, wait_until

pytestmark = [pytest.mark.ros, pytest.mark.slow, pytest.mark.timeout(240),
              pytest.mark.xdist_group("rel-spare")]

NAME = "sp_battery"
TOPIC = "/spare/level"
ACTIVE = 3


def _argv(pid: int) -> list[str]:
    try:
        with open(f"/proc/{pid}/cmdline", "rb") as fh:
            return [a.decode(errors="replace") for a in fh.read().split(b"\0") if a]
    except OSError:
        return []


@pytest.fixture(scope="module")
def system() -> Any:
    obs = Observer([NAME], topics={TOPIC: "std_msgs/msg/Float32"}, name="spare_observer")
    run = None
    try:
        run = SystemRun("spare.yaml", "processes", [NAME])
        yield run, obs
    finally:
        try:
            if run is not None:
                run.close()  # SIGINT; fails when any process of its tree (a spare) is left
                SystemRun.shm_clean()
        finally:
            obs.close()


def _back_through_the_spare(run: SystemRun, obs: Observer, old: int, spare: int,
                            t1: float) -> None:
    new = wait_until(lambda: (p := run.pid_of(NAME)) not in (None, old) and p, 20.0)
    assert new == spare, (new, spare, run.output()[-3000:])
    assert wait_until(lambda: not pid_alive(old), 5.0), "the old process was killed"
    obs.wait_for(lambda: [s for s in obs.status[NAME] if s.t >= t1
                          and s.lifecycle_state == ACTIVE], 20.0, "ACTIVE again")
    seen = len(obs.topic_msgs[TOPIC])
    obs.wait_for(lambda: len(obs.topic_msgs[TOPIC]) > seen, 20.0, "data again")
    assert run.pid_of(NAME) == spare  # the data is the spare's: no other process took over


def test_kill9_is_recovered_by_the_spare(system: Any) -> None:
    run, obs = system
    spare = wait_until(lambda: spares_of(run.proc.pid), 30.0)
    assert spare and len(spare) == 1, spare
    old = run.pid_of(NAME)
    assert old and old not in spare
    t1 = time.monotonic()
    os.kill(old, signal.SIGKILL)
    _back_through_the_spare(run, obs, old, spare[0], t1)
    # a new spare follows, once the recovery is over
    again = wait_until(lambda: [p for p in spares_of(run.proc.pid) if p != spare[0]], 30.0)
    assert again and run.pid_of(NAME) == spare[0], again


def test_hang_is_recovered_by_the_spare(system: Any) -> None:
    run, obs = system
    spare = wait_until(lambda: spares_of(run.proc.pid), 30.0)
    assert spare, run.output()[-3000:]
    old = run.pid_of(NAME)
    assert old
    t1 = time.monotonic()
    os.kill(old, signal.SIGSTOP)
    try:
        _back_through_the_spare(run, obs, old, spare[0], t1)
    finally:
        if pid_alive(old):
            os.kill(old, signal.SIGKILL)


def _variant(tmp_path: Path, tag: str, launch: str = "") -> Path:
    """spare.yaml as another system (``spare_<tag>``, component ``sp_<tag>``): it may run
    beside the module's system (same domain) without a name clash."""
    text = (SYSTEMS / "spare.yaml").read_text(encoding="utf-8")
    text = text.replace("name: spare\n", f"name: spare_{tag}\n").replace(
        "sp_battery:", f"sp_{tag}:").replace("/spare/level", f"/spare_{tag}/level")
    text = text.replace("  mode: processes\n", f"  mode: processes\n{launch}")
    path = tmp_path / f"spare_{tag}.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def _sugar_run(path: Path, *extra: str) -> subprocess.Popen[str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(REPO), env.get("PYTHONPATH")]))
    return subprocess.Popen([SUGAR, "run", str(path), "--no-live", *extra], env=env, cwd=REPO,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, text=True,
                            start_new_session=True)


@pytest.mark.parametrize("end", ["sigterm", "duration", "sigkill"])
def test_no_spare_outlives_sugar_run(end: str, tmp_path: Path) -> None:
    extra = ("--duration", "25") if end == "duration" else ()
    proc = _sugar_run(_variant(tmp_path, end), *extra)
    seen: list[int] = []
    try:
        seen = wait_until(lambda: spares_of(proc.pid), 22.0) or []
        assert seen, "no spare appeared"
        if end == "sigterm":
            proc.send_signal(signal.SIGTERM)
        elif end == "sigkill":
            proc.kill()
        code = proc.wait(timeout=40.0)
        assert code == (-signal.SIGKILL if end == "sigkill" else 0), code
        assert wait_until(lambda: not [p for p in seen if pid_alive(p)], 10.0), seen
    finally:
        kill_tree(proc, set(seen))
        SystemRun.shm_clean()


def test_spare_false_starts_none(tmp_path: Path) -> None:
    """With ``launch.spare: false`` no spare is started, not after the bring-up and not
    after a recovery (which is a cold spawn)."""
    run = SystemRun(_variant(tmp_path, "off", "  spare: false\n"), "processes", ["sp_off"])
    try:
        old = run.pid_of("sp_off")
        assert old
        os.kill(old, signal.SIGKILL)
        new = wait_until(lambda: (p := run.pid_of("sp_off")) not in (None, old) and p, 20.0)
        assert new and "--description" in _argv(new)
        # a spare would follow the recovery within ~1 s + its start; none does
        t_end = time.monotonic() + 5.0
        while time.monotonic() < t_end:
            assert spares_of(run.proc.pid, ready=False) == []
            time.sleep(0.1)
        assert run.state_of("sp_off") is not None
    finally:
        run.close()
        SystemRun.shm_clean()
