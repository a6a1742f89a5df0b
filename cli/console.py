"""``sugar run``'s terminal: every log line prints above the live table, none is erased.

rich's Live table redraws the bottom of the terminal; anything else written to the
terminal meanwhile — ROS's C loggers (rcutils writes to file descriptor 2 directly), the
component processes (they inherit the descriptors), Python's prints — lands inside the
redrawn area and is wiped by the next redraw. :class:`TerminalCapture` therefore points
descriptors 1 and 2 at a pipe for the duration of the live table: a reader thread prints
each complete line through the Live's console (above the table), and the table itself is
drawn on a duplicate of the real terminal. Everything is restored on exit, and what is
still in the pipe is printed first.
"""

from __future__ import annotations

import os
import sys
import threading
from typing import IO, Any

__all__ = ["TerminalCapture"]

#: bytes of one line at most (longer lines are cut, with a marker)
_MAX_LINE = 8192


class TerminalCapture:
    """Redirect fds 1 and 2 to a pipe whose lines go to ``emit`` (see the module doc).

    Use as a context manager; :attr:`terminal` is the real terminal (a text stream) the
    live table is drawn on.
    """

    def __init__(self) -> None:
        self.terminal: IO[str] | None = None
        self._saved: tuple[int, int] | None = None
        self._read_fd: int | None = None
        self._thread: threading.Thread | None = None
        self._emit: Any = None
        self._lock = threading.Lock()
        self._pending: list[str] = []

    def __enter__(self) -> TerminalCapture:
        sys.stdout.flush()
        sys.stderr.flush()
        saved = (os.dup(1), os.dup(2))
        self.terminal = os.fdopen(os.dup(saved[0]), "w", buffering=1, encoding="utf-8",
                                  errors="replace")
        read_fd, write_fd = os.pipe()
        os.dup2(write_fd, 1)
        os.dup2(write_fd, 2)
        os.close(write_fd)
        self._saved = saved
        self._read_fd = read_fd
        self._thread = threading.Thread(target=self._pump, name="sugar-console", daemon=True)
        self._thread.start()
        return self

    def set_sink(self, emit: Any) -> None:
        """Send every captured line to ``emit(line)`` (lines before that are queued)."""
        with self._lock:
            self._emit = emit
            pending, self._pending = self._pending, []
        for line in pending:
            emit(line)

    def _line(self, raw: bytes) -> None:
        if len(raw) > _MAX_LINE:
            raw = raw[:_MAX_LINE] + f" ... [{len(raw)} bytes]".encode()
        line = raw.decode("utf-8", "replace").rstrip("\r")
        with self._lock:
            emit = self._emit
            if emit is None:
                self._pending.append(line)
                return
        try:
            emit(line)
        except Exception:  # noqa: BLE001 - the terminal went away: write it raw
            if self.terminal is not None:
                self.terminal.write(line + "\n")

    def _pump(self) -> None:
        buf = b""
        fd = self._read_fd
        while fd is not None:
            try:
                chunk = os.read(fd, 65536)
            except OSError:
                break
            if not chunk:
                break
            buf += chunk
            *lines, buf = buf.split(b"\n")
            for raw in lines:
                self._line(raw)
            if len(buf) > _MAX_LINE:
                self._line(buf)
                buf = b""
        if buf:
            self._line(buf)

    def __exit__(self, *exc: object) -> None:
        sys.stdout.flush()
        sys.stderr.flush()
        if self._saved is not None:
            # the pipe's write ends are fds 1 and 2 (and the children's): point 1 and 2
            # back at the terminal; the reader sees EOF once the children are gone too
            os.dup2(self._saved[0], 1)
            os.dup2(self._saved[1], 2)
            os.close(self._saved[0])
            os.close(self._saved[1])
            self._saved = None
        if self._thread is not None:
            self._thread.join(timeout=2.0)
        if self._read_fd is not None and (self._thread is None or not self._thread.is_alive()):
            os.close(self._read_fd)
            self._read_fd = None
        if self.terminal is not None:
            self.terminal.flush()
