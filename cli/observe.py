"""The read verbs of the control plane: ``sugar ls``, ``status``, ``events``, ``logs``.

* ``sugar ls`` — running systems: name, host(s), mode, components up/total, uptime.
* ``sugar status [SYSTEM] [--watch]`` — the component table.
* ``sugar events [SYSTEM] [--last N] [--event NAME] [--follow]`` — firings with their
  values and each action's outcome (the launcher keeps the last 200).
* ``sugar logs [SYSTEM] [COMPONENT] [--follow]`` — the system's log lines from /rosout.

Every verb takes ``--format text|json`` and ``--timeout S`` (default 5: the time DDS may
take to find the system). Exit codes: 0 ok, 2 usage or no such system.
"""

from __future__ import annotations

import json
import sys
import threading
import time
from typing import Annotated, Any

import typer
from rich.text import Text
from sugarcoat.cli._control import (
    SystemArg,
    Timeout,
    client_session,
    firing_line,
    follow_option,
    status_table,
    system_session,
    uptime,
)
from sugarcoat.cli._output import OutputFormat, console

__all__ = ["ls", "status", "events", "logs", "register"]

Format = Annotated[OutputFormat, typer.Option("--format", "-f", help="text or json")]
_LEVELS = {10: "DEBUG", 20: "INFO", 30: "WARN", 40: "ERROR", 50: "FATAL"}


def _summary(system: str, states: dict[str, dict[str, Any]]) -> dict[str, Any]:
    comps = [c for h in states.values() for c in h["components"]]
    return {
        "system": system,
        "hosts": sorted(states),
        "mode": ",".join(sorted({s["mode"] for s in states.values()})),
        "file": next((s["file"] for s in states.values() if s["file"]), ""),
        "components_up": sum(1 for c in comps if c["lifecycle_state"] == "active"),
        "components": len(comps),
        "start_time": min(s["start_time"] for s in states.values()),
    }


def ls(fmt: Format = OutputFormat.text, timeout: Timeout = 5.0) -> None:
    """List the systems running on this ROS domain."""
    with client_session() as client:
        found = client.systems(timeout)
    rows = [_summary(name, found[name]) for name in sorted(found)]
    if fmt is OutputFormat.json:
        print(json.dumps(rows, indent=2))
        return
    if not rows:
        print("no running system on this ROS domain")
        return
    from rich.table import Table

    table = Table(title=None)
    for col in ("system", "hosts", "mode", "up", "uptime", "file"):
        table.add_column(col)
    for r in rows:
        table.add_row(*(Text(x) for x in (
            r["system"], ",".join(r["hosts"]), r["mode"],
            f"{r['components_up']}/{r['components']}", uptime(r["start_time"]), r["file"])))
    _wide(console()).print(table)


def _wide(out: Any) -> Any:
    """Off a terminal (a pipe, a file) tables get 160 columns, not rich's 80."""
    if not out.is_terminal:
        out.width = 160
    return out


def _print_status(system: str, states: dict[str, dict[str, Any]], fmt: OutputFormat) -> None:
    if fmt is OutputFormat.json:
        print(json.dumps({"system": system, "hosts": states}, indent=2, default=str),
              flush=True)
        return
    s = _summary(system, states)
    out = _wide(console())
    out.print(Text(f"system {system}: mode {s['mode']}, hosts {', '.join(s['hosts'])}, "
                   f"up {uptime(s['start_time'])}, {s['components_up']}/{s['components']} "
                   f"active" + (f", file {s['file']}" if s["file"] else "")))
    out.print(status_table(states))


def status(
    system: SystemArg = None,
    fmt: Format = OutputFormat.text,
    watch: Annotated[bool, typer.Option("--watch", "-w",
                                        help="keep showing it as it changes (Ctrl-C ends)")
                     ] = False,
    timeout: Timeout = 5.0,
) -> None:
    """Show the component table of a running system."""
    with system_session(system, timeout) as (client, name):
        states = client.state(name, timeout)
        if not watch:
            _print_status(name, states, fmt)
            return
        last: Any = None
        while True:
            try:
                states = client.state(name, timeout)
            except Exception:  # noqa: BLE001 - it went away
                print(f"{name}: no longer running", flush=True)
                return
            key = [(c["name"], c["lifecycle_state"], c["health"], c["restarts"], c["phase"])
                   for st in states.values() for c in st["components"]]
            if key != last:
                last = key
                _print_status(name, states, fmt)
            time.sleep(0.25)


def _emit_firing(f: dict[str, Any], fmt: OutputFormat) -> None:
    if fmt is OutputFormat.json:
        print(json.dumps(f, sort_keys=True, default=str), flush=True)
    else:
        print(firing_line(f), flush=True)


def events(
    system: SystemArg = None,
    last: Annotated[int, typer.Option("--last", "-n", min=0, max=200,
                                      help="show the last N firings (0: all kept)")] = 20,
    event: Annotated[str | None, typer.Option("--event", "-e",
                                              help="only this event")] = None,
    follow: Annotated[bool, follow_option("then print new firings as they come")] = False,
    fmt: Format = OutputFormat.text,
    timeout: Timeout = 5.0,
) -> None:
    """Show the firings of a running system (values and action outcomes)."""
    with system_session(system, timeout) as (client, name):
        seen: set[tuple[Any, ...]] = set()
        lock = threading.Lock()
        buffered: list[dict[str, Any]] = []
        ready = threading.Event()

        def on_new(f: dict[str, Any]) -> None:
            if event and f.get("event") != event:
                return
            key = (f.get("time"), f.get("event"), f.get("owner"))
            with lock:
                if key in seen:
                    return
                seen.add(key)
                if not ready.is_set():
                    buffered.append(f)
                    return
            _emit_firing(f, fmt)

        if follow:
            sub = client.follow_events(name, on_new)
            client.wait_matched(sub, timeout)
        kept = client.history(name, last, event or "", timeout)
        if fmt is OutputFormat.json and not follow:
            print(json.dumps(kept, indent=2, sort_keys=True, default=str))
            return
        with lock:
            for f in kept:
                seen.add((f.get("time"), f.get("event"), f.get("owner")))
        for f in kept:
            _emit_firing(f, fmt)
        if not follow:
            if not kept and fmt is OutputFormat.text:
                print(f"{name}: no firing yet" + (f" of {event}" if event else ""))
            return
        with lock:
            ready.set()
            late = [f for f in buffered if (f.get("time"), f.get("event"), f.get("owner"))
                    not in {(k.get("time"), k.get("event"), k.get("owner")) for k in kept}]
        for f in late:
            _emit_firing(f, fmt)
        _follow_until_gone(client, name, timeout)


def _follow_until_gone(client: Any, name: str, timeout: float) -> None:
    """Block (Ctrl-C ends) until the system stops answering."""
    while True:
        time.sleep(0.5)
        try:
            client.state(name, timeout)
        except Exception:  # noqa: BLE001 - it went away
            print(f"{name}: no longer running", file=sys.stderr, flush=True)
            return


def _node_filter(name: str, states: dict[str, dict[str, Any]], component: str | None
                 ) -> Any:
    comps = {c["name"] for st in states.values() for c in st["components"]}
    if component is not None and component not in comps:
        from sugarcoat.cli._output import EXIT_USAGE, fail

        from sugarcoat.control.names import did_you_mean

        fail(f"no component {component!r} in system {name!r}"
             + did_you_mean(component, comps), code=EXIT_USAGE)

    # a node in a namespace logs as ns.name (/front/battery: front.battery)
    loggers = {c["name"]: c["node"].strip("/").replace("/", ".")
               for st in states.values() for c in st["components"] if c.get("node")}

    def wanted(logger: str) -> bool:
        parts = logger.split(".")
        if component is not None:
            own = loggers.get(component)
            return component in parts or (own is not None and logger == own)
        return bool(comps.intersection(parts)) or logger in loggers.values() or \
            logger.startswith(f"{name}_")

    return wanted


def logs(
    system: SystemArg = None,
    component: Annotated[str | None, typer.Argument(
        help="only this component's lines", metavar="COMPONENT", show_default=False)] = None,
    follow: Annotated[bool, follow_option("keep printing new lines")] = False,
    fmt: Format = OutputFormat.text,
    timeout: Timeout = 5.0,
) -> None:
    """Show the log lines of a running system's nodes (from /rosout)."""
    with system_session(system, timeout) as (client, name):
        states = client.state(name, timeout)
        wanted = _node_filter(name, states, component)
        lines: list[dict[str, Any]] = []
        lock = threading.Lock()
        live = threading.Event()

        def on_log(line: dict[str, Any]) -> None:
            if not wanted(line["name"]):
                return
            with lock:
                if not live.is_set():
                    lines.append(line)
                    return
            _emit_log(line, fmt)

        client.follow_logs(on_log)
        comps = {c["name"] for st in states.values() for c in st["components"]}
        client.wait_publishers("/rosout", {component} if component else comps, timeout)
        time.sleep(0.5)  # the lines ROS keeps (transient-local) arrive right after matching
        with lock:
            backlog = sorted(lines, key=lambda d: d["time"])
            live.set()
        for line in backlog:
            _emit_log(line, fmt)
        if follow:
            _follow_until_gone(client, name, timeout)


def _emit_log(line: dict[str, Any], fmt: OutputFormat) -> None:
    if fmt is OutputFormat.json:
        print(json.dumps(line, sort_keys=True), flush=True)
        return
    stamp = time.strftime("%H:%M:%S", time.localtime(line["time"]))
    level = _LEVELS.get(line["level"], str(line["level"]))
    print(f"{stamp} [{level}] [{line['name']}] {line['msg']}", flush=True)


def register(app: typer.Typer) -> None:
    """Add the verbs to the app."""
    app.command("ls")(ls)
    app.command("status")(status)
    app.command("events")(events)
    app.command("logs")(logs)
