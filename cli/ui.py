"""``sugar ui [--bind HOST:PORT] [--token T] [--system NAME]``: the web dashboard.

Serves the page and its JSON API (``/api/``, OpenAPI at ``/docs``) for every system running
on the ROS domain (or only ``--system`` ones) until Ctrl-C. The default address is
127.0.0.1:8765 (this machine only). Any other address needs a token: ``--token``, or one
generated and printed at start; commands without it are refused (the page is read-only).

``sugar run FILE --ui`` runs this verb in a child process (:func:`spawn_dashboard`), so
the dashboard's work (JSON, WebSocket, topic sampling) never competes with the system for
its process' GIL; the child ends with ``sugar run`` (and by ``PR_SET_PDEATHSIG`` if
``sugar run`` is killed). A token travels in the environment (``SUGAR_UI_TOKEN``), never on
a command line.

Exit codes: 0 stopped by Ctrl-C/SIGTERM, 1 could not serve (port taken), 2 usage error.
"""

from __future__ import annotations

from typing import Annotated, Any

import typer
from sugarcoat.cli._output import EXIT_OK, EXIT_USAGE, exit_with, fail

__all__ = ["ui", "register", "start_dashboard", "spawn_dashboard", "stop_dashboard"]

#: the environment variable that carries the token to a dashboard process
TOKEN_ENV = "SUGAR_UI_TOKEN"
#: seconds a stopping dashboard may take to close before the process just exits
CLOSE_TIMEOUT_S = 8.0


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


def spawn_dashboard(bind: str, token: str | None, system: str) -> Any:
    """``sugar ui --system SYSTEM`` in a child process (its ``Popen``); it prints its
    address. A bad address exits 2 here, before anything starts."""
    import os
    import subprocess
    import sys

    from sugarcoat.ui.server import UiAddressError, parse_bind, resolve_token

    try:
        host, _port = parse_bind(bind)
    except UiAddressError as exc:
        fail(exc.message, exc.hint, code=EXIT_USAGE)
    token, generated = resolve_token(host, token)
    env = dict(os.environ)
    env.pop(TOKEN_ENV, None)
    if token:
        env[TOKEN_ENV] = token
    argv = [sys.executable, "-m", "sugarcoat.cli.app", "ui", "--bind", bind, "--system",
            system, "--parent-pid", str(os.getpid())]
    proc = subprocess.Popen(argv, env=env)  # noqa: S603 - argv list, no shell
    if generated:
        print(f"dashboard: commands need the token {token} (generated; read-only without it)",
              flush=True)
    return proc


def stop_dashboard(proc: Any) -> None:
    """End a dashboard process (SIGTERM, then SIGKILL after 10 s)."""
    import subprocess

    if proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=5)


def ui(
    bind: Annotated[str, typer.Option(
        "--bind", help="HOST:PORT to serve on (non-loopback needs a token)")] = "127.0.0.1:8765",
    token: Annotated[str | None, typer.Option(
        "--token", envvar=TOKEN_ENV, show_envvar=False,
        help="required on every command request (generated when binding beyond "
             "loopback without one; also read from $SUGAR_UI_TOKEN)")] = None,
    system: Annotated[list[str] | None, typer.Option(
        "--system", help="serve only this system (repeatable)", metavar="NAME")] = None,
    parent_pid: Annotated[int | None, typer.Option("--parent-pid", hidden=True)] = None,
) -> None:
    """Serve a web dashboard of the running systems on this ROS domain."""
    import os
    import signal
    import sys
    import threading

    if parent_pid is not None:  # started by sugar run --ui: end with it
        from sugarcoat.launch.executable import set_parent_death_signal

        set_parent_death_signal(signal.SIGTERM)
        if os.getppid() != parent_pid:
            exit_with(EXIT_OK)

    dash = start_dashboard(bind, token, system or None)
    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    stop.wait()
    # the dashboard holds no state and no children: a close stuck in DDS or in an open
    # connection must not keep the process alive (bounded, like sugar run's second Ctrl-C)
    closer = threading.Thread(target=dash.close, name="sugar-ui-close", daemon=True)
    closer.start()
    closer.join(CLOSE_TIMEOUT_S)
    if closer.is_alive():
        print(f"dashboard: not closed after {CLOSE_TIMEOUT_S:g} s, exiting", file=sys.stderr)
        sys.stderr.flush()
        os._exit(EXIT_OK)
    exit_with(EXIT_OK)


def register(app: typer.Typer) -> None:
    """Add the verb to the app."""
    app.command("ui")(ui)
