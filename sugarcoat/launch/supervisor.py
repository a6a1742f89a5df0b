"""Component processes: spawn, watch (exit and heartbeat), restart by policy, end.

One long-lived supervisor thread owns every ``Popen``: the kernel's ``PR_SET_PDEATHSIG``
fires when the *thread* that forked the child ends, so spawns (first starts and restarts)
all happen in that thread, which lives until every child has been reaped. The thread
wakes every ``poll_period`` (50 ms) to poll exits, check heartbeats, and run due restarts;
it never blocks on ROS. Lifecycle work after a respawn is handed to the launcher through
``on_respawned``.

A child is *hung* when it has sent at least one status heartbeat since it was spawned
(components without a status topic are never taken for hung) and then nothing for
``hang_timeout`` seconds (counted from its last heartbeat, or from the arming of hang
detection when none came since), and it is either stopped (SIGSTOP) or fails
the ``confirm_hang`` probe (a deadlock); it is SIGKILLed and handled as a failure.
Children run in their own session, so a terminal's Ctrl-C reaches only the launcher, which
then shuts them down in order.

With ``spares`` > 0 the thread also keeps the warm spares of :mod:`sugarcoat.launch.spare`
(``Supervisor.spares``): a restart takes a ready one instead of a cold spawn; they are
killed when the shutdown begins.
"""

from __future__ import annotations

import logging
import os
import queue
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable
from concurrent.futures import Future
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from sugarcoat.errors import LaunchError
from sugarcoat.launch.description import ComponentSpec
from sugarcoat.launch.policy import RestartPolicy, RestartTracker
from sugarcoat.launch.spare import SparePool

__all__ = ["Supervisor", "ChildProcess", "clean_shm"]

_log = logging.getLogger("sugarcoat.launch.supervisor")
_INLINE_LIMIT = 32_000  # bytes of JSON passed on the command line; more goes to a file
SPARE = "_spare"  # the name ``env`` is asked with for a warm spare


@dataclass
class ChildProcess:
    """One supervised component process and its bookkeeping."""

    name: str
    spec: ComponentSpec
    tracker: RestartTracker
    proc: subprocess.Popen[bytes] | None = None
    phase: str = "new"  # new|starting|running|restarting|stopping|exited|gave_up
    restart_at: float | None = None
    last_exit: int | None = None
    last_hung: bool = False
    killed: bool = False  # we SIGKILLed it (shm files may be left)
    expect_heartbeat: bool = False
    hb_baseline: int = 0  # heartbeats counted when hang detection was (re)armed
    hb_spawn: int = 0  # heartbeats counted when this incarnation was spawned
    armed_at: float | None = None  # when hang detection was (re)armed
    desc_file: str | None = None
    probe: Future[bool] | None = None  # a pending hang confirmation
    probe_count: int = 0  # heartbeats seen when the probe was sent
    spawned_at: float | None = None
    autostart: str | None = None  # "active"|"inactive": the child brings itself there
    env: dict[str, str] | None = None  # the environment of the current process
    history: list[dict[str, Any]] = field(default_factory=list)

    @property
    def pid(self) -> int | None:
        """The current process id, or None when not running."""
        if self.proc is None or self.proc.returncode is not None:
            return None
        return self.proc.pid

    @property
    def restarts(self) -> int:
        """Restarts so far."""
        return self.tracker.total


class Supervisor:
    """Spawns and watches component processes.

    Args:
        policy: the restart policy.
        hang_timeout: seconds without heartbeat before a child counts as hung.
        heartbeat: ``fn(name) -> (count, last_monotonic_or_None)`` of status messages.
        on_respawned: called (in the supervisor thread; must not block) after a restart
            spawned a new process: bring it to ACTIVE again.
        on_exit: called with ``(name, exit_code, hung)`` whenever a child ended unasked.
        on_giveup: called with ``name`` when the restart budget is spent.
        poll_period: seconds between polls.
        confirm_hang: ``fn(name) -> Future[bool]`` asked when a running (not stopped)
            process missed its heartbeats: True confirms the hang (e.g. it does not answer
            ``get_state`` either). Guards against heartbeats that arrive late because the
            launcher itself is starved of CPU. A stopped process (SIGSTOP, ``T`` in /proc)
            is killed without asking.
        env: the environment of the children (default: this process's), or
            ``fn(name) -> env`` asked at each spawn.
        autostart: ``fn(name) -> "active" | "inactive" | None`` asked before a *restart*
            spawns a process: the state the child brings itself to (``--autostart``), so
            that recovery does not wait for the launcher's lifecycle service calls to reach
            the new process (slow after a SIGKILL: docs/performance.md, P4). First starts
            are always driven by the launcher (dependency order).
        spares: warm spare processes kept for restarts (0: none).
    """

    def __init__(
        self,
        policy: RestartPolicy,
        hang_timeout: float = 1.0,
        heartbeat: Callable[[str], tuple[int, float | None]] | None = None,
        on_respawned: Callable[[str], None] | None = None,
        on_exit: Callable[[str, int | None, bool], None] | None = None,
        on_giveup: Callable[[str], None] | None = None,
        poll_period: float = 0.05,
        confirm_hang: Callable[[str], Future[bool]] | None = None,
        env: dict[str, str] | Callable[[str], dict[str, str]] | None = None,
        autostart: Callable[[str], str | None] | None = None,
        spares: int = 0,
    ) -> None:
        self.policy = policy
        self.hang_timeout = hang_timeout
        self._heartbeat = heartbeat
        self._on_respawned = on_respawned
        self._on_exit = on_exit
        self._on_giveup = on_giveup
        self._confirm_hang = confirm_hang
        self._poll = poll_period
        self._env = env
        self._autostart = autostart
        self.children: dict[str, ChildProcess] = {}
        self.spares = SparePool(spares, env=lambda: self._child_env(SPARE)) \
            if spares > 0 else None
        self._commands: queue.Queue[tuple[Callable[[], Any], Future[Any]]] = queue.Queue()
        self._wake = threading.Event()
        self._stop = threading.Event()
        self._lock = threading.RLock()
        self._thread = threading.Thread(target=self._run, name="sugar-supervisor", daemon=True)
        self._thread.start()

    # --- public API (any thread) -------------------------------------------------------
    def add(self, spec: ComponentSpec) -> None:
        """Register a component (not started yet)."""
        with self._lock:
            if spec.name in self.children:
                raise LaunchError(f"component {spec.name!r} is already supervised")
            self.children[spec.name] = ChildProcess(spec.name, spec, RestartTracker(self.policy))

    def start_all(self, timeout: float = 10.0) -> dict[str, int]:
        """Spawn every registered child at once; ``{name: pid}``."""
        fut = self._submit(self._spawn_all)
        return fut.result(timeout=timeout)

    def expect_heartbeat(self, name: str, expect: bool) -> None:
        """Arm (after the next heartbeat) or disarm hang detection of ``name``."""
        with self._lock:
            child = self.children[name]
            child.expect_heartbeat = expect
            child.hb_baseline = self._hb(name)[0]
            child.armed_at = time.monotonic()
            if expect and child.phase == "starting":
                child.phase = "running"

    def note(self, name: str, event: str) -> None:
        """Add ``event`` (now) to the history of ``name``."""
        with self._lock:
            self.children[name].history.append({"event": event, "t": time.monotonic()})

    def mark_running(self, name: str) -> None:
        """The component reached ACTIVE: supervise it (restarts, heartbeat)."""
        self.expect_heartbeat(name, True)

    def fail(self, name: str, reason: str = "") -> None:
        """Declare ``name`` failed (e.g. not ACTIVE after a restart): SIGKILL it."""
        with self._lock:
            child = self.children[name]
            if child.proc is not None and child.proc.poll() is None:
                _log.warning("component %s failed (%s): killing pid %d", name, reason,
                             child.proc.pid)
                child.killed = True
                if child.phase == "starting":
                    child.phase = "running"  # so that the exit is handled by the policy
                self._kill(child.proc, signal.SIGKILL)
        self._wake.set()

    def respawn(self, name: str) -> bool:
        """Start a component that gave up or exited again, with a fresh restart budget.

        Returns False when its process is still running (nothing to do).
        """
        with self._lock:
            child = self.children[name]
            if child.phase not in ("gave_up", "exited"):
                return False
            child.tracker = RestartTracker(self.policy)
            child.phase = "restarting"
            child.restart_at = time.monotonic()
            child.history.append({"event": "scheduled", "delay": 0.0, "t": child.restart_at,
                                  "requested": True})
        self._wake.set()
        return True

    def begin_shutdown(self) -> None:
        """No more restarts: every exit from now on is expected; the spares are ended."""
        with self._lock:
            if self.spares is not None:
                self.spares.end()  # reaped in close()
            for child in self.children.values():
                child.restart_at = None
                if child.phase not in ("exited", "gave_up"):
                    child.phase = "stopping"
                child.expect_heartbeat = False

    def wait_exit(self, name: str, timeout: float) -> bool:
        """Wait until ``name``'s process has ended; True if it did."""
        child = self.children[name]
        proc = child.proc
        if proc is None:
            return True
        try:
            proc.wait(timeout=max(0.0, timeout))
            return True
        except subprocess.TimeoutExpired:
            return False

    def terminate_all(self, grace: float = 1.0) -> list[str]:
        """SIGTERM every live child, then SIGKILL those alive after ``grace``; reap all.

        Returns the names that had to be SIGKILLed.
        """
        self.begin_shutdown()
        live = self._live()
        for child in live:
            self._kill(child.proc, signal.SIGTERM)
            self._kill(child.proc, signal.SIGCONT)  # a stopped process can't act on TERM
        deadline = time.monotonic() + grace
        for child in live:
            self.wait_exit(child.name, deadline - time.monotonic())
        return self.kill_all()

    def kill_all(self) -> list[str]:
        """SIGKILL every live child at once and reap them; the names killed."""
        self.begin_shutdown()
        killed = []
        for child in self._live():
            child.killed = True
            self._kill(child.proc, signal.SIGKILL)
            killed.append(child.name)
        for child in self.children.values():
            if child.proc is not None:
                try:
                    child.proc.wait(timeout=2.0)
                except subprocess.TimeoutExpired:
                    _log.error("pid %d did not die after SIGKILL", child.proc.pid)
        return killed

    def close(self) -> None:
        """Stop the supervisor thread (after the children are gone) and clean up."""
        if self.spares is not None:
            self.spares.reap()
        self._stop.set()
        self._wake.set()
        if self._thread.is_alive() and threading.current_thread() is not self._thread:
            self._thread.join(timeout=2.0)
        for child in self.children.values():
            if child.desc_file:
                Path(child.desc_file).unlink(missing_ok=True)
        if any(c.killed for c in self.children.values()):
            clean_shm()

    def pids(self) -> dict[str, int | None]:
        """Current pid of every child (None when not running)."""
        return {n: c.pid for n, c in self.children.items()}

    # --- supervisor thread -------------------------------------------------------------
    def _submit(self, fn: Callable[[], Any]) -> Future[Any]:
        fut: Future[Any] = Future()
        self._commands.put((fn, fut))
        self._wake.set()
        return fut

    def _run(self) -> None:
        while True:
            while True:
                try:
                    fn, fut = self._commands.get_nowait()
                except queue.Empty:
                    break
                try:
                    fut.set_result(fn())
                except BaseException as exc:  # noqa: B036 - handed to the waiter
                    fut.set_exception(exc)
            if self._stop.is_set() and not self._live():
                return
            try:
                self._tick()
            except Exception:  # the supervisor must outlive any bug in one tick
                _log.exception("supervisor tick failed")
            self._wake.wait(self._poll)
            self._wake.clear()

    def _live(self) -> list[ChildProcess]:
        return [c for c in self.children.values() if c.proc is not None and c.proc.poll() is None]

    def _hb(self, name: str) -> tuple[int, float | None]:
        if self._heartbeat is None:
            return (0, None)
        return self._heartbeat(name)

    def _argv(self, child: ChildProcess) -> list[str]:
        text = child.spec.to_json()
        if len(text) > _INLINE_LIMIT:
            if child.desc_file is None:
                fd, path = tempfile.mkstemp(prefix=f"sugar-{child.name}-", suffix=".json")
                os.close(fd)
                child.desc_file = path
            Path(child.desc_file).write_text(text, encoding="utf-8")
            text = "@" + child.desc_file
        # -P: the current directory is not put on the child's sys.path (a json.py there
        # would run inside every component); PYTHONPATH and site-packages still apply.
        argv = [
            sys.executable, "-P", "-m", "sugarcoat.launch.executable",
            "--description", text, "--parent-pid", str(os.getpid()),
        ]
        if child.autostart:
            argv += ["--autostart", child.autostart]
        return argv

    def _child_env(self, name: str) -> dict[str, str]:
        if callable(self._env):
            return dict(self._env(name))
        return dict(os.environ if self._env is None else self._env)

    def _spawn(self, child: ChildProcess, restart: bool = False) -> int:
        argv, age = self._argv(child), None
        if restart and self.spares is not None:
            self.spares.hold(child.name)  # no new spare until the recovery is over
        spare = self.spares.take() if restart and self.spares is not None else None
        if spare is not None and self.spares is not None and self.spares.go(spare, argv):
            child.proc, env, age = spare.proc, spare.env, spare.age()  # already our child
        else:
            spare, env = None, self._child_env(child.name)
            child.proc = subprocess.Popen(  # noqa: S603 - argv list, no shell
                argv, env=env, start_new_session=True,
            )
        child.spawned_at, child.env = time.monotonic(), env
        child.killed = False
        child.restart_at = None
        child.expect_heartbeat = False
        child.hb_baseline = child.hb_spawn = self._hb(child.name)[0]
        child.history.append({"event": "spawn", "pid": child.proc.pid, "t": child.spawned_at,
                              "spare": spare is not None, "spare_age": age})
        return child.proc.pid

    def _spawn_all(self) -> dict[str, int]:
        out = {}
        with self._lock:
            for child in self.children.values():
                if child.phase == "new":
                    child.phase = "starting"
                    out[child.name] = self._spawn(child)
        return out

    def _tick(self) -> None:
        now = time.monotonic()
        respawned: list[str] = []
        exits: list[tuple[str, int | None, bool]] = []
        gave_up: list[str] = []
        with self._lock:
            for child in self.children.values():
                proc = child.proc
                if proc is None:
                    continue
                code = proc.poll()
                if code is None:
                    if child.phase == "running" and child.expect_heartbeat:
                        self._check_hang(child, proc, now)
                    continue
                if child.phase in ("running", "starting") and child.restart_at is None:
                    hung = child.last_hung
                    child.last_hung = False
                    child.last_exit = code
                    child.history.append({"event": "exit", "code": code, "hung": hung, "t": now})
                    exits.append((child.name, code, hung))
                    if child.phase == "starting":
                        child.phase = "exited"
                        continue
                    delay = child.tracker.next_restart(code, hung, now)
                    if delay is None:
                        child.phase = "gave_up" if child.tracker.gave_up else "exited"
                        if child.tracker.gave_up:
                            gave_up.append(child.name)
                    else:
                        child.phase = "restarting"
                        child.restart_at = now + delay
                        child.history.append({"event": "scheduled", "delay": delay, "t": now})
                if child.phase == "restarting" and child.restart_at is not None:
                    # due now (no backoff: in the very tick that saw the exit)
                    if now >= child.restart_at:
                        child.autostart = self._autostart(child.name) if self._autostart \
                            else None
                        self._spawn(child, restart=True)
                        child.phase = "running"
                        respawned.append(child.name)
            if self.spares is not None:
                self.spares.keep(busy=any(c.phase == "restarting"
                                          for c in self.children.values()))
        for name, code, hung in exits:
            if self._on_exit:
                self._on_exit(name, code, hung)
        for name in gave_up:
            if self._on_giveup:
                self._on_giveup(name)
        for name in respawned:
            if self._on_respawned:
                self._on_respawned(name)


    def _check_hang(self, child: ChildProcess, proc: subprocess.Popen[bytes], now: float) -> None:
        """Kill ``child`` when it is hung (called in the supervisor thread, under the lock)."""
        count, last = self._hb(child.name)
        if child.probe is not None:
            if not child.probe.done():
                return
            probe, child.probe = child.probe, None
            confirmed = probe.exception() is None and bool(probe.result())
            if not confirmed or count > child.probe_count:
                child.hb_baseline = count  # alive after all: re-armed from now on
                child.armed_at = now
                return
        elif count > child.hb_spawn and now - self._silent_since(child, count, last) \
                > self.hang_timeout:
            if _proc_state(proc.pid) not in ("T", "t") and self._confirm_hang is not None:
                child.probe_count = count
                child.probe = self._confirm_hang(child.name)
                return
        else:
            return
        silent = now - self._silent_since(child, count, last)
        _log.warning("component %s is hung (no heartbeat for %.2f s): SIGKILL pid %d",
                     child.name, silent, proc.pid)
        child.last_hung = True
        child.killed = True
        self._kill(proc, signal.SIGKILL)

    @staticmethod
    def _silent_since(child: ChildProcess, count: int, last: float | None) -> float:
        """Since when ``child`` has been silent: its last heartbeat, or — when none came
        since hang detection was armed (it may have hung right then) — the arming time."""
        if count > child.hb_baseline and last is not None:
            return last
        return child.armed_at if child.armed_at is not None else time.monotonic()

    @staticmethod
    def _kill(proc: subprocess.Popen[bytes] | None, sig: int) -> None:
        if proc is None or proc.returncode is not None:
            return
        try:
            os.kill(proc.pid, sig)
        except ProcessLookupError:
            pass


def _proc_state(pid: int) -> str:
    """The /proc state letter of ``pid`` (``T``: stopped), '' when unknown."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):
        return ""


def clean_shm(timeout: float = 5.0) -> None:
    """Remove stale Fast DDS shared-memory files (``fastdds shm clean``), best effort."""
    exe = Path(sys.executable).with_name("fastdds")
    tool = str(exe) if exe.exists() else shutil.which("fastdds")
    if not tool:
        return
    try:
        subprocess.run(  # noqa: S603 - argv list, no shell
            [tool, "shm", "clean"], timeout=timeout, capture_output=True, check=False
        )
    except (OSError, subprocess.SubprocessError):
        pass
