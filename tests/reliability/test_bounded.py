"""The bounded-run harness measures the command, not the test process that starts it."""

from __future__ import annotations

import signal
import sys

from tests.reliability.bounded import run_bounded

MB = 1024 * 1024


def test_the_peak_rss_is_the_commands_not_the_test_process() -> None:
    ballast = bytearray(200 * MB)
    for i in range(0, len(ballast), 4096):  # touched: resident in this process
        ballast[i] = 1
    small = run_bounded([sys.executable, "-c", "pass"], timeout=30)
    big = run_bounded([sys.executable, "-c",
                       "b = bytearray(150 * 1024 * 1024)\n"
                       "for i in range(0, len(b), 4096): b[i] = 1"], timeout=30)
    del ballast
    assert small.returncode == 0 and small.rss_mb < 60, small
    assert big.returncode == 0 and 150 <= big.rss_mb < 220, big


def test_exit_codes_signals_and_cpu_time_are_passed_on() -> None:
    code = run_bounded([sys.executable, "-c", "raise SystemExit(3)"], timeout=30)
    assert code.returncode == 3
    killed = run_bounded([sys.executable, "-c", "import os; os.kill(os.getpid(), 15)"],
                         timeout=30)
    assert killed.returncode == -signal.SIGTERM
    busy = run_bounded([sys.executable, "-c",
                        "import time\nt = time.process_time()\n"
                        "while time.process_time() - t < 0.5: pass"], timeout=30)
    assert busy.returncode == 0 and 0.5 <= busy.cpu_seconds < 5.0, busy


def test_a_command_past_its_deadline_is_killed_with_its_group() -> None:
    run = run_bounded([sys.executable, "-c", "import time; time.sleep(60)"], timeout=1.0)
    assert run.timed_out and run.seconds < 10
