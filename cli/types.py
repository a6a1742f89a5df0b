"""``sugar types [--format text|json]``: the supported message types and their ROS names."""

from __future__ import annotations

import json
from typing import Annotated

import typer
from rich.markup import escape
from rich.table import Table
from sugarcoat.cli._output import OutputFormat, console, exit_with

__all__ = ["types", "register"]


def _summary(cls: type) -> str:
    """The Python data a type decodes to and converts from."""
    form = getattr(cls, "python_form", None)
    if callable(form):
        return str(form())
    doc = (cls.__doc__ or "").strip()
    return doc.splitlines()[0] if doc else ""


def types(
    fmt: Annotated[OutputFormat, typer.Option("--format", "-f",
                                              help="a table or JSON")] = OutputFormat.text,
) -> None:
    """List the message types a topic may use (the name or the full ROS name)."""
    from sugarcoat.io.supported_types import list_types

    rows = [(name, cls.ros_name(), _summary(cls)) for name, cls in list_types().items()]
    if fmt is OutputFormat.json:
        print(json.dumps([{"name": n, "ros_type": r, "description": d} for n, r, d in rows],
                         indent=2))
        exit_with(0)
    table = Table(title="Supported message types")
    table.add_column("name", style="bold")
    table.add_column("ROS type")
    table.add_column("Python data")
    for row in rows:
        table.add_row(*(escape(cell) for cell in row))  # `[x, y, z]` is not rich markup
    console().print(table)
    exit_with(0)


def register(app: typer.Typer) -> None:
    """Add the verb to the app."""
    app.command("types")(types)
