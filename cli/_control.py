"""Shared parts of the control-plane verbs: options, the client, exit codes, rendering.

Exit codes: 0 ok, 1 the system refused or the command failed, 2 usage error or no such
system (none answered within ``--timeout``).
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Callable, Iterator
from typing import Annotated, Any, TypeVar

import typer
from rich.table import Table
from rich.text import Text
from sugarcoat.cli._output import EXIT_INVALID, EXIT_USAGE, fail, keep_stdout_clean

__all__ = [
    "Timeout",
    "SystemArg",
    "client_session",
    "follow_option",
    "pick_system",
    "system_session",
    "status_table",
    "uptime",
    "firing_line",
]

T = TypeVar("T")

Timeout = Annotated[float, typer.Option(
    "--timeout", min=0.1, max=3600.0,
    help="seconds to find the system on the ROS domain (DDS discovery)")]
SystemArg = Annotated[str | None, typer.Argument(
    help="the system's name (may be left out when only one runs)", metavar="SYSTEM",
    show_default=False)]


@contextlib.contextmanager
def client_session() -> Iterator[Any]:
    """A :class:`ControlClient`; control errors become messages and exit codes.

    ROS runs in this process from here: the middleware's writes to stdout go to stderr
    (:func:`~sugarcoat.cli._output.keep_stdout_clean`)."""
    from sugarcoat.control.client import ControlClient
    from sugarcoat.errors import ControlError, NoSuchSystemError

    keep_stdout_clean()
    client = ControlClient()
    try:
        yield client
    except NoSuchSystemError as exc:
        client.close()
        fail(exc.message, exc.hint, code=EXIT_USAGE)
    except ControlError as exc:
        client.close()
        fail(exc.message, exc.hint, code=EXIT_INVALID)
    except KeyboardInterrupt:
        client.close()
        raise typer.Exit(0) from None
    finally:
        client.close()


def pick_system(client: Any, system: str | None, timeout: float) -> str:
    """``system``, or the one system running when it is left out (else exit 2)."""
    if system:
        from sugarcoat.control.names import ros_token

        if ros_token(system) != system:
            fail(f"{system!r} is not a system name (letters, digits and _)", code=EXIT_USAGE)
        return system
    found = client.systems(timeout)
    if len(found) == 1:
        return next(iter(found))
    if not found:
        fail(f"no running system on this ROS domain within {timeout:g} s", code=EXIT_USAGE)
    fail(f"{len(found)} systems run: {', '.join(sorted(found))}; name one",
         code=EXIT_USAGE)


@contextlib.contextmanager
def system_session(system: str | None, timeout: float) -> Iterator[tuple[Any, str]]:
    """``(client, system name)`` of a verb on one running system (:func:`client_session`
    and :func:`pick_system`)."""
    with client_session() as client:
        yield client, pick_system(client, system, timeout)


def follow_option(help_text: str) -> Any:
    """The ``--follow/-F`` option of a verb that can keep printing (Ctrl-C ends)."""
    return typer.Option("--follow", "-F", help=help_text)


def uptime(start: float, now: float | None = None) -> str:
    """``1h02m``, ``3m05s`` or ``12s``."""
    secs = max(0, int((now or time.time()) - start))
    h, rest = divmod(secs, 3600)
    m, s = divmod(rest, 60)
    return f"{h}h{m:02d}m" if h else (f"{m}m{s:02d}s" if m else f"{s}s")


def rows_of(states: dict[str, dict[str, Any]]) -> list[dict[str, Any]]:
    """The component rows of every host part, in host then component order."""
    return [c for host in sorted(states) for c in states[host]["components"]]


def status_table(states: dict[str, dict[str, Any]], title: str = "components") -> Table:
    """The component table (as ``sugar run``'s live table shows it); no markup."""
    table = Table(title=title, title_justify="left")
    multi = len(states) > 1 or len({c.get("host") for c in rows_of(states)}) > 1
    # the node column when a node is not named as its component (an included front_battery
    # is /front/battery)
    nodes = any(c.get("node") and c["node"].rsplit("/", 1)[-1] != c["name"]
                for c in rows_of(states))
    cols = ["component", *(["node"] if nodes else []), *(["host"] if multi else []), "state",
            "health", "restarts", "pid", "phase", "heartbeat", "message"]
    for col in cols:
        table.add_column(col)
    for c in rows_of(states):
        age = c.get("heartbeat_age")
        cells = [c["name"], *([c.get("node") or "-"] if nodes else []),
                 *([c["host"]] if multi else []), c["lifecycle_state"],
                 c["health"], str(c["restarts"]), str(c["pid"] or "-"), c["phase"],
                 "-" if age is None else f"{age:.1f}s", c.get("health_message") or ""]
        table.add_row(*(Text(str(x)) for x in cells))
    return table


def firing_line(f: dict[str, Any]) -> str:
    """``HH:MM:SS event fired: {values} -> action:ok, ...`` (short floats)."""
    from sugarcoat.control.records import short_text

    stamp = time.strftime("%H:%M:%S", time.localtime(f.get("time") or 0.0))
    outcomes = ", ".join(f"{a.get('action')}:{'ok' if a.get('ok') else 'error'}"
                         for a in f.get("actions", []))
    return f"{stamp} {f.get('event')} fired: {short_text(f.get('values', {}), 120)} -> " \
           f"{outcomes or '(no actions)'}"


def retry_until(fn: Callable[[], T], ok: Callable[[T], bool], timeout: float) -> T:
    """Call ``fn`` until ``ok(result)`` or ``timeout``; the last result."""
    deadline = time.monotonic() + timeout
    while True:
        result = fn()
        if ok(result) or time.monotonic() >= deadline:
            return result
        time.sleep(0.1)
