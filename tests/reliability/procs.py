"""Process helpers for the reliability tests: /proc inspection, waits with deadlines,
and a cleanup that leaves nothing behind (component processes run in their own session,
so killing a process group is not enough: the tree is walked through /proc)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path
from typing import Any

from sugarcoat.testing import children_of, descendants, pid_alive, proc_state, wait_until

__all__ = [
    "SUGAR", "SYSTEMS", "wait_until", "pid_alive", "proc_state", "children_of",
    "descendants", "rss_kb", "kill_tree", "kill_pids",
]

SUGAR = str(Path(sys.executable).with_name("sugar"))
SYSTEMS = Path(__file__).resolve().parent / "systems"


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
