"""Warm spares: component processes started before they are needed (processes mode, P4).

A respawned component process used to spend ~0.5 s (quiet machine) to 2 s (loaded) in
starting Python and importing rclpy and sugarcoat before its DDS participant existed, and
then up to one peer announcement period (3 s) until the long-lived peers were discovered
(docs/performance.md, P4: Fast DDS drops the peers' replies to a participant's very first
announcement). A *spare* is the same child executable started ahead of time with
``--standby FD`` and with the environment a spawn gets (the transport profile, its own
participant id): it imports the modules every component process needs
(:data:`WARM_MODULES`), initialises rclpy and creates a hidden placeholder node
(``_sugar_spare_<pid>``: its DDS participant exists and is discovered while it waits),
tells the launcher it is ready, and blocks on its end of a socket pair. When the
supervisor respawns a component it sends the spare one *go* message — the argv of a cold
spawn — and the spare becomes that component process: its command line
(``/proc/PID/cmdline``) is rewritten to the cold spawn's and
:func:`sugarcoat.launch.executable.main` builds the component in the existing context,
then destroys the placeholder. It already is the launcher's child (spawned by the
supervisor thread, own session, the launcher's stdout/stderr), so its ``Popen`` becomes
the component's: ``waitpid``, hang detection, the pid the Monitor and the RemoteDriver
trust in ``ComponentStatus``.

Bounded: a go message is at most :data:`MAX_GO_BYTES`; a spare that has not said it is
ready, has exited, or was started while the launcher's environment was another is not
used (a cold spawn instead). A spare ends with the launcher: ``PR_SET_PDEATHSIG`` (the
supervisor thread forks it), end-of-file on its socket, a ``getppid()`` check every
second; the supervisor ends its spares (SIGTERM: the participant says goodbye; SIGKILL
after :data:`GRACE_S`) when it shuts down.
"""

from __future__ import annotations

import contextlib
import ctypes
import importlib
import json
import logging
import os
import select
import signal
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

__all__ = ["SparePool", "Spare", "standby", "MAX_GO_BYTES", "RESERVE", "WARM_MODULES",
           "STANDBY_FLAG", "PLACEHOLDER_PREFIX"]

_log = logging.getLogger("sugarcoat.launch.spare")

STANDBY_FLAG = "--standby"
#: the name of a spare's placeholder node: ``_sugar_spare_<pid>`` (hidden: leading ``_``)
PLACEHOLDER_PREFIX = "_sugar_spare_"
#: seconds a spare has to end after SIGTERM before it is SIGKILLed
GRACE_S = 1.0
#: largest go message (JSON + newline) a spare reads; more: it exits (code 2)
MAX_GO_BYTES = 256 * 1024
#: bytes of command line a spare reserves, so that it can show the component's
#: (``--description`` inline up to the supervisor's 32,000 characters)
RESERVE = 40_000
#: modules a spare imports while it waits (common to every component process; the
#: component's own class is imported after go)
WARM_MODULES = (
    "rclpy", "rclpy.node", "rclpy.lifecycle", "rclpy.executors", "rclpy.experimental",
    "rclpy.signals", "rclpy.qos", "rclpy.action",
    "sugarcoat.launch.description", "sugarcoat.launch.log_levels",
    "sugarcoat.launch.memory", "sugarcoat.launch.class_import",
    "sugarcoat.core.component", "sugarcoat.io.topic", "sugarcoat.control.forwarder",
    "std_msgs.msg", "lifecycle_msgs.msg", "lifecycle_msgs.srv",
)
#: spares that exit before they are ready, in a row, before the pool stops trying
MAX_FAILURES = 3
#: seconds after the bring-up or a recovery before a spare is started (data flows first)
SETTLE_S = 1.0
_READY = b"R"


# --- the spare process --------------------------------------------------------------------
def warm(modules: Sequence[str] = WARM_MODULES) -> None:
    """Import ``modules`` (those that cannot be imported are skipped)."""
    for name in modules:
        with contextlib.suppress(Exception):
            importlib.import_module(name)


def _read_go(sock: socket.socket, parent: int | None) -> bytes | None:
    """The go message (without its newline); None when the launcher went away."""
    buf = b""
    while True:
        ready, _, _ = select.select([sock], [], [], 1.0)
        if not ready:
            if parent is not None and os.getppid() != parent:
                return None
            continue
        data = sock.recv(65536)
        if not data:
            return None
        buf += data
        end = buf.find(b"\n")
        if end >= 0:
            return buf[:end] if end < MAX_GO_BYTES else b""
        if len(buf) >= MAX_GO_BYTES:
            return b""


def _parse_go(raw: bytes) -> tuple[list[str], dict[str, str]] | None:
    try:
        msg = json.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, ValueError):
        return None
    argv, env = (msg.get("argv"), msg.get("env")) if isinstance(msg, dict) else (None, None)
    if not (isinstance(argv, list) and len(argv) > 4 and all(isinstance(a, str) for a in argv)):
        return None
    if not (isinstance(env, dict) and all(isinstance(k, str) and isinstance(v, str)
                                          for k, v in env.items())):
        return None
    return argv, env


def retitle(argv: Sequence[str]) -> bool:
    """Show ``argv`` as this process's command line (``/proc/self/cmdline``, ``ps``):
    written over the original argument strings, padded with NULs; False when it does not
    fit (or is not Linux)."""
    try:
        fields = Path("/proc/self/stat").read_text().rsplit(")", 1)[1].split()
        start, end = int(fields[45]), int(fields[46])  # arg_start, arg_end (stat 48, 49)
    except (OSError, IndexError, ValueError):
        return False
    data = b"".join(a.encode("utf-8", "surrogateescape") + b"\0" for a in argv)
    if not 0 < len(data) < end - start:
        return False
    ctypes.memmove(start, data, len(data))
    ctypes.memset(start + len(data), 0, end - start - len(data))
    return True


class _Stop(BaseException):
    """SIGTERM/SIGINT while a spare waits."""


def _stop(_signum: int, _frame: Any) -> None:
    _ignore_stops()  # once: a second signal must not interrupt the goodbye
    raise _Stop()


def _ignore_stops() -> None:
    for sig in (signal.SIGTERM, signal.SIGINT):
        signal.signal(sig, signal.SIG_IGN)


def _placeholder() -> Any:
    """rclpy initialised (no signal handlers) and a hidden node: the DDS participant."""
    import rclpy
    from rclpy.node import Node
    from rclpy.signals import SignalHandlerOptions

    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    return Node(f"{PLACEHOLDER_PREFIX}{os.getpid()}", enable_rosout=False,
                start_parameter_services=False)


def _end(node: Any) -> None:
    """A spare that was not used: its participant says goodbye."""
    _ignore_stops()  # ending already
    with contextlib.suppress(Exception):  # also an import the stop cut short (warm())
        import rclpy
        from rclpy.utilities import get_default_context

        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
        get_default_context().destroy()


def standby(argv: Sequence[str], run: Callable[..., int]) -> int:
    """A spare: ``FD --parent-pid PID [--reserve PAD]`` (after ``--standby``).

    Warms up (imports, rclpy, the placeholder node), reports ready on socket ``FD``,
    waits for the go message, then becomes the component process:
    ``run(argv[4:], placeholder=node)`` (``executable.main``) with the command line of the
    go message. Returns 0 when the launcher went away or ended it (SIGTERM), 2 on a bad
    go message or bad arguments.
    """
    args = list(argv)
    try:
        fd = int(args[0])
        parent = int(args[args.index("--parent-pid") + 1]) if "--parent-pid" in args else None
    except (IndexError, ValueError):
        print("sugarcoat-component: --standby FD [--parent-pid PID]", file=sys.stderr)
        return 2
    if parent is not None and os.getppid() != parent:
        return 0
    for sig in (signal.SIGTERM, signal.SIGINT):  # until go: a spare just ends
        signal.signal(sig, _stop)
    retitle([sys.executable, "-m", "sugarcoat.launch.executable", STANDBY_FLAG, *args[:3]])
    sock = socket.socket(fileno=fd)
    node = None
    try:
        warm()
        node = _placeholder()
        retitle([sys.executable, "-m", "sugarcoat.launch.executable", STANDBY_FLAG,
                 *args[:3], "--ready"])
        sock.sendall(_READY)
        raw = _read_go(sock, parent)
        go = _parse_go(raw) if raw is not None else None
        if go is not None:  # until main() installs its handlers (no _Stop past the try)
            _ignore_stops()
    except (_Stop, OSError):
        raw = go = None
    if go is None:
        _end(node)
        if raw is not None:
            print("sugarcoat-component: bad go message", file=sys.stderr)
            return 2
        return 0
    sock.close()
    full, env = go
    if env != dict(os.environ):  # the same but for what the launcher adds (none today)
        os.environ.clear()
        os.environ.update(env)
    retitle(full)
    from sugarcoat.launch.executable import trace

    trace("go")
    sys.argv[1:] = full[4:]
    return run(full[4:], placeholder=node)


# --- the launcher's side --------------------------------------------------------------------
@dataclass
class Spare:
    """One standby process."""

    proc: subprocess.Popen[bytes]
    sock: socket.socket
    started: float
    env: dict[str, str]  # its environment (transport profile, participant id)
    base: dict[str, str]  # the launcher's environment when it was started
    ready: bool = False
    ready_at: float | None = None  # when its placeholder node existed

    @property
    def pid(self) -> int:
        """The spare's process id."""
        return self.proc.pid

    def age(self, now: float | None = None) -> float | None:
        """Seconds since it was ready (its participant on the graph); None: not ready."""
        if self.ready_at is None:
            return None
        return (time.monotonic() if now is None else now) - self.ready_at


class SparePool:
    """The launcher's spares. Started only after :meth:`enable` (the end of the bring-up:
    spares never slow a cold start) and, from :meth:`keep`, only while no restart is
    pending (``busy``) or being recovered (:meth:`hold` … :meth:`release`), then
    :data:`SETTLE_S` later. Call :meth:`keep`, :meth:`fill`, :meth:`take` and :meth:`go`
    from the thread that must be their parent (the supervisor's).

    Args:
        size: spares kept ready (0: none).
        env: ``fn() -> environment`` of a spare, asked when it is started (the one a
            spawn gets then: transport profile, a participant id of its own); default a
            copy of ``os.environ``.
    """

    def __init__(self, size: int = 1,
                 env: Callable[[], Mapping[str, str]] | None = None) -> None:
        self.size = max(0, int(size))
        self._env = env
        self.spares: list[Spare] = []
        self.failures = 0
        self.used = 0
        self._on = False
        self._after = 0.0
        self._held: dict[str, int] = {}  # respawned components not confirmed back yet
        self._ending: list[Spare] = []  # ended, not reaped yet
        self._lock = threading.Lock()

    def enable(self) -> None:
        """Spares may be started (:data:`SETTLE_S` from now)."""
        with self._lock:
            self._on, self._after = self.size > 0, time.monotonic() + SETTLE_S

    def hold(self, name: str) -> None:
        """``name`` is being respawned: no new spare until :meth:`release`."""
        with self._lock:
            self._held[name] = self._held.get(name, 0) + 1

    def release(self, name: str) -> None:
        """The recovery of ``name`` is over (back or failed)."""
        with self._lock:
            left = self._held.get(name, 0) - 1
            if left > 0:
                self._held[name] = left
            else:
                self._held.pop(name, None)
            self._after = time.monotonic() + SETTLE_S

    def keep(self, busy: bool = False) -> None:
        """Note ready and dead spares; start one when one is missing and the pool is
        enabled, not held, settled and not ``busy``."""
        with self._lock:
            due = self._on and not self._held and not busy and time.monotonic() >= self._after
        if due:
            self.fill()
        else:
            self.poll()

    def prefix(self) -> list[str]:
        """The interpreter part of a component process's argv a spare can take over."""
        return [sys.executable, "-P", "-m", "sugarcoat.launch.executable"]

    def fill(self) -> Spare | None:
        """Start one spare when fewer than ``size`` are alive (and the pool has not
        failed :data:`MAX_FAILURES` times in a row); the new spare or None."""
        self.poll()
        if len(self.spares) >= self.size or self.failures >= MAX_FAILURES:
            return None
        mine, theirs = socket.socketpair(socket.AF_UNIX, socket.SOCK_STREAM)
        try:
            fd = theirs.fileno()
            argv = [*self.prefix(), STANDBY_FLAG, str(fd), "--parent-pid", str(os.getpid()),
                    "--reserve", "x" * RESERVE]
            base = dict(os.environ)
            env = dict(base if self._env is None else self._env())
            proc = subprocess.Popen(  # noqa: S603 - argv list, no shell
                argv, env=env, pass_fds=(fd,), start_new_session=True)
        except OSError as exc:
            mine.close()
            self.failures += 1
            _log.warning("cannot start a spare process: %s", exc)
            return None
        finally:
            theirs.close()
        mine.setblocking(False)
        spare = Spare(proc, mine, time.monotonic(), env, base)
        self.spares.append(spare)
        return spare

    def poll(self) -> None:
        """Note the spares that became ready; drop (and reap) those that exited."""
        for spare in list(self.spares):
            if not spare.ready:
                try:
                    data = spare.sock.recv(16)
                except BlockingIOError:
                    data = None
                except OSError:
                    data = b""
                if data:
                    spare.ready, spare.ready_at = True, time.monotonic()
                    self.failures = 0
                elif data == b"":
                    self._drop(spare, failed=True)
                    continue
            if spare.proc.poll() is not None:
                self._drop(spare, failed=not spare.ready)

    def take(self) -> Spare | None:
        """A ready spare (removed from the pool) started while the launcher's environment
        was the one it is now, or None."""
        self.poll()
        now = dict(os.environ)
        for spare in self.spares:
            if spare.ready and spare.proc.poll() is None and spare.base == now:
                self.spares.remove(spare)
                return spare
        return None

    def go(self, spare: Spare, argv: Sequence[str]) -> bool:
        """Make ``spare`` the process ``argv`` (in its own environment); False (spare
        killed) when it cannot be: the caller spawns cold."""
        data = json.dumps({"argv": list(argv), "env": spare.env}).encode("utf-8") + b"\n"
        cmdline = sum(len(a.encode("utf-8", "surrogateescape")) + 1 for a in argv)
        ok = list(argv[:4]) == self.prefix() and len(data) <= MAX_GO_BYTES \
            and cmdline < RESERVE
        if ok:
            try:
                spare.sock.setblocking(True)
                spare.sock.settimeout(1.0)
                spare.sock.sendall(data)
            except OSError:
                ok = False
        spare.sock.close()
        if not ok:
            self._kill(spare)
            return False
        self.used += 1
        return True

    def pids(self, ready_only: bool = False, min_age: float = 0.0) -> list[int]:
        """The pids of the spares (``ready_only``: of those ready to be used, for at
        least ``min_age`` s)."""
        now = time.monotonic()
        return [s.pid for s in list(self.spares) if s.proc.returncode is None and (
            not ready_only or (s.ready and (s.age(now) or 0.0) >= min_age))]

    def end(self) -> None:
        """Ask every spare to end (SIGTERM: its participant says goodbye); no new one is
        started. :meth:`reap` waits for them."""
        with self._lock:
            self.size, self._on = 0, False
            spares, self.spares = list(self.spares), []
            self._ending.extend(spares)
        for spare in spares:
            with contextlib.suppress(OSError):
                spare.sock.close()
            if spare.proc.poll() is None:
                with contextlib.suppress(ProcessLookupError):
                    os.kill(spare.proc.pid, signal.SIGTERM)

    def reap(self, grace: float = GRACE_S) -> None:
        """:meth:`end`, then wait ``grace`` s for the spares and SIGKILL what is left."""
        self.end()
        with self._lock:
            spares, self._ending = list(self._ending), []
        deadline = time.monotonic() + grace
        for spare in spares:
            with contextlib.suppress(subprocess.TimeoutExpired):
                spare.proc.wait(timeout=max(0.0, deadline - time.monotonic()))
            self._kill(spare)

    def _drop(self, spare: Spare, failed: bool) -> None:
        if spare in self.spares:
            self.spares.remove(spare)
        self._kill(spare)
        if failed:
            self.failures += 1
            if self.failures >= MAX_FAILURES:
                _log.warning("spare processes keep failing (exit %s): none started any more",
                             spare.proc.returncode)

    @staticmethod
    def _kill(spare: Spare) -> None:
        with contextlib.suppress(OSError):
            spare.sock.close()
        if spare.proc.poll() is None:
            with contextlib.suppress(ProcessLookupError):
                os.kill(spare.proc.pid, signal.SIGKILL)
        with contextlib.suppress(subprocess.TimeoutExpired):
            spare.proc.wait(timeout=2.0)
