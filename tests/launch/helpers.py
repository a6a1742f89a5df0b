"""Wait helpers and /proc inspection for the launcher tests (no sleep-and-hope)."""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from sugarcoat.testing import children_of, pid_alive, proc_state, wait_until

__all__ = [
    "wait_until", "pid_alive", "proc_state", "children_of", "read_records", "REPO",
    "TEST_NODE", "spec", "children_import_tests",
]

REPO = Path(__file__).resolve().parents[2]
TEST_NODE = "tests.launch.components:TestNode"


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


@contextlib.contextmanager
def children_import_tests() -> Iterator[None]:
    """Component processes started meanwhile can import ``tests.*`` (PYTHONPATH gets the
    repository first; restored after)."""
    old = os.environ.get("PYTHONPATH")
    os.environ["PYTHONPATH"] = str(REPO) + (os.pathsep + old if old else "")
    try:
        yield
    finally:
        if old is None:
            os.environ.pop("PYTHONPATH", None)
        else:
            os.environ["PYTHONPATH"] = old
