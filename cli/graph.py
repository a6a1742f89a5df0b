"""``sugar graph FILE [NAME:=VALUE...] [-o FILE] [--format dot|mermaid|svg|png]``: draw a system.

DOT on stdout by default; svg/png through Graphviz ``dot``. An invalid file prints its
diagnostics and exits 1; an unreadable one exits 2.
"""

from __future__ import annotations

import enum
from typing import Annotated

import typer
from sugarcoat.cli._args import AssignmentsArg, FileArg, OutputOpt
from sugarcoat.cli._output import (
    exit_with,
    fail,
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
    file: FileArg,
    assignments: AssignmentsArg = None,
    output: OutputOpt = None,
    fmt: Annotated[GraphFormat, typer.Option("--format", "-f",
                                             help="dot, mermaid, svg or png")] = GraphFormat.dot,
) -> None:
    """Draw the system: components, topics, events, depends_on."""
    from sugarcoat.cli._args import valid_or_exit

    from sugarcoat.system.graph import GraphError, render_graph, to_dot, to_mermaid

    result = valid_or_exit(file, assignments, "no graph drawn")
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
