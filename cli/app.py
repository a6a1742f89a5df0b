"""The ``sugar`` command: one typer app, one module per verb.

Each verb module exposes ``register(app)``. To add a verb, add its module to
:data:`VERB_MODULES` (one line). Exit codes of every command: 0 success, 1 invalid system
file or failure, 2 usage error or unreadable file; no command prints a traceback.
"""

from __future__ import annotations

import importlib
import sys

import typer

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


def main() -> None:
    """Console-script entry point (``sugar``)."""
    try:
        app()
    except SystemExit:
        raise
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        raise SystemExit(130) from None
    except Exception as exc:  # noqa: BLE001 - the last guard: no traceback, ever
        print(f"error: internal error: {type(exc).__name__}: {exc}", file=sys.stderr)
        raise SystemExit(1) from None


if __name__ == "__main__":
    main()
