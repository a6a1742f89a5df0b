"""``NAME:=VALUE`` arguments and ``--show-args`` of the verbs that read a system file.

ros2 launch's spelling: positional ``NAME:=VALUE`` items after (or between) the files.
Anything wrong on the command line is a usage error (exit 2): a malformed item, an
argument the file does not declare (with a did-you-mean), a value that does not fit the
argument's type or choices.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Annotated, Any

import typer
from sugarcoat.cli._output import EXIT_OK, EXIT_USAGE, console, exit_with, fail

__all__ = ["AssignmentsArg", "FileArg", "OutputOpt", "split_items", "parse_items",
           "validate_with_args", "valid_or_exit", "show_args"]

FileArg = Annotated[str, typer.Argument(help="a system file", metavar="FILE",
                                        show_default=False)]
"""The system file argument of the verbs that read one."""
AssignmentsArg = Annotated[list[str] | None, typer.Argument(
    help="arguments of the file", metavar="[NAME:=VALUE]...", show_default=False)]
"""The ``NAME:=VALUE`` items after the file."""
OutputOpt = Annotated[str | None, typer.Option("--output", "-o",
                                               help="write here instead of stdout")]
"""``--output/-o FILE`` (default: stdout)."""


def split_items(items: Iterable[str]) -> tuple[list[str], list[str]]:
    """Split positional items into files and ``NAME:=VALUE`` assignments."""
    files: list[str] = []
    assignments: list[str] = []
    for item in items:
        (assignments if ":=" in item else files).append(item)
    return files, assignments


def parse_items(assignments: Iterable[str]) -> dict[str, str]:
    """``NAME:=VALUE`` items → ``{NAME: VALUE}``; a malformed one exits 2."""
    from sugarcoat.system.args import ArgUsageError, parse_assignments

    try:
        return parse_assignments(assignments)
    except ArgUsageError as exc:
        fail(exc.message, exc.hint, code=EXIT_USAGE)


def valid_or_exit(file: str, assignments: Iterable[str] | None, refused: str) -> Any:
    """Validate ``file`` with its ``NAME:=VALUE`` items; an invalid file prints its
    diagnostics and exits 1 (``{file} is invalid: {refused}``), usage errors exit 2."""
    import sys

    from sugarcoat.cli._output import EXIT_INVALID, OutputFormat, print_diagnostics

    result = validate_with_args(file, parse_items(assignments or []))
    if result.model is None:
        print_diagnostics(result.diagnostics, OutputFormat.text, sys.stderr)
        fail(f"{file} is invalid: {refused}", code=EXIT_INVALID)
    return result


def validate_with_args(file: str, args: Mapping[str, str]) -> Any:
    """Validate ``file`` with ``args``; unreadable file or bad argument → exit 2."""
    from sugarcoat.system.args import ArgUsageError
    from sugarcoat.system.load import UnreadableFileError
    from sugarcoat.system.validate import validate_file

    try:
        return validate_file(file, args=args)
    except UnreadableFileError as exc:
        fail(exc.message, code=EXIT_USAGE)
    except ArgUsageError as exc:
        fail(f"{file}: {exc.message}", exc.hint, code=EXIT_USAGE)


def show_args(files: Iterable[str]) -> None:
    """Print each file's arguments (name, type, default, description) and exit 0."""
    from rich.table import Table
    from rich.text import Text

    from sugarcoat.system.args import declared_args
    from sugarcoat.system.load import UnreadableFileError, load_document

    out = console()
    for file in files:
        try:
            doc, _diags = load_document(file)
        except UnreadableFileError as exc:
            fail(exc.message, code=EXIT_USAGE)
        decls = declared_args(doc) if doc is not None else {}
        if not decls:
            out.print(Text(f"{file}: no arguments"))
            continue
        table = Table(title=Text(f"{file}: arguments"), title_justify="left")
        for col in ("name", "type", "default", "description"):
            table.add_column(col)
        for d in decls.values():
            default = "(required)" if d.required else _show(d.default)
            desc = d.description
            if d.choices is not None:
                desc = (desc + " " if desc else "") + "(one of: " + ", ".join(
                    _show(c) for c in d.choices) + ")"
            table.add_row(Text(d.name), Text(d.type), Text(default), Text(desc))
        out.print(table)
    exit_with(EXIT_OK)


def _show(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    return str(value)
