"""Helpers for tests and benchmarks of Sugarcoat systems (no rclpy at import).

Process helpers read /proc (Linux): :func:`pid_alive`, :func:`children_of`,
:func:`descendants`, :func:`proc_state`, :func:`spares_of` (a launcher's warm spare
processes); :func:`wait_until` polls a predicate with a deadline.
:func:`isolate_ros` gives the calling process a ROS domain that no other process on this
machine using the same helper holds, and limits discovery to localhost, so that parallel
test sessions, pytest workers and benchmarks never see each other's nodes.
"""

from __future__ import annotations

import fcntl
import os
import random
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import IO, Any

__all__ = [
    "isolate_ros",
    "claim_ros_domain",
    "wait_until",
    "proc_state",
    "pid_alive",
    "children_of",
    "descendants",
    "spares_of",
]

_HELD: list[IO[str]] = []  # open lock files: the claims, held for the process' life


def claim_ros_domain(first: int = 1, last: int = 200) -> int:
    """Claim a free ROS domain id in ``first..last`` with an exclusive ``flock``.

    Children inherit the claim through ROS_DOMAIN_ID; the lock is held until this process
    exits.

    Raises:
        RuntimeError: every domain in the range is held.
    """
    span = last - first + 1
    start = random.SystemRandom().randrange(span)
    for i in range(span):
        domain = first + (start + i) % span
        fh = open(os.path.join(tempfile.gettempdir(), f"sugarcoat-domain-{domain}.lock"), "w")
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            fh.close()
            continue
        _HELD.append(fh)
        return domain
    raise RuntimeError(f"no free ROS_DOMAIN_ID in {first}..{last}")


def isolate_ros(log_dir: str | None = None) -> int:
    """Set ROS_DOMAIN_ID (a claimed one), localhost-only discovery and a log directory.

    Returns:
        The domain id.
    """
    domain = claim_ros_domain()
    os.environ["ROS_DOMAIN_ID"] = str(domain)
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    os.environ.setdefault(
        "ROS_LOG_DIR", log_dir or os.path.join(tempfile.gettempdir(), "sugarcoat-ros-logs"))
    os.environ.setdefault("HOME", tempfile.gettempdir())
    return domain


def wait_until(pred: Callable[[], Any], timeout: float, period: float = 0.01) -> Any:
    """Poll ``pred`` until it returns something truthy or ``timeout`` s pass.

    Returns:
        The last value of ``pred()`` (falsy on a timeout).
    """
    deadline = time.monotonic() + timeout
    while True:
        value = pred()
        if value or time.monotonic() >= deadline:
            return value
        time.sleep(period)


def _stat_fields(pid: int) -> list[str] | None:
    """The fields of /proc/<pid>/stat after the command name, None when gone."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    return stat.rsplit(")", 1)[1].split()


def proc_state(pid: int) -> str:
    """The /proc state letter (R, S, T, Z...) of ``pid``, ``""`` when it is gone."""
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


def spares_of(pid: int, ready: bool = True) -> list[int]:
    """The live warm spares (``sugarcoat.launch.spare``) among the descendants of ``pid``,
    known by their command line (``... --standby FD --parent-pid PID``, plus ``--ready``
    once warm; ``ready``: only those). A spare that became a component shows the
    component's command line and is no longer one."""
    out = []
    for kid in descendants(pid):
        try:
            argv = Path(f"/proc/{kid}/cmdline").read_bytes().split(b"\0")
        except OSError:
            continue
        if b"--standby" in argv and (not ready or b"--ready" in argv) and pid_alive(kid):
            out.append(kid)
    return out
