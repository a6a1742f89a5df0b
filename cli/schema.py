"""``sugar schema [-o FILE]``: print the JSON Schema of system files."""

from __future__ import annotations

import typer
from sugarcoat.cli._args import OutputOpt
from sugarcoat.cli._output import exit_with, write_output

__all__ = ["schema", "register"]


def schema(
    output: OutputOpt = None,
) -> None:
    """Print the JSON Schema (draft 2020-12) of system files, for editors."""
    from sugarcoat.system.schema import schema_text

    write_output(schema_text(), output)
    exit_with(0)


def register(app: typer.Typer) -> None:
    """Add the verb to the app."""
    app.command("schema")(schema)
