"""``sugar graph FILE [NAME:=VALUE...] [-o FILE] [--format dot|mermaid|svg|png]``: draw a system.

DOT on stdout by default; svg/png through Graphviz ``dot``. An invalid file prints its
diagnostics and exits 1; an unreadable one exits 2.
"""

from __future__ import annotations

import enum
import sys
from typing import Annotated

import typer
from sugarcoat.cli._output import (
    EXIT_INVALID,
    OutputFormat,
    exit_with,
    fail,
    print_diagnostics,
    write_output,
)

__all__ = ["GraphFormat", "graph", "register"]


class GraphFormat(enum.StrEnum):
    """Output formats of ``sugar graph``."""

    dot = "dot"
    mermaid = "mermaid"
    svg = "svg"
    png = "png"


def graph(
    file: Annotated[str, typer.Argument(help="a system file", metavar="FILE", show_default=False)],
    assignments: Annotated[list[str] | None, typer.Argument(
        help="arguments of the file", metavar="[NAME:=VALUE]...", show_default=False)] = None,
    output: Annotated[str | None, typer.Option("--output", "-o",
                                               help="write here instead of stdout")] = None,
    fmt: Annotated[GraphFormat, typer.Option("--format", "-f",
                                             help="dot, mermaid, svg or png")] = GraphFormat.dot,
) -> None:
    """Draw the system: components, topics, events, depends_on."""
    from sugarcoat.cli._args import parse_items, validate_with_args

    from sugarcoat.system.graph import GraphError, render_graph, to_dot, to_mermaid

    result = validate_with_args(file, parse_items(assignments or []))
    if result.model is None:
        print_diagnostics(result.diagnostics, OutputFormat.text, sys.stderr)
        fail(f"{file} is invalid: no graph drawn", code=EXIT_INVALID)
    if fmt is GraphFormat.mermaid:
        write_output(to_mermaid(result.model), output)
    elif fmt is GraphFormat.dot:
        write_output(to_dot(result.model), output)
    else:
        try:
            data = render_graph(to_dot(result.model), fmt.value)
        except GraphError as exc:
            fail(exc.message, exc.hint)
        write_output(data, output)
    exit_with(0)


def register(app: typer.Typer) -> None:
    """Add the verb to the app."""
    app.command("graph")(graph)
