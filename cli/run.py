"""``sugar run FILE [NAME:=VALUE...]``: validate, plan, bring the system up, supervise, shut down.

``NAME:=VALUE`` items set the file's arguments (``--show-args`` lists them and exits).

Options: ``--mode threads|processes`` (default: the file's ``launch.mode``), ``--only NAMES``
(a comma-separated subset; their ``depends_on`` come too), ``--dry-run`` (print the resolved
plan: activation waves, processes, events and their owners; starts nothing), ``--trace FILE``
(JSON lines of event firings), ``--duration S`` (stop after S seconds), ``--live/--no-live``
(the rich status table; default on a terminal).

Exit codes: 0 clean shutdown (Ctrl-C, SIGTERM or ``--duration``), 1 the file is invalid,
bring-up failed (the message names the component and the state it was stuck in) or a
component was given up (the last line names it), 2 usage error (e.g. ``--only`` naming no
component) or unreadable file. A second Ctrl-C escalates; it never hangs.
"""

from __future__ import annotations

import enum
import json
import os
import sys
import time
from typing import Annotated, Any

import typer
from sugarcoat.cli._args import AssignmentsArg
from sugarcoat.cli._output import (
    EXIT_INVALID,
    EXIT_OK,
    EXIT_USAGE,
    MAX_CELL_CHARS,
    OWN_PROCESS,
    OutputFormat,
    clip,
    exit_with,
    fail,
    plain,
    print_diagnostics,
    print_error,
)

__all__ = ["run", "register"]


class Mode(enum.StrEnum):
    """``--mode``."""

    threads = "threads"
    processes = "processes"


def _load(file: str, assignments: list[str]) -> Any:
    from sugarcoat.cli._args import parse_items, validate_with_args

    from sugarcoat.system.diagnostics import has_errors

    result = validate_with_args(file, parse_items(assignments))
    if has_errors(result.diagnostics):
        print_diagnostics(result.diagnostics, OutputFormat.text, stream=sys.stderr)
        fail(f"{file}: invalid system file, nothing started")
    if result.diagnostics:
        print_diagnostics(result.diagnostics, OutputFormat.text, stream=sys.stderr)
    return result.model


def _check_trace(trace: str, file: str) -> None:
    """``--trace`` never appends to the system file (or to anything that is not a file)."""
    import os

    if trace == "":
        fail("--trace needs a file name", code=EXIT_USAGE)
    try:
        same = os.path.exists(trace) and os.path.samefile(trace, file)
    except OSError:
        same = False
    if same:
        fail(f"--trace {trace} is the system file: refusing to write the trace into it",
             "give another file, e.g. --trace trace.jsonl", code=EXIT_USAGE)
    if os.path.isdir(trace):
        fail(f"--trace {trace} is a directory", code=EXIT_USAGE)


def _print_plan(plan: Any, as_json: bool) -> None:
    if as_json:
        print(json.dumps(plan.to_dict(), indent=2))
        return
    from rich.console import Console
    from rich.text import Text

    out = Console(file=sys.stdout, soft_wrap=True, highlight=False)
    head = Text("system ")
    head.append(plan.system, style="bold")
    head.append(f": mode {plan.mode}, namespace {plan.namespace or '/'}, activation timeout "
                f"{plan.activation_timeout:g} s")
    out.print(head)
    if plan.hosts:
        _table(out, "hosts", ("host", "main", "components", "this share"),
               [(h, "yes" if h == plan.main_host else "-", ", ".join(comps) or "-",
                 "yes" if h == plan.host or plan.host is None else "-")
                for h, comps in plan.hosts.items()])
        if plan.remote_depends_on:
            out.print(plain("waits for (ACTIVE on another host): " + "; ".join(
                f"{n} -> {', '.join(d)}" for n, d in plan.remote_depends_on.items())))
        if not plan.runs_system_events:
            out.print(plain(f"the Monitor and the system's events run on host "
                            f"{plan.main_host}"))
    by_name = {c.name: c for c in plan.components}
    where = "own process" if plan.mode == "processes" else "launcher process"
    rows = [(str(i), name, by_name[name].type, ", ".join(by_name[name].depends_on) or "-",
             where, ", ".join(by_name[name].hosted_events) or "-")
            for i, wave in enumerate(plan.waves, start=1) for name in wave]
    _table(out, "components, in activation order",
           ("wave", "component", "type", "depends on", "runs in", "hosts events"), rows)
    _table(out, "events", ("event", "when", "run by", "actions"),
           [(e.name, e.when, e.owner, ", ".join(e.actions)) for e in plan.events])
    if plan.skipped_events:
        why = "they run on another host, or act on components left out" if plan.hosts \
            else "they act on components left out"
        out.print(plain(f"not started ({why}): "
                        f"{', '.join(plan.skipped_events)}"))


#: above this many rows a table prints as plain columns (rich takes ~0.5 ms a row)
_RICH_ROWS = 500


def _table(out: Any, title: str, columns: tuple[str, ...], rows: list[tuple[str, ...]]
           ) -> None:
    """A rich table of plain text cells (never markup); a big one as aligned columns, so a
    20,000-component plan prints in well under a second."""
    if len(rows) > _RICH_ROWS:
        widths = [max([len(c), *(len(r[k]) for r in rows)]) for k, c in enumerate(columns)]
        lines = [title, "  ".join(c.ljust(w) for c, w in zip(columns, widths, strict=True))]
        lines.extend("  ".join(v.ljust(w) for v, w in zip(r, widths, strict=True)).rstrip()
                     for r in rows)
        sys.stdout.write("\n".join(lines) + "\n")
        return
    from rich.table import Table

    table = Table(title=title, title_justify="left")
    for col in columns:
        table.add_column(col)
    for row in rows:
        table.add_row(*map(plain, row))
    out.print(table)


class _Display:
    """The live status table (rich) or, off a terminal, one line per change.

    On a terminal every other output (ROS logs, the component processes) is captured and
    printed above the table (:class:`~sugarcoat.cli.console.TerminalCapture`). Firings come
    from the launcher's control plane, so events hosted in component processes show too.
    """

    def __init__(self, launcher: Any, live: bool) -> None:
        self.launcher = launcher
        self.live_enabled = live
        self._live: Any = None
        self._capture: Any = None
        self._control: Any = None
        self._last: dict[str, tuple[Any, ...]] = {}
        self._seen_firings = 0

    def __enter__(self) -> _Display:
        if self.live_enabled:
            from rich.console import Console
            from rich.live import Live
            from rich.text import Text
            from sugarcoat.cli.console import TerminalCapture

            self._capture = TerminalCapture().__enter__()
            term = Console(file=self._capture.terminal, highlight=False)
            self._live = Live(self._render(), console=term, refresh_per_second=4,
                              transient=False, redirect_stdout=False, redirect_stderr=False)
            self._live.__enter__()
            live = self._live
            self._capture.set_sink(lambda line: live.console.print(Text.from_ansi(line)))
        return self

    def __exit__(self, *exc: object) -> None:
        if self._live is not None:
            self._live.update(self._render())
            if self._capture is not None:
                self._capture.__exit__(None, None, None)  # prints what is left, above
            self._live.__exit__(None, None, None)

    def _firings(self, last: int) -> tuple[int, list[dict[str, Any]]]:
        """(firings so far, the last ``last`` as dicts)."""
        control = getattr(self.launcher, "control", None) or self._control
        self._control = control  # kept: its history outlives the run, for the last table
        if control is not None:
            return control.total, control.firings(last=last)
        from sugarcoat.core.trace import TraceRecorder

        shared = TraceRecorder.shared()
        return shared.total, [r.to_dict() for r in shared.records()[-last:]]

    def _render(self) -> Any:
        from rich.console import Group
        from rich.table import Table
        from rich.text import Text

        table = Table(title="components", title_justify="left")
        for col in ("component", "state", "health", "restarts", "pid", "phase"):
            table.add_column(col)
        for name, info in self.launcher.status().items():
            table.add_row(*(Text(str(x)) for x in (
                name, info.lifecycle_state, info.health, info.restarts, info.pid or "-",
                clip(str(info.phase)))))
        fired = Table(title="recent event firings", title_justify="left")
        for col in ("time", "event", "values", "actions"):
            fired.add_column(col)
        for rec in self._firings(8)[1]:
            fired.add_row(*(Text(x) for x in (
                time.strftime("%H:%M:%S", time.localtime(rec.get("time") or 0.0)),
                clip(str(rec.get("event"))), _short(rec.get("values", {})), _outcomes(rec))))
        return Group(table, fired)

    def tick(self) -> None:
        if self._live is not None:
            self._live.update(self._render())
            return
        for name, info in self.launcher.status().items():
            row = (info.lifecycle_state, info.health, info.restarts, info.phase)
            if self._last.get(name) != row:
                self._last[name] = row
                print(f"[status] {name}: {info.lifecycle_state}, {info.health}, "
                      f"restarts {info.restarts}, {info.phase}", flush=True)
        total, shown = self._firings(_MAX_EVENT_LINES)
        new = total - self._seen_firings
        self._seen_firings = total
        if new <= 0:
            return
        shown = shown[-min(new, _MAX_EVENT_LINES):]
        for rec in shown:
            print(f"[event] {clip(str(rec.get('event')))} fired: "
                  f"{_short(rec.get('values', {}))} -> "
                  f"{_outcomes(rec)}", flush=True)
        if new > len(shown):
            print(f"[event] ... and {new - len(shown)} more firings (see --trace)", flush=True)


#: event lines printed per tick off a terminal; the rest are counted (the trace has all)
_MAX_EVENT_LINES = 20


def _cut(value: Any, depth: int = 0) -> Any:
    """``value`` with long strings, long lists and deep nesting cut before rendering (a
    20 MB string is never serialised whole), each cut marked with the original size."""
    if isinstance(value, str | bytes):
        if len(value) > MAX_CELL_CHARS:
            return f"{value[:MAX_CELL_CHARS]!s}...<cut, {len(value)} chars>"
        return value if isinstance(value, str) else repr(value)
    if depth >= 4 and isinstance(value, dict | list | tuple):
        return f"<cut, {len(value)} items>"
    if isinstance(value, dict):
        items = list(value.items())
        out = {str(k)[:MAX_CELL_CHARS]: _cut(v, depth + 1) for k, v in items[:_MAX_ITEMS]}
        if len(items) > _MAX_ITEMS:
            out["..."] = f"<cut, {len(items)} keys>"
        return out
    if isinstance(value, list | tuple):
        out_list = [_cut(v, depth + 1) for v in value[:_MAX_ITEMS]]
        if len(value) > _MAX_ITEMS:
            out_list.append(f"<cut, {len(value)} items>")
        return out_list
    return value


#: items of a list or map shown in a value
_MAX_ITEMS = 8


def _short(values: Any) -> str:
    """A value as one short line: long strings and lists are cut (with a marker and the
    original size) before it is serialised, and the line is cut to 60 characters."""
    from sugarcoat.core.formatting import short_value

    try:
        text = json.dumps(short_value(_cut(values)), default=str, sort_keys=True)
    except (TypeError, ValueError):  # keys of mixed types, an int past 4300 digits
        text = repr(type(values))
    return clip(text)


def _outcomes(rec: dict[str, Any]) -> str:
    return clip(", ".join(f"{o.get('action')}:{'ok' if o.get('ok') else 'error'}"
                          for o in rec.get("actions", [])), 4 * MAX_CELL_CHARS)


def run(
    ctx: typer.Context,
    file: Annotated[str, typer.Argument(help="the system file (.yaml, .yml, .toml)",
                                        metavar="FILE", show_default=False)],
    assignments: AssignmentsArg = None,
    mode: Annotated[Mode | None, typer.Option(
        "--mode", help="threads | processes (default: the file's launch.mode)")] = None,
    only: Annotated[str | None, typer.Option(
        "--only", help="comma-separated components to start (with their depends_on)",
        metavar="NAMES")] = None,
    host: Annotated[str | None, typer.Option(
        "--host", help="start this host's share of a file with hosts:",
        metavar="NAME")] = None,
    dry_run: Annotated[bool, typer.Option(
        "--dry-run", help="print the resolved plan; start nothing")] = False,
    trace: Annotated[str | None, typer.Option(
        "--trace", help="write event firings as JSON lines to FILE", metavar="FILE")] = None,
    duration: Annotated[float | None, typer.Option(
        "--duration", help="stop after this many seconds", min=0.0)] = None,
    live: Annotated[bool | None, typer.Option(
        "--live/--no-live", help="live status table (default: on a terminal)")] = None,
    fmt: Annotated[OutputFormat, typer.Option(
        "--format", "-f", help="--dry-run output: text or json")] = OutputFormat.text,
    show: Annotated[bool, typer.Option(
        "--show-args", help="list the file's arguments (type, default, description)")] = False,
    ui: Annotated[bool, typer.Option(
        "--ui", help="serve the web dashboard of this system (see --ui-bind)")] = False,
    ui_bind: Annotated[str, typer.Option(
        "--ui-bind", help="the dashboard's HOST:PORT (non-loopback needs a token)",
        metavar="ADDR")] = "127.0.0.1:8765",
    ui_token: Annotated[str | None, typer.Option(
        "--ui-token", help="token the dashboard's commands need (generated beyond "
                           "loopback)")] = None,
) -> None:
    """Bring a system up as managed lifecycle nodes; Ctrl-C ends it cleanly."""
    from sugarcoat.errors import ActivationTimeoutError, SugarcoatError
    from sugarcoat.system.build import build_launcher, make_plan

    if show:
        from sugarcoat.cli._args import show_args

        show_args([file])
    model = _load(file, assignments or [])
    names = _only_names(only, model)
    _check_host(model, host)
    try:
        if dry_run:
            _print_plan(make_plan(model, mode.value if mode else None, names, host=host),
                        fmt is OutputFormat.json)
            exit_with(EXIT_OK)
        if trace:
            _check_trace(trace, file)
            try:
                open(trace, "a").close()
            except OSError as exc:
                fail(f"cannot write trace file {trace}: {exc.strerror or exc}",
                     code=EXIT_USAGE)
        if isinstance(ctx.obj, dict) and ctx.obj.get(OWN_PROCESS):
            _adopt_transport(model)
        built = build_launcher(model, mode=mode.value if mode else None, only=names,
                               host=host, trace_file=trace, launcher_kwargs={
                                   "system_file": os.path.abspath(file), "exclusive": True})
    except SugarcoatError as exc:
        fail(exc.message, exc.hint)
    launcher = built.launcher
    show_live = sys.stdout.isatty() if live is None else live
    display = _Display(launcher, show_live)
    dash: Any = None
    if ui:
        from sugarcoat.cli.ui import spawn_dashboard

        from sugarcoat.ui.server import UiAddressError, parse_bind

        try:
            parse_bind(ui_bind)
        except UiAddressError as exc:
            fail(exc.message, exc.hint, code=EXIT_USAGE)
    try:
        with display:
            if ui:  # inside the display: its lines print above the live table
                dash = spawn_dashboard(ui_bind, ui_token, model.name)
            result = launcher.bringup(duration=duration, on_tick=display.tick)
    except ActivationTimeoutError as exc:
        print_error(f"bring-up failed: {exc.message}", exc.hint)
        exit_with(EXIT_INVALID)
    except SugarcoatError as exc:
        print_error(f"bring-up failed: {exc.message}", exc.hint)
        exit_with(EXIT_INVALID)
    finally:
        if dash is not None:
            from sugarcoat.cli.ui import stop_dashboard

            stop_dashboard(dash)
    if result.gave_up:
        print(f"gave up: {', '.join(result.gave_up)}", file=sys.stderr)
        print(f"{model.name}: stopped ({result.reason}); gave up: "
              f"{', '.join(result.gave_up)}", flush=True)
        exit_with(EXIT_INVALID)
    print(f"{model.name}: stopped ({result.reason})", flush=True)
    exit_with(EXIT_OK if result.exit_code == 0 else EXIT_INVALID)


def _adopt_transport(model: Any) -> None:
    """This process is the launcher's own: give it the transport of its children (see
    :func:`sugarcoat.launch.transport.adopt`: the children and the control clients find it
    within :data:`~sugarcoat.launch.transport.ANNOUNCE` s instead of Fast DDS's 3 s)."""
    from sugarcoat.launch.transport import adopt, is_large_topic

    topics = [*model.topics.values(),
              *(t for c in model.components.values() for t in (*c.inputs, *c.outputs))]
    adopt(model.launch.transport, large=any(map(is_large_topic, topics)))


def _only_names(only: str | None, model: Any) -> list[str] | None:
    """``--only`` as a list; an unknown name is a usage error (exit 2) with a did-you-mean."""
    if not only:
        return None
    import difflib

    names = [n.strip() for n in only.split(",") if n.strip()]
    known = list(model.components)
    unknown = [n for n in names if n not in model.components]
    if not unknown:
        return names
    hints = []
    for n in unknown:
        close = difflib.get_close_matches(n, known, n=1)
        if close:
            hints.append(f"did you mean {close[0]!r} for {n!r}?")
    hints.append(f"components of the system file: {', '.join(known) or '(none)'}")
    fail(f"--only names unknown component(s): {', '.join(unknown)}", " ".join(hints),
         code=EXIT_USAGE)


def _check_host(model: Any, host: str | None) -> None:
    """``--host`` on a file without hosts, or naming an unknown host: usage error (exit 2)."""
    from sugarcoat.errors import SugarcoatError
    from sugarcoat.system.build import check_host

    try:
        check_host(model, host)
    except SugarcoatError as exc:
        fail(exc.message, exc.hint, code=EXIT_USAGE)


def register(app: typer.Typer) -> None:
    """Add the verb to the app."""
    app.command("run")(run)
