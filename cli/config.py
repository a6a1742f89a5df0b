"""``sugar config FILE [NAME:=VALUE...] [--format yaml|toml|json]``: the expanded system.

Prints the system as it runs: includes merged, substitutions done, argument defaults
filled, every ROS name absolute. The output is itself a system file (no ``args``, no
``include``) that validates and runs the same. Exit 1 when the file is invalid (its
diagnostics are printed), 2 for an unreadable file or a wrong argument.
"""

from __future__ import annotations

import enum
import sys
from pathlib import Path
from typing import Annotated

import typer
from sugarcoat.cli._args import AssignmentsArg, FileArg, OutputOpt
from sugarcoat.cli._output import (
    EXIT_OK,
    OutputFormat,
    exit_with,
    fail,
    print_diagnostics,
    write_output,
)

__all__ = ["ConfigFormat", "config", "register"]


class ConfigFormat(enum.StrEnum):
    """Output formats of ``sugar config``."""

    yaml = "yaml"
    toml = "toml"
    json = "json"


def config(
    file: FileArg,
    assignments: AssignmentsArg = None,
    fmt: Annotated[ConfigFormat, typer.Option(
        "--format", "-f", help="yaml, toml or json")] = ConfigFormat.yaml,
    output: OutputOpt = None,
) -> None:
    """Print the fully expanded system (includes merged, substitutions done)."""
    from sugarcoat.cli._args import valid_or_exit

    from sugarcoat.errors import SugarcoatError
    from sugarcoat.system.expanded import dump, expanded_data

    result = valid_or_exit(file, assignments, "nothing printed")
    if result.diagnostics:
        print_diagnostics(result.diagnostics, OutputFormat.text, sys.stderr)
    data = expanded_data(result.expansion.doc.data, Path(file).resolve().parent)
    try:
        text = dump(data, fmt.value)
    except SugarcoatError as exc:
        fail(exc.message, exc.hint)
    write_output(text, output)
    exit_with(EXIT_OK)


def register(app: typer.Typer) -> None:
    """Add the verb to the app."""
    app.command("config")(config)
