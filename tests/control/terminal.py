"""Run a command under a pseudo-terminal and read the screen a terminal would show.

The bytes go through pyte (a VT100 emulator) with a scroll-back history, so what a
redraw erased is gone here too — as in a real terminal (tmux capture-pane).
"""

from __future__ import annotations

import os
import pty
import select
import signal
import subprocess
import time
from collections.abc import Sequence

import pyte

__all__ = ["run_in_terminal"]


def run_in_terminal(argv: Sequence[str], timeout: float, env: dict[str, str] | None = None,
                    columns: int = 160, lines: int = 40) -> tuple[int | None, list[str]]:
    """Run ``argv`` in a pty until it exits (SIGINT at ``timeout``, then SIGKILL).

    Returns:
        (exit code, every line of the scroll-back and the screen, trailing blanks cut)
    """
    screen = pyte.HistoryScreen(columns, lines, history=5000, ratio=0.5)
    stream = pyte.ByteStream(screen)
    master, slave = pty.openpty()
    os.set_blocking(master, False)
    import fcntl
    import struct
    import termios

    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", lines, columns, 0, 0))
    proc = subprocess.Popen(  # noqa: S603 - argv list
        list(argv), stdin=slave, stdout=slave, stderr=slave, env=env, start_new_session=True,
        close_fds=True)
    os.close(slave)
    deadline = time.monotonic() + timeout
    interrupted = False
    try:
        while True:
            ready, _, _ = select.select([master], [], [], 0.1)
            if ready:
                try:
                    data = os.read(master, 65536)
                except OSError:
                    data = b""
                if data:
                    stream.feed(data)
                elif proc.poll() is not None:
                    break
            elif proc.poll() is not None:
                break
            if time.monotonic() > deadline and not interrupted:
                interrupted = True
                os.killpg(proc.pid, signal.SIGINT)
                deadline = time.monotonic() + 15
            elif time.monotonic() > deadline:
                os.killpg(proc.pid, signal.SIGKILL)
                break
    finally:
        os.close(master)
        code = proc.wait(timeout=20)
    history = ["".join(ch.data for ch in row.values()) if isinstance(row, dict)
               else "".join(row[x].data for x in range(columns)) for row in screen.history.top]
    shown = list(screen.display)
    out = [line.rstrip() for line in [*history, *shown]]
    while out and not out[-1]:
        out.pop()
    return code, out
