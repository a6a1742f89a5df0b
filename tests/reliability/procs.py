"""Process helpers for the reliability tests: /proc inspection, waits with deadlines,
and a cleanup that leaves nothing behind (component processes run in their own session,
so killing a process group is not enough: the tree is walked through /proc)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

__all__ = [
    "SUGAR", "SYSTEMS", "wait_until", "pid_alive", "proc_state", "children_of",
    "descendants", "rss_kb", "kill_tree", "kill_pids",
]

SUGAR = str(Path(sys.executable).with_name("sugar"))
SYSTEMS = Path(__file__).resolve().parent / "systems"


def wait_until(pred: Callable[[], Any], timeout: float, period: float = 0.02) -> Any:
    """Poll ``pred`` until truthy or ``timeout`` s; returns the last value."""
    deadline = time.monotonic() + timeout
    while True:
        value = pred()
        if value or time.monotonic() >= deadline:
            return value
        time.sleep(period)


def _stat_fields(pid: int) -> list[str] | None:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except (OSError, IndexError):
        return None


def proc_state(pid: int) -> str:
    """The /proc state letter (R, S, T, Z...) or '' when gone."""
    fields = _stat_fields(pid)
    return fields[0] if fields else ""


def pid_alive(pid: int) -> bool:
    """True while ``pid`` exists and is not a zombie."""
    return proc_state(pid) not in ("", "Z", "X")


def children_of(pid: int) -> list[int]:
    """Live (non-zombie) processes whose parent is ``pid``."""
    out = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            fields = _stat_fields(int(entry))
            if fields and int(fields[1]) == pid and fields[0] not in ("Z", "X"):
                out.append(int(entry))
    return out


def descendants(pid: int) -> list[int]:
    """Every live descendant of ``pid`` (children first)."""
    out: list[int] = []
    todo = [pid]
    while todo:
        kids = children_of(todo.pop())
        out.extend(kids)
        todo.extend(kids)
    return out


def rss_kb(pid: int) -> int:
    """VmRSS of ``pid`` in KB (0 when gone)."""
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    except OSError:
        pass
    return 0


def kill_pids(pids: list[int] | set[int]) -> None:
    """SIGCONT + SIGKILL each pid still alive (stopped ones too)."""
    for pid in pids:
        if pid_alive(pid):
            for sig in (signal.SIGKILL, signal.SIGCONT):
                try:
                    os.kill(pid, sig)
                except OSError:
                    pass


def kill_tree(proc: subprocess.Popen[Any], extra: set[int] | None = None) -> None:
    """Kill ``proc``, all its descendants and ``extra`` pids; reap ``proc``."""
    pids = set(descendants(proc.pid)) | set(extra or ())
    if proc.poll() is None:
        pids.add(proc.pid)
    kill_pids(pids)
    try:
        proc.wait(timeout=10)
    except subprocess.TimeoutExpired:
        pass
    wait_until(lambda: not any(pid_alive(p) for p in pids), 5.0)
