"""Processes mode: one real OS process per component, driven over lifecycle services."""

from __future__ import annotations

import os
import re
import signal
import time

import pytest

from sugarcoat.errors import ActivationTimeoutError, LaunchError
from sugarcoat.launch.launcher import Launcher
from sugarcoat.launch.policy import RestartPolicy
from tests.launch.helpers import (
    children_import_tests,
    children_of,
    first,
    pid_alive,
    read_records,
    spec,
    wait_until,
)

pytestmark = [pytest.mark.ros, pytest.mark.slow]


@pytest.fixture(scope="module", autouse=True)
def _children_import_tests():
    with children_import_tests():
        yield


@pytest.fixture(scope="module")
def system(tmp_path_factory):
    rec = tmp_path_factory.mktemp("rec") / "rec.jsonl"
    la = Launcher(namespace="ns1", activation_timeout=15.0, hang_timeout=1.0,
                  restart_policy=RestartPolicy("on-failure", max_restarts=10, backoff=0.0))
    la.add_pkg([spec("p_sensor", record=str(rec), activate_delay=0.1),
                spec("p_driver", record=str(rec)),
                spec("p_logger", record=str(rec))],
               multiprocessing=True, depends_on={"p_driver": ["p_sensor"]})
    la.start()
    try:
        yield la, rec
    finally:
        pids = [p for p in la.pids().values() if p]
        la.stop()
        assert not [p for p in pids if pid_alive(p)]


def _active(la: Launcher, name: str, old_pid: int | None = None) -> bool:
    info = la.status()[name]
    return (info.lifecycle_state == "active" and info.pid is not None
            and info.pid != old_pid and info.phase == "running")


def _spawned(la: Launcher) -> list[int]:
    """Every pid the launcher's supervisor ever spawned."""
    return [h["pid"] for c in la.backend.supervisor.children.values()
            for h in c.history if h["event"] == "spawn"]


def test_three_processes_active(system):
    la, _ = system
    status = la.status()
    assert {n: s.lifecycle_state for n, s in status.items()} == dict.fromkeys(
        ["p_sensor", "p_driver", "p_logger"], "active")
    pids = {s.pid for s in status.values()}
    assert len(pids) == 3 and os.getpid() not in pids
    assert pids <= set(children_of(os.getpid()))
    assert all(pid_alive(p) for p in pids)
    assert wait_until(lambda: all(s.health == "healthy" for s in la.status().values()), 5.0)
    assert la.backend.specs["p_sensor"].fqn == "/ns1/p_sensor"
    if la.monitor is not None:  # the Monitor hears the namespaced status topics too
        assert wait_until(lambda: la.monitor.component_status["p_sensor"].count > 0, 5.0)


def test_dependency_order_across_processes(system):
    la, rec = system
    r = read_records(rec)
    assert first(r, "p_sensor", "activate", "end") <= first(r, "p_driver", "activate", "begin")
    pids = {x["name"]: x["pid"] for x in r}
    assert pids["p_sensor"] != pids["p_driver"]


def test_kill9_restarts_to_active(system):
    la, _ = system
    old = la.status()["p_logger"].pid
    t0 = time.monotonic()
    os.kill(old, signal.SIGKILL)
    assert wait_until(lambda: _active(la, "p_logger", old), 15.0), la.status()["p_logger"]
    recovered = time.monotonic() - t0
    info = la.status()["p_logger"]
    assert info.restarts >= 1 and pid_alive(info.pid) and not pid_alive(old)
    assert recovered < 10.0


def test_the_monitor_reaches_a_respawned_process_once_it_is_active(system):
    """A respawned process is activated only once the Monitor's own clients got an answer
    from it: when the launcher reports it back, the Monitor's next call is answered by the
    new process at once (not sent to the killed one, still in the DDS graph)."""
    la, _ = system
    assert la.monitor is not None
    old = la.status()["p_logger"].pid
    t0 = time.monotonic()
    os.kill(old, signal.SIGKILL)
    assert la.backend.wait_recovered("p_logger", t0, 15.0), la.status()["p_logger"]
    assert la.monitor.get_state("p_logger", timeout=5.0) == "active"
    assert _active(la, "p_logger", old)


def _proc_argv_env(pid: int) -> tuple[list[str], dict[str, str]]:
    argv = open(f"/proc/{pid}/cmdline", "rb").read().decode().split("\0")
    env = dict(kv.split("=", 1) for kv in
               open(f"/proc/{pid}/environ", "rb").read().decode().split("\0") if "=" in kv)
    return argv, env


def test_restart_autostarts_with_the_transport_profile(system):
    """First starts are driven by the launcher; a restarted process gets --autostart with
    the state it must reach; every child gets our Fast DDS profile (the parent has none)."""
    la, rec = system
    first_pid = la.status()["p_sensor"].pid
    argv, env = _proc_argv_env(first_pid)
    assert "--autostart" not in argv
    profile = env.get("FASTRTPS_DEFAULT_PROFILES_FILE", "")
    assert "FASTRTPS_DEFAULT_PROFILES_FILE" not in os.environ
    assert profile and "sugar_udp" in open(profile).read()
    if os.environ.get("ROS_AUTOMATIC_DISCOVERY_RANGE") == "LOCALHOST":
        assert env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "SYSTEM_DEFAULT"
    os.kill(first_pid, signal.SIGKILL)
    assert wait_until(lambda: _active(la, "p_sensor", first_pid), 15.0), la.status()["p_sensor"]
    new = la.status()["p_sensor"].pid
    argv, env = _proc_argv_env(new)
    child = la.backend.supervisor.children["p_sensor"]
    if [h for h in child.history if h["event"] == "spawn" and h["pid"] == new][-1]["spare"]:
        # a warm spare's /proc environ is the one it was started with; it replaced its
        # os.environ with this one before rclpy.init (tests/launch/test_spare.py)
        assert child.env is not None
        env = child.env
    assert argv[argv.index("--autostart") + 1] == "inactive"
    # another participant id than the killed process (its ports: docs/performance.md, P4)
    again = env["FASTRTPS_DEFAULT_PROFILES_FILE"]
    assert again != profile and "sugar_udp" in open(again).read()
    ids = [re.search(r"<participantID>(\d+)</participantID>", open(f).read())
           for f in (profile, again)]
    assert all(ids) and ids[0][1] != ids[1][1], (profile, again)
    mine = [x for x in read_records(rec) if x["pid"] == new and x["name"] == "p_sensor"]
    assert [x["cb"] for x in mine if x["phase"] == "end"][:2] == [
        "configure", "activate"], mine


def test_sigstop_is_detected_and_restarted(system):
    la, _ = system
    assert wait_until(lambda: la.status()["p_driver"].heartbeat_age is not None, 5.0)
    old = la.status()["p_driver"].pid
    before = la.status()["p_driver"].restarts
    os.kill(old, signal.SIGSTOP)
    t0 = time.monotonic()
    try:
        assert wait_until(lambda: not pid_alive(old), 5.0), "hung process not killed"
        detected = time.monotonic() - t0
        assert detected < 1.0 + 0.8  # hang_timeout + poll/heartbeat slack
        assert wait_until(lambda: _active(la, "p_driver", old), 15.0)
        assert la.status()["p_driver"].restarts == before + 1
    finally:
        if pid_alive(old):
            os.kill(old, signal.SIGKILL)


def test_crash_loop_gives_up_with_backoff(tmp_path):
    rec = tmp_path / "rec.jsonl"
    given_up: list[str] = []
    la = Launcher(activation_timeout=10.0, restart_policy=RestartPolicy(
        "on-failure", max_restarts=2, window=60.0, backoff=0.3, max_backoff=5.0))
    la.add_pkg([spec("p_crashy", crash_after=0.05, record=str(rec)), spec("p_stable")],
               multiprocessing=True)
    la.on_giveup(given_up.append)
    try:
        la.start()
        assert wait_until(lambda: la.status()["p_crashy"].phase == "gave_up", 20.0), \
            la.status()
        child = la.backend.supervisor.children["p_crashy"]
        spawns = [h["t"] for h in child.history if h["event"] == "spawn"]
        exits = [h["t"] for h in child.history if h["event"] == "exit"]
        delays = [h["delay"] for h in child.history if h["event"] == "scheduled"]
        assert delays == pytest.approx([0.3, 0.6])
        assert len(spawns) == 3 and len(exits) == 3
        for exit_t, spawn_t, delay in zip(exits[:-1], spawns[1:], delays, strict=True):
            assert spawn_t - exit_t >= delay - 0.01
        assert wait_until(lambda: given_up == ["p_crashy"], 5.0)
        assert la.status()["p_crashy"].pid is None
        assert la.status()["p_stable"].lifecycle_state == "active"  # the rest keeps running
        assert len([x for x in read_records(rec) if x["cb"] == "activate"
                    and x["phase"] == "end"]) == 3
        # a start request (from the Monitor) brings it back with a fresh budget
        from sugarcoat.protocol.events import InternalEvent

        la._queue.put(InternalEvent("start", "p_crashy"))
        assert wait_until(lambda: len([x for x in read_records(rec) if x["cb"] == "activate"
                                       and x["phase"] == "end"]) >= 4, 15.0)
    finally:
        result = la.stop()
    assert result.gave_up == ["p_crashy"]


def test_activation_timeout_names_the_component():
    la = Launcher(activation_timeout=5.0, shutdown_grace=2.0)
    la.add_pkg([spec("p_stuck", configure_delay=30.0), spec("p_fine")], multiprocessing=True)
    with pytest.raises(ActivationTimeoutError) as info:
        la.start()
    assert info.value.component == "p_stuck"
    assert info.value.state in ("configuring", "unknown")
    assert wait_until(lambda: all(p is None for p in la.pids().values()), 5.0)
    assert not [p for p in _spawned(la) if pid_alive(p)]


def test_exit_during_bringup_is_a_launch_error():
    la = Launcher(activation_timeout=10.0)
    la.add_pkg([spec("p_gone", exit_on_configure=4), spec("p_other")], multiprocessing=True)
    t0 = time.monotonic()
    with pytest.raises(LaunchError, match="'p_gone' exited with code 4"):
        la.start()
    assert time.monotonic() - t0 < 10.0
    spawned = _spawned(la)
    assert len(spawned) == 2
    assert wait_until(lambda: not [p for p in spawned if pid_alive(p)], 5.0)


def test_internal_restart_request_cycles_lifecycle_in_place(system):
    from sugarcoat.protocol.events import InternalEvent

    la, rec = system
    pid = la.status()["p_sensor"].pid
    n_act = len([x for x in read_records(rec) if x["name"] == "p_sensor"
                 and x["cb"] == "activate" and x["phase"] == "end"])
    la._queue.put(InternalEvent("stop", "p_sensor"))
    assert wait_until(lambda: la.status()["p_sensor"].lifecycle_state == "inactive", 5.0)
    la._queue.put(InternalEvent("restart", "p_sensor"))
    assert wait_until(lambda: len([x for x in read_records(rec) if x["name"] == "p_sensor"
                                   and x["cb"] == "activate" and x["phase"] == "end"])
                      == n_act + 1, 5.0)
    assert wait_until(lambda: la.status()["p_sensor"].lifecycle_state == "active", 5.0)
    assert la.status()["p_sensor"].pid == pid  # the process is kept
