"""Shares of a split system, each one ``sugar run FILE --host NAME`` subprocess."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

__all__ = ["SUGAR", "SPLIT", "Share", "wait_until", "trace_records"]

SUGAR = str(Path(sys.executable).with_name("sugar"))
SPLIT = Path(__file__).parent / "systems" / "split.yaml"


def wait_until(fn: Any, timeout: float, period: float = 0.1) -> Any:
    """Call ``fn`` until it returns something truthy (returned) or ``timeout`` (None)."""
    deadline = time.monotonic() + timeout
    while True:
        got = fn()
        if got:
            return got
        if time.monotonic() >= deadline:
            return None
        time.sleep(period)


def trace_records(path: Path) -> list[dict[str, Any]]:
    """The firings a ``--trace`` file holds so far."""
    if not path.exists():
        return []
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


class Share:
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
        self.log_path = tmp / f"{host}.log"
        self.trace = tmp / f"{host}.trace"
        self._log = open(self.log_path, "wb")  # noqa: SIM115 - closed in stop()
        self.proc = subprocess.Popen(  # noqa: S603 - argv list
            [*prefix, SUGAR, "run", str(file), "--host", host, "--mode", mode, "--no-live",
             "--trace", str(self.trace)], stdout=self._log, stderr=subprocess.STDOUT)

    def output(self) -> str:
        """What it printed so far."""
        self._log.flush()
        return self.log_path.read_text(errors="replace")

    def kill(self) -> None:
        """kill -9 of the launcher."""
        self.proc.send_signal(signal.SIGKILL)
        self.proc.wait(timeout=10)

    def stop(self) -> int | None:
        """SIGINT (then SIGKILL) if still running; the exit code."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
            try:
                self.proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(timeout=10)
        self._log.close()
        return self.proc.returncode
