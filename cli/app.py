"""The ``sugar`` command: one typer app, one module per verb.

Each verb module exposes ``register(app)``. To add a verb, add its module to
:data:`VERB_MODULES` (one line). Exit codes of every command: 0 success, 1 invalid system
file or failure, 2 usage error or unreadable file; no command prints a traceback.
"""

from __future__ import annotations

import errno
import importlib
import os
import sys
from typing import NoReturn

import typer
from sugarcoat.cli._output import OWN_PROCESS

__all__ = ["VERB_MODULES", "app", "build_app", "main"]

VERB_MODULES: tuple[str, ...] = (
    "sugarcoat.cli.validate",
    "sugarcoat.cli.graph",
    "sugarcoat.cli.config",
    "sugarcoat.cli.types",
    "sugarcoat.cli.components",
    "sugarcoat.cli.schema",
    "sugarcoat.cli.run",
    "sugarcoat.cli.test",
    "sugarcoat.cli.observe",
    "sugarcoat.cli.operate",
    "sugarcoat.cli.ui",
)


def build_app() -> typer.Typer:
    """A fresh app with every verb of :data:`VERB_MODULES` registered."""
    new = typer.Typer(
        name="sugar",
        help="Sugarcoat: validate, draw and run declarative ROS 2 systems.",
        no_args_is_help=True,
        add_completion=False,
        pretty_exceptions_enable=False,
        rich_markup_mode=None,
    )
    for module in VERB_MODULES:
        importlib.import_module(module).register(new)
    return new


app = build_app()

#: errors writing the output: no space (``/dev/full``), I/O error, a closed pipe, quota
_OUTPUT_ERRNOS = {errno.ENOSPC, errno.EIO, errno.EPIPE, errno.EDQUOT, errno.EFBIG}


def _stdout_broken() -> bool:
    """Whether writing to stdout fails (so the error came from the output)."""
    try:
        sys.stdout.write("")
        sys.stdout.flush()
    except OSError:
        return True
    return False


def _flush_stdout() -> None:
    """Flush stdout now, so a full disk or a closed pipe is seen here, not at exit."""
    if sys.stdout is not None:
        sys.stdout.flush()


def _output_failed(exc: OSError) -> NoReturn:
    """stdout cannot be written (``/dev/full``, a closed pipe): a clear error, exit 2."""
    try:  # later flushes (at interpreter exit) go nowhere instead of failing again
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):
        pass
    if exc.errno != errno.EPIPE:  # a reader that went away needs no message
        try:
            print(f"error: cannot write the output: {exc.strerror or exc}", file=sys.stderr)
        except OSError:
            pass
    raise SystemExit(2) from None


def main() -> None:
    """Console-script entry point (``sugar``)."""
    try:
        try:
            app(obj={OWN_PROCESS: True})
        finally:
            _flush_stdout()
    except SystemExit:
        raise
    except OSError as exc:
        if exc.errno in _OUTPUT_ERRNOS and _stdout_broken():
            _output_failed(exc)
        print(f"error: internal error: {type(exc).__name__}: {exc}", file=sys.stderr)
        raise SystemExit(1) from None
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        raise SystemExit(130) from None
    except Exception as exc:  # noqa: BLE001 - the last guard: no traceback, ever
        print(f"error: internal error: {type(exc).__name__}: {exc}", file=sys.stderr)
        raise SystemExit(1) from None


if __name__ == "__main__":
    main()
