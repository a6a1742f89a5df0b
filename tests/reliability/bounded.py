"""Run a command with its time and memory measured and bounded.

``run_bounded(argv, timeout=..., max_rss_mb=...)`` runs ``argv`` in its own session with an
address-space cap (so a regression cannot eat the machine), kills the whole group at the
deadline, and reads the child's peak RSS from ``wait4``. The test then asserts both bounds:
the harness, not the wall clock of the test runner, says how long and how big it was.

The command is started by a small trampoline (a bare ``python -I -S``) that forks and
execs it and reports the ``wait4`` figures of that grandchild. Measured on the direct child
of the test process, ``ru_maxrss`` would include the RSS of the test process itself at the
fork (the kernel keeps the high-water mark of the address space the child had before its
``exec``): a 300 MB pytest worker made a 81 MB ``sugar validate`` read as 305 MB.
"""

from __future__ import annotations

import os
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


#: forks and execs argv[3:] with the address-space cap argv[2]; writes "utime stime maxrss"
#: of it to fd argv[1]; exits as it did (a signal death is passed on as the same signal)
_TRAMPOLINE = """
import os, resource, signal, sys
report, cap, argv = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3:]
pid = os.fork()
if pid == 0:
    os.close(report)
    resource.setrlimit(resource.RLIMIT_AS, (cap, cap))
    try:
        os.execv(argv[0], argv)
    finally:
        os._exit(127)
while True:
    try:
        _, status, ru = os.wait4(pid, 0)
        break
    except InterruptedError:
        continue
os.write(report, f"{ru.ru_utime} {ru.ru_stime} {ru.ru_maxrss}".encode())
os.close(report)
if os.WIFSIGNALED(status):
    sig = os.WTERMSIG(status)
    signal.signal(sig, signal.SIG_DFL)
    os.kill(os.getpid(), sig)
os._exit(os.waitstatus_to_exitcode(status))
"""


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
    report_r, report_w = os.pipe()
    try:
        proc = subprocess.Popen(
            [sys.executable, "-I", "-S", "-c", _TRAMPOLINE, str(report_w), str(_AS_CAP),
             *argv],
            stdin=stdin, stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=cwd, env=env,
            start_new_session=True, pass_fds=(report_w,))
    finally:
        os.close(report_w)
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
    with os.fdopen(report_r, "rb") as fh:
        report = fh.read().split()
    if len(report) == 3:  # the command's own figures (none if killed at the deadline)
        cpu, rss_kb = float(report[0]) + float(report[1]), float(report[2])
    else:
        cpu, rss_kb = usage.ru_utime + usage.ru_stime, float(usage.ru_maxrss)
    return Bounded(returncode=proc.returncode,
                   stdout=out.get("out", b"").decode("utf-8", "replace"),
                   stderr=out.get("err", b"").decode("utf-8", "replace"),
                   seconds=seconds, cpu_seconds=cpu, rss_mb=rss_kb / 1024,
                   timed_out=timed_out)
