"""One component in its own OS process: ``python -m sugarcoat.launch.executable``.

Started by the launcher's supervisor with ``--description JSON`` (or ``@path`` to a JSON
file) and ``--parent-pid PID``. The process:

1. asks the kernel to SIGKILL it when its parent dies (``PR_SET_PDEATHSIG``) and then
   checks ``getppid()`` against ``--parent-pid`` (the parent may have died before prctl);
2. initialises rclpy without rclpy's signal handlers and installs its own: SIGTERM/SIGINT
   end the spin loop, the node is shut down (lifecycle ``shutdown``) and the process exits 0;
3. builds the component from its description and spins it with ``spin_once`` in an
   EventsExecutor (a SingleThreadedExecutor if the node uses guard conditions), so signals
   are always seen, until a signal, until the node reaches the
   ``finalized`` lifecycle state (the launcher's orderly shutdown), or until the parent dies.

With ``--autostart inactive|active`` (given by the supervisor to a *restarted* process)
the process configures (and activates) its component itself, in a thread beside the spin
loop (as threads mode drives transitions), then publishes its status at 20 Hz for
``ANNOUNCE_S`` so the launcher sees the new state on ``<node>/status`` at once: recovery
does not wait for the launcher's service calls to reach a participant that replaced a
SIGKILLed one (docs/performance.md, P4).

With ``--standby FD --parent-pid PID`` the process is a warm spare
(:mod:`sugarcoat.launch.spare`): it imports what every component needs, waits for the
launcher's go message on socket ``FD`` and then runs as the component that message names.

Exit codes: 0 clean end, 2 bad arguments/description, 3 the component could not be built,
4 the ``--autostart`` transitions failed.
"""

from __future__ import annotations

import argparse
import ctypes
import os
import signal
import sys
import threading
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from sugarcoat.core.rclpy_adapter import has_lifecycle, state_label_or

__all__ = ["exit_now", "main", "set_parent_death_signal", "load_description_text", "trace"]

PR_SET_PDEATHSIG = 1
EXIT_USAGE = 2
EXIT_BUILD = 3
EXIT_AUTOSTART = 4
#: seconds of fast status publishing after an autostart
ANNOUNCE_S = 2.0
#: seconds a finalized component keeps serving, so the reply to `shutdown` is delivered
FINALIZED_DRAIN_S = 0.3


def set_parent_death_signal(sig: int = signal.SIGKILL) -> bool:
    """``prctl(PR_SET_PDEATHSIG, sig)``; False where unsupported (not Linux)."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        return libc.prctl(PR_SET_PDEATHSIG, int(sig), 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False


def trace(event: str) -> None:
    """Append ``PID EVENT MONOTONIC`` to the file ``$SUGARCOAT_SPAWN_TRACE`` names, if
    any (the start-up steps of a component process, for ``bench/p4_recovery.py``)."""
    path = os.environ.get("SUGARCOAT_SPAWN_TRACE")
    if path:
        try:
            with open(path, "a", encoding="utf-8") as fh:
                fh.write(f"{os.getpid()} {event} {time.monotonic():.6f}\n")
        except OSError:
            pass


def load_description_text(value: str) -> str:
    """The JSON text of ``--description``: inline, or ``@path`` to a file."""
    if value.startswith("@"):
        return Path(value[1:]).read_text(encoding="utf-8")
    return value


def _parse(argv: Sequence[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        prog="sugarcoat-component", description="Run one Sugarcoat component."
    )
    parser.add_argument("--description", required=True, help="JSON, or @FILE with JSON")
    parser.add_argument("--parent-pid", type=int, default=None, help="launcher pid")
    parser.add_argument("--autostart", choices=("inactive", "active"), default=None,
                        help="bring the component to this state without the launcher")
    return parser.parse_args(argv)


def _lifecycle_label(node: Any) -> str:
    return state_label_or(node, not_lifecycle="active", destroyed="finalized")


def _autostart(node: Any, target: str, stop: threading.Event) -> bool:
    """Configure (and activate) ``node`` locally; then announce the state for a while."""
    if not has_lifecycle(node):
        return True  # not a lifecycle node
    steps = [("configure", "inactive")] + ([("activate", "active")] if target == "active"
                                           else [])
    for label, goal in steps:
        if _lifecycle_label(node) == goal:
            continue
        try:
            getattr(node, f"trigger_{label}")()
        except Exception as exc:  # noqa: BLE001 - reported, the process exits
            print(f"sugarcoat-component: autostart {label} raised {exc!r}", file=sys.stderr)
            return False
        if _lifecycle_label(node) != goal:
            print(f"sugarcoat-component: autostart {label} failed "
                  f"(state {_lifecycle_label(node)})", file=sys.stderr)
            return False
        trace(f"{label}d")
    status = getattr(node, "_status_pub", None)
    end = time.monotonic() + ANNOUNCE_S
    while status is not None and time.monotonic() < end and not stop.wait(0.05):
        status.publish()
    return True


def _events_executor() -> Any:
    """rclpy's EventsExecutor (cheapest idle cost; see docs/internals.md)."""
    from rclpy.experimental import EventsExecutor

    return EventsExecutor()


def _forward_firings(node: Any) -> Any:
    """Publish the firings of the events the component hosts to the launcher's control
    plane (None when it hosts none)."""
    if not getattr(node, "hosted_events", None):  # a BaseComponent hosting events
        return None
    try:
        from sugarcoat.control.forwarder import HostedFirings

        return HostedFirings(node)
    except Exception as exc:  # noqa: BLE001 - the component runs without it
        print(f"sugarcoat-component: hosted firings not forwarded: {exc}", file=sys.stderr)
        return None


def main(argv: Sequence[str] | None = None, placeholder: Any = None) -> int:
    """Entry point of the ``sugarcoat-component`` console script.

    ``placeholder``: a warm spare's node (:mod:`sugarcoat.launch.spare`): rclpy is
    initialised already; the node is destroyed once the component is built.
    """
    set_parent_death_signal()
    given = list(sys.argv[1:] if argv is None else argv)
    if given[:1] == ["--standby"]:  # a warm spare (sugarcoat.launch.spare)
        from sugarcoat.launch.spare import standby

        return standby(given[1:], main)
    trace("main")
    args = _parse(given)
    parent = args.parent_pid
    if parent is not None and os.getppid() != parent:
        return 0  # the launcher died before prctl took effect
    stop = threading.Event()
    built: list[Any] = []

    def _on_signal(signum: int, _frame: Any) -> None:
        stop.set()
        for node in built:  # a restart wait in a callback ends now
            interrupt = getattr(node, "interrupt_waits", None)
            if callable(interrupt):
                interrupt()

    signal.signal(signal.SIGTERM, _on_signal)
    signal.signal(signal.SIGINT, _on_signal)

    from sugarcoat.errors import SugarcoatError
    from sugarcoat.launch.description import ComponentSpec
    from sugarcoat.launch.memory import HeapTrimmer

    try:
        spec = ComponentSpec.from_json(load_description_text(args.description))
    except (OSError, SugarcoatError) as exc:
        print(f"sugarcoat-component: {exc}", file=sys.stderr)
        return EXIT_USAGE

    import rclpy
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions

    from sugarcoat.launch.log_levels import ros_log_args

    if placeholder is None:
        rclpy.init(args=ros_log_args(sys.argv[0], spec.rclpy_log_level),
                   signal_handler_options=SignalHandlerOptions.NO)
    elif spec.rclpy_log_level:  # what --log-level gives at init: rcutils' default level
        import rclpy.logging

        rclpy.logging.set_logger_level("", rclpy.logging.get_logging_severity_from_string(
            spec.rclpy_log_level))
    trace("init")
    try:
        try:
            node = spec.build()
        except Exception as exc:
            print(f"sugarcoat-component: cannot build {spec.name!r}: {exc}", file=sys.stderr)
            return EXIT_BUILD
        trace("built")
        if placeholder is not None:  # the participant stays: the component's node is in it
            placeholder.destroy_node()
        built.append(node)
        firings = _forward_firings(node)
        events = not list(getattr(node, "guards", []))
        executor = _events_executor() if events else SingleThreadedExecutor()
        executor.add_node(node)
        logger = node.get_logger()
        auto: list[bool] = []
        if args.autostart:
            threading.Thread(
                target=lambda: auto.append(_autostart(node, args.autostart, stop)),
                name="sugar-autostart", daemon=True,
            ).start()
        code = 0
        checks = 0
        drain_until: float | None = None
        trimmer = HeapTrimmer()
        while not stop.is_set() and rclpy.ok():
            # while draining after `finalized`, wake at the drain's end (not 0.25 s later)
            wait = 0.25 if drain_until is None else min(
                0.25, max(0.01, drain_until - time.monotonic()))
            try:
                executor.spin_once(timeout_sec=wait)
            except (ExternalShutdownException, KeyboardInterrupt):
                break
            except Exception as exc:  # a callback raised: log it and keep serving
                if events and "Guard conditions not supported" in str(exc):
                    executor.remove_node(node)
                    executor.shutdown(timeout_sec=0.5)
                    executor, events = SingleThreadedExecutor(), False
                    executor.add_node(node)
                    continue
                logger.error(f"uncaught exception in a callback: {exc!r}")
            if auto and not auto[0]:
                code = EXIT_AUTOSTART
                break
            if _lifecycle_label(node) == "finalized":
                # the reply to the launcher's `shutdown` request is written but perhaps not
                # yet delivered (reliable DDS): serve a little longer before the node goes
                if drain_until is None:
                    drain_until = time.monotonic() + FINALIZED_DRAIN_S
                elif time.monotonic() >= drain_until:
                    break
            checks += 1
            trimmer.maybe()
            if parent is not None and checks % 8 == 0 and os.getppid() != parent:
                break
        if _lifecycle_label(node) not in ("finalized",):
            try:
                node.trigger_shutdown()
            except Exception:  # noqa: S110 - best effort on the way out
                pass
        if firings is not None:
            firings.close()
        executor.shutdown(timeout_sec=1.0)
        try:
            node.destroy_node()
        except Exception:  # noqa: S110
            pass
    finally:
        rclpy.try_shutdown()
        _destroy_default_context()
    return code


def _destroy_default_context() -> None:
    """Delete the DDS participant now (its goodbye reaches the peers at once), not when
    the interpreter's teardown collects the context."""
    from rclpy.utilities import get_default_context

    try:
        get_default_context().destroy()
    except Exception:  # noqa: S110 - best effort on the way out
        pass


def exit_now(code: int) -> None:
    """End the component process without the interpreter's teardown.

    By then the node is finalized and destroyed and ROS is shut down with its context
    destroyed; the atexit handlers (logging's flush, ``weakref.finalize``, a component's
    own) run here. What is skipped — collecting every module and object, C++ static
    destructors, joining threads a component left behind — took ~0.4 s per process: 8
    component processes on 2 cores made it the longest part of a system's shutdown.
    """
    import atexit

    try:
        atexit._run_exitfuncs()
    except Exception:  # noqa: S110 - a handler's failure must not keep the process alive
        pass
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except Exception:  # noqa: S110
            pass
    os._exit(code)


if __name__ == "__main__":
    exit_now(main())
