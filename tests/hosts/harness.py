"""Shares of a split system, each one ``sugar run FILE --host NAME`` subprocess."""

from __future__ import annotations

import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from sugarcoat import testing
from tests.sugar_process import SugarProcess

__all__ = ["SUGAR", "SPLIT", "Share", "wait_until", "trace_records"]

SUGAR = str(Path(sys.executable).with_name("sugar"))
SPLIT = Path(__file__).parent / "systems" / "split.yaml"


def wait_until(fn: Any, timeout: float, period: float = 0.1) -> Any:
    """:func:`sugarcoat.testing.wait_until` polling every ``period`` s (these predicates
    start ``sugar`` verbs or read files: no tighter loop)."""
    return testing.wait_until(fn, timeout, period)


def trace_records(path: Path) -> list[dict[str, Any]]:
    """The firings a ``--trace`` file holds so far."""
    if not path.exists():
        return []
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


class Share(SugarProcess):
    """``[PREFIX...] sugar run FILE --host HOST --no-live --trace T`` in a subprocess.

    Args:
        host: the host's name.
        tmp: a directory for its log and trace.
        prefix: argv before ``sugar`` (e.g. ``ip netns exec NS``).
        file: the system file.
        mode: threads | processes.
    """

    def __init__(self, host: str, tmp: Path, prefix: Sequence[str] = (),
                 file: Path = SPLIT, mode: str = "threads") -> None:
        self.host = host
        self.trace = tmp / f"{host}.trace"
        super().__init__(
            [*prefix, SUGAR, "run", str(file), "--host", host, "--mode", mode, "--no-live",
             "--trace", str(self.trace)], tmp / f"{host}.log")

