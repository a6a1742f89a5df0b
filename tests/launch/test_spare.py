"""Warm spares (``sugarcoat.launch.spare``), real processes and real DDS: a spare is on
the graph as a hidden placeholder node, reads a bounded go message, ends (with its
participant's goodbye) when its launcher side goes, and — in a processes-mode Launcher —
becomes the respawned component in the environment it was started with (its participant
binds the ports of the participant id of that environment's transport profile)."""

from __future__ import annotations

import os
import re
import signal
import time
from pathlib import Path

import pytest

from sugarcoat.launch.launcher import Launcher
from sugarcoat.launch.policy import RestartPolicy
from sugarcoat.launch.spare import MAX_GO_BYTES, SparePool
from tests.launch.helpers import children_import_tests, pid_alive, spec, wait_until

pytestmark = [pytest.mark.ros, pytest.mark.slow]


@pytest.fixture(autouse=True)
def _children_import_tests():
    with children_import_tests():
        yield


@pytest.fixture
def pool():
    p = SparePool(1)
    yield p
    p.reap()


def _ready(pool: SparePool, timeout: float = 30.0) -> int:
    pids = wait_until(lambda: (pool.poll(), pool.pids(ready_only=True))[1], timeout)
    assert pids, f"no ready spare: {pool.spares}"
    return pids[0]


def _sockets(pid: int) -> list[str]:
    out = []
    for fd in Path(f"/proc/{pid}/fd").iterdir():
        try:
            target = os.readlink(fd)
        except OSError:
            continue
        if target.startswith("socket:") or "fastrtps" in target or "fastdds" in target:
            out.append(target)
    return out


def _udp_ports(pid: int) -> set[int]:
    """The UDP ports the sockets of ``pid`` are bound to."""
    inodes = {t[len("socket:["):-1] for t in _sockets(pid) if t.startswith("socket:[")}
    ports = set()
    for table in ("/proc/net/udp", "/proc/net/udp6"):
        for line in Path(table).read_text().splitlines()[1:]:
            cols = line.split()
            if len(cols) > 9 and cols[9] in inodes:
                ports.add(int(cols[1].rsplit(":", 1)[1], 16))
    return ports


@pytest.fixture
def graph():
    import rclpy
    from rclpy.context import Context

    ctx = Context()
    rclpy.init(context=ctx)
    node = rclpy.create_node("spare_test_graph", context=ctx)
    yield lambda: {n for n, _ns in node.get_node_names_and_namespaces()}
    node.destroy_node()
    ctx.try_shutdown()


def test_a_spare_is_on_the_graph_and_ends_with_its_launcher_side(pool, graph):
    pool.fill()
    pid = _ready(pool)
    argv = Path(f"/proc/{pid}/cmdline").read_bytes().split(b"\0")
    assert b"--standby" in argv and b"--ready" in argv
    # its participant exists (a hidden placeholder node) before any go
    name = f"_sugar_spare_{pid}"
    assert wait_until(lambda: name in graph(), 10.0), graph()
    spare = pool.spares[0]
    spare.sock.close()  # the launcher's side goes away
    assert wait_until(lambda: spare.proc.poll() is not None, 10.0)
    assert spare.proc.returncode == 0
    # it said goodbye (a vanished participant would stay for its lease, 20 s)
    assert wait_until(lambda: name not in graph(), 5.0), graph()


def test_an_oversized_go_message_is_refused(pool):
    pool.fill()
    _ready(pool)
    spare = pool.spares[0]
    spare.sock.setblocking(True)
    try:
        spare.sock.sendall(b"x" * (MAX_GO_BYTES + 1024))
    except OSError:
        pass  # it stopped reading and exited: as refused
    assert wait_until(lambda: spare.proc.poll() is not None, 10.0)
    assert spare.proc.returncode == 2
    assert not pool.go(spare, ["python", "x"]) and spare.proc.poll() is not None


def test_a_spare_of_another_environment_or_for_another_program_is_not_used(pool):
    pool.fill()
    _ready(pool)
    os.environ["SUGARCOAT_SPARE_TEST"] = "changed"
    try:
        assert pool.take() is None  # started while the launcher's environment was another
    finally:
        del os.environ["SUGARCOAT_SPARE_TEST"]
    spare = pool.take()
    assert spare is not None and pool.spares == []
    assert not pool.go(spare, ["/usr/bin/python3", "-m", "other", "x", "y"])
    assert wait_until(lambda: not pid_alive(spare.pid), 5.0)


def test_respawn_becomes_the_spare_with_the_respawn_environment():
    domain = int(os.environ.get("ROS_DOMAIN_ID", "0"))
    la = Launcher(activation_timeout=30.0, hang_timeout=1.0,
                  restart_policy=RestartPolicy("on-failure", max_restarts=10, backoff=0.0))
    la.add_pkg([spec("s_node")], multiprocessing=True)
    la.start()
    try:
        spares = la.backend.supervisor.spares
        assert spares is not None
        ready = wait_until(lambda: spares.pids(ready_only=True), 30.0)
        assert ready, spares.spares
        old = la.status()["s_node"].pid
        t0 = time.monotonic()
        os.kill(old, signal.SIGKILL)
        assert la.backend.wait_recovered("s_node", t0, 30.0)
        info = la.status()["s_node"]
        assert info.pid == ready[0] and info.lifecycle_state == "active"
        child = la.backend.supervisor.children["s_node"]
        spawn = [h for h in child.history if h["event"] == "spawn"][-1]
        assert spawn["pid"] == ready[0] and spawn["spare"] is True
        assert spawn["spare_age"] is not None and spawn["spare_age"] >= 0
        argv = Path(f"/proc/{info.pid}/cmdline").read_bytes().split(b"\0")
        assert b"--description" in argv and b"--standby" not in argv
        assert argv[argv.index(b"--autostart") + 1] == b"inactive"
        # Fast DDS read the profile of the spare's environment: the participant id given
        # when the spare was started decides its metatraffic unicast port
        assert child.env is not None
        profile = child.env.get("FASTRTPS_DEFAULT_PROFILES_FILE")
        if profile:
            pid_id = int(re.search(r"<participantID>(\d+)</participantID>",
                                   Path(profile).read_text())[1])
            port = 7400 + 250 * domain + 10 + 2 * pid_id
            assert wait_until(lambda: port in _udp_ports(info.pid), 5.0), (
                port, _udp_ports(info.pid))
        # a new spare follows the recovery
        again = wait_until(lambda: [p for p in spares.pids(ready_only=True) if p != info.pid],
                           30.0)
        assert again
    finally:
        la.stop()
    assert wait_until(lambda: not [p for p in [*ready, *(again or [])] if pid_alive(p)], 5.0)
    assert spares.spares == []


def test_spare_off_and_policy_never_keep_none():
    for kwargs in ({"spare": False},
                   {"restart_policy": RestartPolicy("never")}):
        la = Launcher(activation_timeout=30.0, **kwargs)
        la.add_pkg([spec("s_off")], multiprocessing=True)
        la.start()
        try:
            assert la.backend.supervisor.spares is None
        finally:
            la.stop()


def test_a_spare_stopped_while_it_imports_ends_without_a_traceback():
    """A SIGTERM inside warm() can leave rclpy (or yaml under it) half imported; the
    goodbye then finds no usable rclpy and must end quietly (seen under load: an
    AttributeError traceback from yaml's partially initialised module)."""
    import subprocess
    import sys

    code = ("import sys; sys.modules['rclpy'] = None  # importing it now fails\n"
            "from sugarcoat.launch.spare import _end\n_end(None)\nprint('ended')")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,  # noqa: S603
                         timeout=60, check=False)
    assert (out.returncode, out.stdout.strip(), out.stderr) == (0, "ended", "")
