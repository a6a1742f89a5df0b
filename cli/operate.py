"""The command verbs of the control plane.

* ``sugar start|stop|restart SYSTEM COMPONENT`` — lifecycle of one component;
* ``sugar call SYSTEM COMPONENT.ACTION [--args JSON]`` — run a component action, print
  its result (JSON);
* ``sugar set SYSTEM COMPONENT.FIELD VALUE`` — set a config field (VALUE is read as JSON
  when it parses, else as a string; the component validates it);
* ``sugar trigger SYSTEM EVENT`` — run an event's actions now;
* ``sugar shutdown SYSTEM`` — stop the whole system (``sugar run`` then exits 0).

Every verb takes ``--timeout S`` (default 5) to find the system; the answer may take longer
(a restart waits for ACTIVE, at most 35 s). Exit codes: 0 done, 1 refused or failed (the
reason is printed, with a did-you-mean for unknown names), 2 usage or no such system.
"""

from __future__ import annotations

import json
from typing import Annotated, Any

import typer
from sugarcoat.cli._control import Timeout, system_session
from sugarcoat.cli._output import EXIT_USAGE, OutputFormat, fail

__all__ = ["register"]

SystemName = Annotated[str, typer.Argument(help="the system's name", metavar="SYSTEM",
                                           show_default=False)]
Component = Annotated[str, typer.Argument(help="the component", metavar="COMPONENT",
                                          show_default=False)]
Format = Annotated[OutputFormat, typer.Option("--format", "-f", help="text or json")]


def _run(system: str, verb: str, target: str, args: Any, timeout: float,
         fmt: OutputFormat, done: str) -> None:
    with system_session(system, timeout) as (client, name):
        result = client.command(name, verb, target, args, timeout=timeout)
    if fmt is OutputFormat.json:
        print(json.dumps({"ok": True, "result": result}, default=str))
    elif verb == "call":
        print(json.dumps(result, default=str))
    else:
        print(done.format(result=result), flush=True)


def _lifecycle(verb: str) -> Any:
    def command(system: SystemName, component: Component, fmt: Format = OutputFormat.text,
                timeout: Timeout = 5.0) -> None:
        _run(system, verb, component, None, timeout, fmt,
             f"{component}: {verb} done" + " ({result[state]})")

    command.__name__ = verb
    command.__doc__ = {"start": "Configure and activate one component.",
                       "stop": "Deactivate one component.",
                       "restart": "Deactivate and activate one component again."}[verb]
    return command


def call(
    system: SystemName,
    target: Annotated[str, typer.Argument(help="COMPONENT.ACTION", metavar="COMPONENT.ACTION",
                                          show_default=False)],
    args: Annotated[str | None, typer.Option(
        "--args", "-a", help="keyword arguments, a JSON object", metavar="JSON")] = None,
    fmt: Format = OutputFormat.text,
    timeout: Timeout = 5.0,
) -> None:
    """Run a component action; print its result as JSON."""
    kwargs: Any = None
    if args is not None:
        try:
            kwargs = json.loads(args)
        except ValueError as exc:
            fail(f"--args is not JSON: {exc}", code=EXIT_USAGE)
        if not isinstance(kwargs, dict):
            fail("--args must be a JSON object, e.g. '{\"speed\": 0.5}'", code=EXIT_USAGE)
    _run(system, "call", target, kwargs, timeout, fmt, "")


def set_field(
    system: SystemName,
    target: Annotated[str, typer.Argument(help="COMPONENT.FIELD", metavar="COMPONENT.FIELD",
                                          show_default=False)],
    value: Annotated[str, typer.Argument(help="the new value (JSON, or a plain string)",
                                         metavar="VALUE", show_default=False)],
    fmt: Format = OutputFormat.text,
    timeout: Timeout = 5.0,
) -> None:
    """Set a config field of a component (its ROS parameter)."""
    try:
        parsed: Any = json.loads(value)
    except ValueError:
        parsed = value
    _run(system, "set", target, parsed, timeout, fmt, f"{target} = {json.dumps(parsed)}")


def trigger(
    system: SystemName,
    event: Annotated[str, typer.Argument(help="the event", metavar="EVENT",
                                         show_default=False)],
    fmt: Format = OutputFormat.text,
    timeout: Timeout = 5.0,
) -> None:
    """Run an event's actions now (its firing shows in sugar events)."""
    _run(system, "trigger", event, None, timeout, fmt, f"{event}: triggered")


def shutdown(system: SystemName, fmt: Format = OutputFormat.text,
             timeout: Timeout = 5.0) -> None:
    """Stop the whole system (every host part)."""
    _run(system, "shutdown", "", None, timeout, fmt, f"{system}: shutting down")


def register(app: typer.Typer) -> None:
    """Add the verbs to the app."""
    for verb in ("start", "stop", "restart"):
        app.command(verb)(_lifecycle(verb))
    app.command("call")(call)
    app.command("set")(set_field)
    app.command("trigger")(trigger)
    app.command("shutdown")(shutdown)
