"""One ``sugar ...`` command in a subprocess, its output in a log file (for tests)."""

from __future__ import annotations

import signal
import subprocess
from collections.abc import Sequence
from pathlib import Path

__all__ = ["SugarProcess"]


class SugarProcess:
    """Start ``argv`` with stdout and stderr into ``log_path``; read, stop or kill it.

    Args:
        argv: the command line (a list: no shell).
        log_path: where its output goes (truncated).
    """

    def __init__(self, argv: Sequence[str], log_path: Path) -> None:
        self.log_path = log_path
        self._log = open(log_path, "wb")  # noqa: SIM115 - closed in stop()
        self.proc = subprocess.Popen(  # noqa: S603 - argv list
            list(argv), stdout=self._log, stderr=subprocess.STDOUT)

    def output(self) -> str:
        """What it printed so far."""
        self._log.flush()
        return self.log_path.read_text(errors="replace")

    def kill(self) -> None:
        """kill -9 of the process."""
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
