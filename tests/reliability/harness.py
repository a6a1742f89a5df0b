"""A system under test: ``tests.reliability.run_system`` as a subprocess, read from outside.

``SystemRun(file, mode)`` starts it (own session, PYTHONPATH = the repo so system files can
name ``tests.reliability.faulty:...``), collects its stdout (``[status] name: state, health,
restarts N, pid P`` lines), waits for the ready file (every component ACTIVE), remembers every
process it ever saw in its tree, and on ``close()`` stops it with SIGINT (deadline), then
SIGKILLs whatever is left of the tree and checks /proc: nothing may survive.
"""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

from tests.reliability.procs import SYSTEMS, descendants, kill_tree, pid_alive, wait_until

__all__ = ["SystemRun", "REPO", "read_trace"]

REPO = Path(__file__).resolve().parents[2]
_STATUS = re.compile(r"^\[status\] (\w+): (\w+), (\w+), restarts (\d+), pid (\S+)")


def read_trace(path: Path) -> list[dict[str, Any]]:
    """The complete JSON lines of a trace file."""
    if not path.exists():
        return []
    out = []
    for line in path.read_text(encoding="utf-8").splitlines(keepends=True):
        if line.endswith("\n") and line.strip():
            out.append(json.loads(line))
    return out


class SystemRun:
    """See the module doc."""

    def __init__(self, file: str | Path, mode: str, ready_timeout: float = 60.0) -> None:
        self.file = Path(file) if Path(file).is_absolute() else SYSTEMS / file
        self.mode = mode
        self.dir = Path(tempfile.mkdtemp(prefix=f"sugarcoat-rel-{mode}-"))
        self.trace = self.dir / "trace.jsonl"
        self.ready = self.dir / "ready.json"
        env = dict(os.environ)
        env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(REPO), env.get("PYTHONPATH")]))
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "tests.reliability.run_system", str(self.file), "--mode",
             mode, "--trace", str(self.trace), "--ready", str(self.ready)],
            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env, cwd=REPO,
            start_new_session=True)
        self.lines: list[str] = []
        self.seen_pids: set[int] = set()
        self._lock = threading.Lock()
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()
        self._stop_watch = threading.Event()
        self._watcher = threading.Thread(target=self._watch_tree, daemon=True)
        self._watcher.start()
        try:
            ok = wait_until(lambda: self.ready.exists() or self.proc.poll() is not None,
                            ready_timeout, 0.05)
            if not ok or not self.ready.exists():
                raise AssertionError(f"{self.file.name} ({mode}) never became ready:\n"
                                     + self.output()[-4000:])
            self.ready_info = json.loads(self.ready.read_text())
        except BaseException:
            self.close(check=False)
            raise

    # ---------------------------------------------------------------- reading
    def _read(self) -> None:
        assert self.proc.stdout is not None
        for line in self.proc.stdout:
            with self._lock:
                self.lines.append(line)

    def _watch_tree(self) -> None:
        while not self._stop_watch.wait(0.1):
            found = descendants(self.proc.pid)
            with self._lock:
                self.seen_pids.update(found)

    def output(self) -> str:
        with self._lock:
            return "".join(self.lines)

    def pid_of(self, name: str) -> int | None:
        """The latest pid the launcher reported for component ``name``."""
        pid = None
        with self._lock:
            lines = list(self.lines)
        for line in lines:
            m = _STATUS.match(line)
            if m and m.group(1) == name and m.group(5).isdigit():
                pid = int(m.group(5))
        return pid

    def state_of(self, name: str) -> tuple[str, str, int] | None:
        """The latest (lifecycle state, health, restarts) reported for ``name``."""
        last = None
        with self._lock:
            lines = list(self.lines)
        for line in lines:
            m = _STATUS.match(line)
            if m and m.group(1) == name:
                last = (m.group(2), m.group(3), int(m.group(4)))
        return last

    def trace_records(self, event: str | None = None) -> list[dict[str, Any]]:
        recs = read_trace(self.trace)
        return recs if event is None else [r for r in recs if r["event"] == event]

    def wait_trace(self, event: str, timeout: float, count: int = 1) -> list[dict[str, Any]]:
        """Wait for ``count`` records of ``event`` in the trace file."""
        recs = wait_until(lambda: (r := self.trace_records(event)) and len(r) >= count and r,
                          timeout, 0.05)
        if not recs or len(recs) < count:
            raise AssertionError(f"event {event!r} not traced {count}x in {timeout:g}s; "
                                 f"traced: {sorted({r['event'] for r in self.trace_records()})}")
        return recs

    # ---------------------------------------------------------------- ending
    def alive_tree(self) -> list[int]:
        with self._lock:
            pids = set(self.seen_pids)
        return sorted(p for p in pids | {self.proc.pid} if pid_alive(p))

    def close(self, check: bool = True, grace: float = 20.0) -> list[int]:
        """SIGINT, wait ``grace`` s, SIGKILL the rest; returns the pids that outlived SIGINT
        (and, with ``check``, fails when anything outlived the SIGKILL too)."""
        with self._lock:
            self.seen_pids.update(descendants(self.proc.pid))
        if self.proc.poll() is None:
            try:
                os.kill(self.proc.pid, signal.SIGINT)
            except OSError:
                pass
            try:
                self.proc.wait(timeout=grace)
            except subprocess.TimeoutExpired:
                pass
        self._stop_watch.set()
        self._watcher.join(timeout=5)
        with self._lock:
            tree = set(self.seen_pids)
        wait_until(lambda: not any(pid_alive(p) for p in tree), 5.0)
        survivors = [p for p in tree if pid_alive(p)]
        kill_tree(self.proc, set(survivors))
        self._reader.join(timeout=5)
        left = [p for p in tree | {self.proc.pid} if pid_alive(p)]
        if check:
            assert left == [], f"processes left behind: {left}"
        return survivors

    @staticmethod
    def shm_clean() -> None:
        """``fastdds shm clean`` (after SIGKILLs), no shell."""
        exe = Path(sys.executable).with_name("fastdds")
        if exe.exists():
            subprocess.run([str(exe), "shm", "clean"], capture_output=True, timeout=30,
                           check=False)


def elapsed_since(t0: float) -> float:
    return time.monotonic() - t0
