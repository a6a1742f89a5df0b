"""``sugar test SCENARIO... [--live] [--format text|junit|json] [-o FILE]``: run scenarios.

A SCENARIO is a ``*.scenario.yaml`` file or a directory (searched for them recursively).
Offline (default): the system's own events and actions on a virtual clock, nothing
started. ``--live``: the system is brought up as ``sugar run`` does and the steps are
published over DDS in real time. One line per scenario (pass/fail, time) and a diff for
each failure. Exit 0 all passed, 1 a scenario failed, 2 usage error or an invalid or
unreadable scenario (located errors, as ``sugar validate`` prints them).
"""

from __future__ import annotations

import enum
import sys
from pathlib import Path
from typing import Annotated

import typer
from sugarcoat.cli._output import (
    EXIT_INVALID,
    EXIT_OK,
    EXIT_USAGE,
    exit_with,
    keep_stdout_clean,
    print_error,
    write_output,
)

__all__ = ["register", "test"]

PATTERNS = ("*.scenario.yaml", "*.scenario.yml")


class ReportFormat(enum.StrEnum):
    """``--format`` of ``sugar test``."""

    text = "text"
    junit = "junit"
    json = "json"


def _expand(paths: list[str]) -> list[str]:
    out: list[str] = []
    for p in paths:
        path = Path(p)
        if path.is_dir():
            found = sorted({str(f) for pat in PATTERNS for f in path.rglob(pat)})
            if not found:
                print_error(f"no *.scenario.yaml file under {p}")
            out.extend(found)
        else:
            out.append(p)
    return out


def test(
    scenarios: Annotated[list[str], typer.Argument(
        help="scenario files or directories of *.scenario.yaml", metavar="SCENARIO",
        show_default=False)],
    system: Annotated[str | None, typer.Option(
        "--system", "-s", help="the system file (instead of the scenarios' system:)",
        metavar="FILE")] = None,
    live: Annotated[bool, typer.Option(
        "--live", help="run against the real system over DDS, in real time")] = False,
    fmt: Annotated[ReportFormat, typer.Option(
        "--format", "-f", help="text lines, JUnit XML or JSON")] = ReportFormat.text,
    output: Annotated[str | None, typer.Option(
        "--output", "-o", help="write the report to FILE (default: stdout)",
        metavar="FILE")] = None,
) -> None:
    """Run scenarios: prove what a system file's events do (offline, in seconds)."""
    from sugarcoat.scenario.load import load_scenario
    from sugarcoat.scenario.model import ScenarioError
    from sugarcoat.scenario.report import render_json, render_junit, render_text, summary_line
    from sugarcoat.scenario.runner import run_loaded
    from sugarcoat.system.diagnostics import render_text as render_diags
    from sugarcoat.system.load import UnreadableFileError

    code = EXIT_OK
    results = []
    invalid: list[tuple[str, str]] = []
    files = _expand(scenarios)
    if not files:
        exit_with(EXIT_USAGE)
    if live:
        keep_stdout_clean()  # ROS runs in this process: the middleware's stdout → stderr
    for name in files:
        try:
            loaded = load_scenario(name, system)
        except UnreadableFileError as exc:
            print_error(exc.message)
            invalid.append((name, exc.message))
            code = EXIT_USAGE
            continue
        except ScenarioError as exc:
            text = render_diags(exc.diagnostics) if exc.diagnostics else exc.message
            print(text, file=sys.stderr)
            print(f"{name}: {exc.message.split(':')[0]}", file=sys.stderr)
            invalid.append((name, text))
            code = EXIT_USAGE
            continue
        try:
            result = run_loaded(loaded, live=live)
        except ScenarioError as exc:  # cannot run this way (status steps --live)
            print_error(exc.message, exc.hint)
            invalid.append((name, exc.message))
            code = EXIT_USAGE
            continue
        except Exception as exc:  # noqa: BLE001 - a run that cannot start is a failure
            print_error(f"{name}: {type(exc).__name__}: {getattr(exc, 'message', exc)}")
            invalid.append((name, str(exc)))
            code = max(code, EXIT_INVALID)
            continue
        results.append(result)
        if not result.ok and code == EXIT_OK:
            code = EXIT_INVALID
        if fmt is not ReportFormat.text and output is None:
            continue
        if fmt is ReportFormat.text and output is None:
            print(summary_line(result) if result.ok else render_text([result]).rsplit(
                "\n", 1)[0], flush=True)
    if fmt is ReportFormat.junit:
        write_output(render_junit(results, invalid), output)
    elif fmt is ReportFormat.json:
        write_output(render_json(results, invalid), output)
    elif output is not None:
        write_output(render_text(results) + "\n", output)
    else:
        failed = sum(not r.ok for r in results)
        print(f"{len(results) - failed} passed, {failed} failed"
              + (f", {len(invalid)} invalid" if invalid else ""))
    exit_with(code)


def register(app: typer.Typer) -> None:
    """Add ``sugar test`` to ``app``."""
    app.command("test")(test)
