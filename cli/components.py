"""``sugar components [TYPE...] [--format text|json]``: installed component types.

For each type: its class, config fields (type, default, description) and actions (with
their descriptions). Loading a component class imports its module (and so rclpy) but
never starts ROS. An unknown or broken type exits 1.
"""

from __future__ import annotations

import json
from typing import Annotated, Any

import typer
from rich.table import Table
from rich.text import Text
from sugarcoat.cli._output import (
    EXIT_INVALID,
    OutputFormat,
    console,
    exit_with,
    keep_stdout_clean,
    plain,
    print_error,
)

__all__ = ["components", "describe_component", "register"]


def describe_component(info: Any) -> dict[str, Any]:
    """A JSON-friendly description of a resolved component type."""
    fields = []
    getter = getattr(info.config_class, "fields_info", None)
    for f in getter() if callable(getter) else []:
        fields.append({"name": f.name, "type": f.type_repr, "default": f.default,
                       "required": f.required, "description": f.doc,
                       "validators": f.validators})
    actions = [{"name": a.name, "kind": a.kind, "description": a.description,
                "params": [{"name": p.name, "type": p.annotation, "required": p.required,
                            "default": p.default} for p in a.params]}
               for a in sorted(info.actions.values(), key=lambda a: (a.kind == "builtin",
                                                                     a.name))]
    cls = info.cls
    from sugarcoat.core.ports import declared_ports

    ports = {}
    for direction in ("inputs", "outputs"):
        declared = declared_ports(getattr(cls, f"allowed_{direction}", None))
        ports[direction] = None if declared is None else [p.to_dict() for p in declared]
    return {"type": info.type_name, "class": f"{cls.__module__}:{cls.__qualname__}",
            "config_class": info.config_class.__name__, "config": fields, "actions": actions,
            "ports": ports}


def _signature(action: dict[str, Any]) -> str:
    parts = []
    for p in action["params"]:
        text = p["name"] + (f": {p['type']}" if p["type"] else "")
        if not p["required"]:
            text += f" = {p['default']!r}"
        parts.append(text)
    return f"{action['name']}({', '.join(parts)})"


def _print(desc: dict[str, Any]) -> None:
    out = console()
    head = Text(desc["type"], style="bold")
    head.append(f"  {desc['class']}  (config: {desc['config_class']})")
    out.print(head)
    table = Table(title="config", title_justify="left")
    for col in ("field", "type", "default", "description"):
        table.add_column(col)
    for f in desc["config"]:
        default = "(required)" if f["required"] else repr(f["default"])
        doc = f["description"] + (f" [{f['validators']}]" if f["validators"] else "")
        table.add_row(*map(plain, (f["name"], f["type"], default, doc)))
    out.print(table)
    actions = Table(title="actions", title_justify="left")
    for col in ("action", "kind", "description"):
        actions.add_column(col)
    for a in desc["actions"]:
        actions.add_row(*map(plain, (_signature(a), a["kind"], a["description"])))
    out.print(actions)
    ports = Table(title="ports", title_justify="left")
    for col in ("direction", "port", "types", "required", "optional"):
        ports.add_column(col)
    for direction, declared in desc["ports"].items():
        if declared is None:
            ports.add_row(direction[:-1], "(any)", "any", "", "")
        for p in declared or []:
            ports.add_row(*map(plain, (direction[:-1], p["key"], " | ".join(p["types"]),
                                       str(p["number_required"]), str(p["number_optional"]))))
    out.print(ports)
    out.print()


def components(
    names: Annotated[list[str] | None, typer.Argument(
        help="component types (default: all)", metavar="TYPE", show_default=False)] = None,
    fmt: Annotated[OutputFormat, typer.Option("--format", "-f",
                                              help="tables or JSON")] = OutputFormat.text,
) -> None:
    """List installed component types: config fields, defaults, and actions."""
    from sugarcoat.errors import ComponentError
    from sugarcoat.system.registry import default_registry

    if fmt is OutputFormat.json:
        keep_stdout_clean()  # loading a component type imports its module (C code too)
    registry = default_registry()
    wanted = names or registry.component_names()
    code = 0
    found = []
    for name in wanted:
        try:
            found.append(describe_component(registry.component(name)))
        except ComponentError as exc:
            print_error(exc.message, exc.hint)
            code = EXIT_INVALID
    if fmt is OutputFormat.json:
        print(json.dumps(found, indent=2, default=repr))
    else:
        if not wanted:
            console().print("no component types installed (entry point group "
                            "sugarcoat.components)")
        for desc in found:
            _print(desc)
    exit_with(code)


def register(app: typer.Typer) -> None:
    """Add the verb to the app."""
    app.command("components")(components)
