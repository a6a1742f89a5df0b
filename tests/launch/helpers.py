"""Wait helpers and /proc inspection for the launcher tests (no sleep-and-hope)."""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

__all__ = [
    "wait_until", "pid_alive", "proc_state", "children_of", "read_records", "REPO",
    "TEST_NODE", "spec",
]

REPO = Path(__file__).resolve().parents[2]
TEST_NODE = "tests.launch.components:TestNode"


def wait_until(pred: Callable[[], Any], timeout: float, period: float = 0.01) -> Any:
    """Poll ``pred`` until truthy or ``timeout``; returns the last value."""
    deadline = time.monotonic() + timeout
    while True:
        value = pred()
        if value or time.monotonic() >= deadline:
            return value
        time.sleep(period)


def pid_alive(pid: int) -> bool:
    """True while ``pid`` exists and is not a zombie."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"


def proc_state(pid: int) -> str:
    """The /proc state letter (R, S, T, Z...) or '' when gone."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return ""


def children_of(pid: int) -> list[int]:
    """Live processes whose parent is ``pid``."""
    out = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            stat = Path(f"/proc/{entry}/stat").read_text()
        except OSError:
            continue
        fields = stat.rsplit(")", 1)[1].split()
        if int(fields[1]) == pid and fields[0] != "Z":
            out.append(int(entry))
    return out


def spec(name: str, **config: Any) -> Any:
    """A ComponentSpec of a TestNode."""
    from sugarcoat.launch.description import ComponentSpec

    return ComponentSpec(name, TEST_NODE, config=dict(config))


def read_records(path: Path) -> list[dict[str, Any]]:
    """The JSON lines a TestNode with ``record=path`` wrote."""
    import json

    if not Path(path).exists():
        return []
    return [json.loads(line) for line in Path(path).read_text().splitlines() if line.strip()]


def first(records: list[dict[str, Any]], name: str, cb: str, phase: str) -> float:
    """Time of the first record matching, or +inf."""
    return min((r["t"] for r in records
                if r["name"] == name and r["cb"] == cb and r["phase"] == phase),
               default=float("inf"))
