"""``sugar validate FILE... [NAME:=VALUE...] [--strict] [--format text|json] [--show-args]``.

Checks system files. Exit 0 when every file is valid, 1 when one has an error (or, with
``--strict``, a warning), 2 when a file cannot be read or an argument is wrong (unknown to
a file, or a value not fitting its type or choices). ``NAME:=VALUE`` items apply to every
file; ``--show-args`` lists each file's arguments instead of validating.
"""

from __future__ import annotations

import sys
from typing import Annotated

import typer
from sugarcoat.cli._output import (
    EXIT_INVALID,
    EXIT_OK,
    EXIT_USAGE,
    OutputFormat,
    exit_with,
    print_diagnostics,
    print_error,
)

__all__ = ["validate", "register"]


def validate(
    items: Annotated[list[str], typer.Argument(
        help="system files (.yaml, .yml, .toml), then NAME:=VALUE arguments",
        metavar="FILE... [NAME:=VALUE]...", show_default=False)],
    strict: Annotated[bool, typer.Option("--strict", help="warnings fail too")] = False,
    fmt: Annotated[OutputFormat, typer.Option(
        "--format", "-f", help="text lines or a JSON list")] = OutputFormat.text,
    show: Annotated[bool, typer.Option(
        "--show-args", help="list the files' arguments (type, default, description)")] = False,
) -> None:
    """Check system files like a compiler: every error with FILE:LINE:COL and a hint."""
    from sugarcoat.cli._args import parse_items, show_args, split_items

    from sugarcoat.system.args import ArgUsageError
    from sugarcoat.system.diagnostics import has_errors
    from sugarcoat.system.load import UnreadableFileError
    from sugarcoat.system.validate import validate_file

    files, assignments = split_items(items)
    if not files:
        print_error("no system file given")
        exit_with(EXIT_USAGE)
    if show:
        show_args(files)
    args = parse_items(assignments)
    code = EXIT_OK
    everything = []
    for name in files:
        try:
            result = validate_file(name, args=args)
        except UnreadableFileError as exc:
            print_error(exc.message)
            code = EXIT_USAGE
            continue
        except ArgUsageError as exc:
            print_error(f"{name}: {exc.message}", exc.hint)
            code = EXIT_USAGE
            continue
        everything.extend(result.diagnostics)
        bad = has_errors(result.diagnostics, strict)
        if bad and code == EXIT_OK:
            code = EXIT_INVALID
        if fmt is OutputFormat.text:
            print_diagnostics(result.diagnostics, fmt)
            n_err = len(result.errors)
            n_warn = len(result.warnings)
            status = "invalid" if bad else "ok"
            print(f"{name}: {status} ({n_err} error(s), {n_warn} warning(s))",
                  file=sys.stdout if not bad else sys.stderr)
    if fmt is OutputFormat.json:
        print_diagnostics(everything, fmt)
    exit_with(code)


def register(app: typer.Typer) -> None:
    """Add the verb to the app."""
    app.command("validate")(validate)
