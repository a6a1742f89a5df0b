"""Shared rendering and exit-code helpers of the ``sugar`` verbs.

Exit codes of every command: :data:`EXIT_OK` (0) success, :data:`EXIT_INVALID` (1) the
system file is invalid or the command failed, :data:`EXIT_USAGE` (2) usage error or an
unreadable file. Nothing here prints a traceback.
"""

from __future__ import annotations

import enum
import os
import sys
from collections.abc import Iterable
from typing import Any, NoReturn

import typer
from rich.console import Console

__all__ = [
    "OWN_PROCESS",
    "EXIT_OK",
    "EXIT_INVALID",
    "EXIT_USAGE",
    "OutputFormat",
    "console",
    "err_console",
    "keep_stdout_clean",
    "print_error",
    "fail",
    "exit_with",
    "write_output",
    "print_diagnostics",
    "plain",
    "clip",
    "MAX_CELL_CHARS",
]

#: key of ``ctx.obj`` set by the console entry point (``sugarcoat.cli.app.main``): the
#: command owns its process, so ``sugar run`` may give it process-wide middleware settings
#: (a ``CliRunner`` test's process is not the command's)
OWN_PROCESS = "own_process"

#: the longest value shown in a table cell or an event line (longer ones are cut, marked)
MAX_CELL_CHARS = 60

EXIT_OK = 0
EXIT_INVALID = 1
EXIT_USAGE = 2


class OutputFormat(enum.StrEnum):
    """``--format`` of the reporting verbs."""

    text = "text"
    json = "json"


def console() -> Console:
    """A console on the current stdout (looked up each call, so CliRunner captures it)."""
    return Console(file=sys.stdout, soft_wrap=True, highlight=False)


def err_console() -> Console:
    """A console on the current stderr."""
    return Console(file=sys.stderr, soft_wrap=True, highlight=False)


_clean_stdout = False


def keep_stdout_clean() -> None:
    """From now on only this program's own output reaches stdout; the rest goes to stderr.

    A verb that runs ROS in this process (the control verbs, ``sugar test --live``) or
    loads component modules hosts code that writes to file descriptor 1 directly: the
    middleware (a Fast DDS ``[RTPS_TRANSPORT_SHM Error]``, an ``[XMLPARSER Error]`` about a
    profile file), rclpy's C side, a C extension. Written into the verb's stdout, that
    would break a ``--format json`` document or a table a script reads. So descriptor 1
    becomes a copy of stderr for the rest of the process, and ``sys.stdout`` writes
    (line-buffered) to a saved copy of the real stdout. Never undone: the middleware also
    writes at teardown, after the verb's output. A no-op when ``sys.stdout`` is not
    descriptor 1 (typer's CliRunner, pytest's capture, an embedding program) and after
    the first call.
    """
    global _clean_stdout
    if _clean_stdout:
        return
    try:
        if sys.stdout.fileno() != 1:
            return
    except (AttributeError, OSError, ValueError):  # io.UnsupportedOperation is an OSError
        return
    sys.stdout.flush()
    real = os.dup(1)
    os.dup2(2, 1)
    sys.stdout = open(real, "w", buffering=1, encoding=sys.stdout.encoding,  # noqa: SIM115
                      errors=sys.stdout.errors)
    _clean_stdout = True


def plain(value: Any) -> Any:
    """A rich ``Text`` of ``value`` as is: data and file content are never rich markup
    (``[/]`` in a topic's String is shown, not parsed)."""
    from rich.text import Text

    return Text(str(value))


def clip(text: str, limit: int = MAX_CELL_CHARS) -> str:
    """``text`` cut to ``limit`` characters, with a marker and its full size."""
    if len(text) <= limit:
        return text
    return f"{text[:limit]}...<cut, {len(text)} chars>"


def print_error(message: str, hint: str | None = None) -> None:
    """``error: MESSAGE`` (and ``  hint: ...``) on stderr, without markup."""
    text = f"error: {message}" + (f"\n  hint: {hint}" if hint else "")
    print(text, file=sys.stderr)


def exit_with(code: int) -> NoReturn:
    """End the command with ``code``."""
    raise typer.Exit(code)


def fail(message: str, hint: str | None = None, code: int = EXIT_INVALID) -> NoReturn:
    """Print an error and end the command (default exit code 1)."""
    print_error(message, hint)
    exit_with(code)


def write_output(data: str | bytes, path: str | None) -> None:
    """Write to ``path`` or, when ``None`` or ``-``, to stdout (bytes as binary).

    An unwritable path is a usage error (exit 2).
    """
    if path is None or path == "-":
        if isinstance(data, bytes):
            sys.stdout.flush()
            buffer = getattr(sys.stdout, "buffer", None)
            if buffer is not None:
                buffer.write(data)
                buffer.flush()
            else:  # pragma: no cover - text-only streams
                sys.stdout.write(data.decode("utf-8", "replace"))
        else:
            sys.stdout.write(data)
        return
    try:
        mode = "wb" if isinstance(data, bytes) else "w"
        with open(path, mode, **({} if isinstance(data, bytes) else {"encoding": "utf-8"})) as fh:
            fh.write(data)
    except OSError as exc:
        fail(f"cannot write {path}: {exc.strerror or exc}", code=EXIT_USAGE)


def print_diagnostics(diagnostics: Iterable[Any], fmt: OutputFormat, stream: Any = None
                      ) -> None:
    """Print diagnostics as text lines or as a JSON list."""
    from sugarcoat.system.diagnostics import render_json, render_text

    diags = list(diagnostics)
    out = stream or sys.stdout
    if fmt is OutputFormat.json:
        out.write(render_json(diags) + "\n")
    elif diags:
        out.write(render_text(diags) + "\n")
