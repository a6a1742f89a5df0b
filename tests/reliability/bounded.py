"""Run a command with its time and memory measured and bounded.

``run_bounded(argv, timeout=..., max_rss_mb=...)`` runs ``argv`` in its own session with an
address-space cap (so a regression cannot eat the machine), kills the whole group at the
deadline, and reads the child's peak RSS from ``wait4``. The test then asserts both bounds:
the harness, not the wall clock of the test runner, says how long and how big it was.
"""

from __future__ import annotations

import os
import resource
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

__all__ = ["Bounded", "run_bounded", "SUGAR"]

SUGAR = str(Path(sys.executable).with_name("sugar"))
#: the address-space cap of the child (a guard; the asserted bound is the RSS)
_AS_CAP = 4 * 1024**3


@dataclass
class Bounded:
    """What a bounded run did."""

    returncode: int
    stdout: str
    stderr: str
    seconds: float
    cpu_seconds: float
    rss_mb: float
    timed_out: bool

    def check(self, seconds: float, rss_mb: float) -> None:
        """Assert the run ended by itself within ``seconds`` of CPU time and ``rss_mb``.

        CPU time (user + system, from ``wait4``) is the process's own cost: the shared
        2-core machine's load stretches the wall clock, not this. The wall clock is only
        bounded by the run's timeout.
        """
        assert not self.timed_out, f"killed at the deadline:\n{self.stderr[-2000:]}"
        assert self.cpu_seconds <= seconds, \
            f"used {self.cpu_seconds:.1f} s of CPU (bound {seconds} s)"
        assert self.rss_mb <= rss_mb, f"peak RSS {self.rss_mb:.0f} MB (bound {rss_mb} MB)"
        assert "Traceback" not in self.stderr + self.stdout, self.stderr[-3000:]


def _limit() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (_AS_CAP, _AS_CAP))


def run_bounded(argv: list[str], *, timeout: float, stdin: Any = subprocess.DEVNULL,
                feed: bytes | None = None, cwd: str | Path | None = None,
                env: dict[str, str] | None = None) -> Bounded:
    """Run ``argv``; kill its group after ``timeout`` s.

    Args:
        argv: the command.
        timeout: seconds until the whole process group is killed.
        stdin: the child's stdin (a file object, ``subprocess.PIPE``...).
        feed: with ``stdin=subprocess.PIPE``, bytes written over and over until the child
            closes its end (``cat /dev/zero |`` without a shell).
        cwd: working directory.
        env: environment (default: inherited).
    """
    start = time.monotonic()
    proc = subprocess.Popen(argv, stdin=stdin, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            cwd=cwd, env=env, start_new_session=True, preexec_fn=_limit)
    out: dict[str, bytes] = {}

    def drain(name: str, stream: IO[bytes]) -> None:
        out[name] = stream.read()

    threads = [threading.Thread(target=drain, args=(n, s), daemon=True)
               for n, s in (("out", proc.stdout), ("err", proc.stderr))]
    if feed is not None and proc.stdin is not None:
        writer_stdin = proc.stdin

        def writer() -> None:
            try:
                while True:
                    writer_stdin.write(feed)
            except (BrokenPipeError, OSError, ValueError):
                pass

        threads.append(threading.Thread(target=writer, daemon=True))
    for t in threads:
        t.start()
    timed_out = False
    deadline = start + timeout
    while True:
        pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
        if pid:
            break
        if time.monotonic() > deadline:
            timed_out = True
            os.killpg(proc.pid, signal.SIGKILL)
            pid, status, usage = os.wait4(proc.pid, 0)
            break
        time.sleep(0.02)
    seconds = time.monotonic() - start
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.stdin is not None:
        try:
            proc.stdin.close()
        except OSError:
            pass
    for t in threads:
        t.join(timeout=5)
    return Bounded(returncode=proc.returncode,
                   stdout=out.get("out", b"").decode("utf-8", "replace"),
                   stderr=out.get("err", b"").decode("utf-8", "replace"),
                   seconds=seconds, cpu_seconds=usage.ru_utime + usage.ru_stime,
                   rss_mb=usage.ru_maxrss / 1024, timed_out=timed_out)
