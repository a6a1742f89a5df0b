"""A system under test: ``sugar run FILE --no-live --trace T`` as a subprocess, read from
outside.

``SystemRun(file, mode, components)`` starts it (own session, PYTHONPATH = the repo so
system files can name ``tests.reliability.faulty:...``), collects its stdout (``[status]
name: state, health, restarts N, phase`` lines), waits until every component is reported
``active``, remembers every process it ever saw in its tree, finds a component's process
through /proc (the ``--description`` of ``sugarcoat.launch.executable``), and on
``close()`` stops it with SIGINT (deadline), then SIGKILLs whatever is left of the tree and
checks /proc: nothing may survive.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from tests.reliability.procs import (
    SUGAR,
    SYSTEMS,
    descendants,
    kill_tree,
    pid_alive,
    wait_until,
)

__all__ = ["SystemRun", "REPO", "read_trace"]

REPO = Path(__file__).resolve().parents[2]
_STATUS = re.compile(r"^\[status\] (\w+): (\w+), (\w+), restarts (\d+)")


def _component_name(pid: int) -> str | None:
    """The component a ``sugarcoat.launch.executable`` process runs, from its argv."""
    try:
        with open(f"/proc/{pid}/cmdline", "rb") as fh:
            argv = [a.decode() for a in fh.read().split(b"\0") if a]
    except (OSError, UnicodeDecodeError):
        return None
    if "sugarcoat.launch.executable" not in argv or "--description" not in argv:
        return None
    text = argv[argv.index("--description") + 1]
    try:
        if text.startswith("@"):
            text = Path(text[1:]).read_text(encoding="utf-8")
        return json.loads(text).get("name")
    except (OSError, ValueError, AttributeError):
        return None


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

    def __init__(self, file: str | Path, mode: str, components: list[str],
                 ready_timeout: float = 60.0, cwd: str | Path | None = None) -> None:
        self.file = Path(file) if Path(file).is_absolute() else SYSTEMS / file
        self.mode = mode
        self.components = list(components)
        self.dir = Path(tempfile.mkdtemp(prefix=f"sugarcoat-rel-{mode}-"))
        self.trace = self.dir / "trace.jsonl"
        env = dict(os.environ)
        env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(REPO), env.get("PYTHONPATH")]))
        self.proc = subprocess.Popen(
            [SUGAR, "run", str(self.file), "--no-live", "--mode", mode, "--trace",
             str(self.trace)],
            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env, cwd=cwd or REPO,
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
            ok = wait_until(lambda: self.all_active() or self.proc.poll() is not None,
                            ready_timeout, 0.05)
            if not ok or self.proc.poll() is not None:
                raise AssertionError(f"{self.file.name} ({mode}) never became ready:\n"
                                     + self.output()[-4000:])
        except BaseException:
            self.close(check=False)
            raise

    def all_active(self) -> bool:
        return all((st := self.state_of(c)) is not None and st[0] == "active"
                   for c in self.components)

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

    def final_output(self, timeout: float = 5.0) -> str:
        """The whole output once the process has ended (waits for the reader)."""
        self._reader.join(timeout=timeout)
        return self.output()

    def output(self) -> str:
        with self._lock:
            return "".join(self.lines)

    def pid_of(self, name: str) -> int | None:
        """The live process running component ``name`` (the launcher's in threads mode)."""
        if self.mode == "threads":
            return self.proc.pid if pid_alive(self.proc.pid) else None
        for pid in descendants(self.proc.pid):
            if pid_alive(pid) and _component_name(pid) == name:
                return pid
        return None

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


@contextlib.contextmanager
def observed_run(observer: Any, start: Callable[[], SystemRun]
                 ) -> Iterator[tuple[SystemRun, Any]]:
    """``(run, observer)`` for a ``with``: the Observer (made first, so that it hears the
    start) and the run ``start()`` makes; both closed at the end, the run first."""
    run = None
    try:
        run = start()
        yield run, observer
    finally:
        try:
            if run is not None:
                run.close()
        finally:
            observer.close()
