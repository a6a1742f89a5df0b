"""``sugar ui [--bind HOST:PORT] [--token T] [--system NAME]``: the web dashboard.

Serves the page and its JSON API (``/api/``, OpenAPI at ``/docs``) for every system running
on the ROS domain (or only ``--system`` ones) until Ctrl-C. The default address is
127.0.0.1:8765 (this machine only). Any other address needs a token: ``--token``, or one
generated and printed at start; commands without it are refused (the page is read-only).

Exit codes: 0 stopped by Ctrl-C/SIGTERM, 1 could not serve (port taken), 2 usage error.
"""

from __future__ import annotations

from typing import Annotated

import typer
from sugarcoat.cli._output import EXIT_OK, EXIT_USAGE, exit_with, fail

__all__ = ["ui", "register", "start_dashboard"]


def start_dashboard(bind: str, token: str | None, systems: list[str] | None) -> object:
    """A started :class:`~sugarcoat.ui.server.Dashboard` (its address printed); exits 2
    on a bad address and 1 when it cannot listen."""
    from sugarcoat.errors import SugarcoatError
    from sugarcoat.ui.server import Dashboard, UiAddressError, parse_bind, resolve_token

    try:
        host, port = parse_bind(bind)
    except UiAddressError as exc:
        fail(exc.message, exc.hint, code=EXIT_USAGE)
    token, generated = resolve_token(host, token)
    try:
        dash = Dashboard(host, port, token, systems).start()
    except SugarcoatError as exc:
        fail(exc.message, exc.hint)
    print(f"dashboard: {dash.url}", flush=True)
    if generated:
        print(f"dashboard: commands need the token {token} (generated; read-only without it)",
              flush=True)
    return dash


def ui(
    bind: Annotated[str, typer.Option(
        "--bind", help="HOST:PORT to serve on (non-loopback needs a token)")] = "127.0.0.1:8765",
    token: Annotated[str | None, typer.Option(
        "--token", help="required on every command request (generated when binding "
                        "beyond loopback without one)")] = None,
    system: Annotated[list[str] | None, typer.Option(
        "--system", help="serve only this system (repeatable)", metavar="NAME")] = None,
) -> None:
    """Serve a web dashboard of the running systems on this ROS domain."""
    import signal
    import threading

    dash = start_dashboard(bind, token, system or None)
    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    try:
        while not stop.wait(0.5):
            pass
    except KeyboardInterrupt:
        pass
    finally:
        dash.close()  # type: ignore[attr-defined]
    exit_with(EXIT_OK)


def register(app: typer.Typer) -> None:
    """Add the verb to the app."""
    app.command("ui")(ui)
