"""Test support for components: wait helpers, a background spinner, service calls, and a
script that runs one component in its own process.

As a script::

    python tests/core/component_harness.py --type demo.flaky --name flaky \
        [--config JSON] [--config-file PATH] [--inputs JSON] [--outputs JSON] \
        [--run-type event] [--fallback-component ACTION]

It prints ``READY`` once the node exists, then spins (SingleThreadedExecutor, spin_once
loop) until SIGTERM/SIGINT or stdin closes.
"""

from __future__ import annotations

import argparse
import importlib
import json
import os
import signal
import sys
import threading
import time
from collections.abc import Callable
from typing import Any

__all__ = [
    "wait_for", "Spinner", "call_service", "load_component_class", "spawn_component",
    "read_stderr",
]


def wait_for(pred: Callable[[], Any], timeout: float = 5.0, interval: float = 0.01) -> bool:
    """Poll ``pred`` until it is truthy or ``timeout`` s pass; return the last truth value."""
    deadline = time.monotonic() + timeout
    while True:
        if pred():
            return True
        if time.monotonic() >= deadline:
            return bool(pred())
        time.sleep(interval)


class Spinner:
    """Spin nodes in a background thread (``while ok: spin_once(0.1)``); on exit join the
    thread, then destroy the nodes (gotcha 5)."""

    def __init__(self, context: Any, *nodes: Any) -> None:
        from rclpy.executors import SingleThreadedExecutor

        self.context = context
        self.nodes = list(nodes)
        self.executor = SingleThreadedExecutor(context=context)
        for n in nodes:
            self.executor.add_node(n)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def add(self, node: Any) -> Any:
        self.nodes.append(node)
        self.executor.add_node(node)
        return node

    def _run(self) -> None:
        while not self._stop.is_set() and self.context.ok():
            self.executor.spin_once(timeout_sec=0.05)

    def __enter__(self) -> Spinner:
        self._thread.start()
        return self

    def __exit__(self, *exc: Any) -> None:
        self._stop.set()
        self._thread.join(timeout=10)
        for n in self.nodes:
            self.executor.remove_node(n)
            n.destroy_node()
        self.executor.shutdown(timeout_sec=1.0)


def call_service(client: Any, request: Any, timeout: float = 5.0,
                 discovery_timeout: float = 10.0) -> Any:
    """Call a service from a spun node with a timeout (no spin_until_future_complete)."""
    if not client.wait_for_service(timeout_sec=discovery_timeout):
        raise TimeoutError(f"service {client.srv_name} not available")
    done = threading.Event()
    future = client.call_async(request)
    future.add_done_callback(lambda _f: done.set())
    if not done.wait(timeout):
        client.remove_pending_request(future)
        raise TimeoutError(f"no reply from {client.srv_name}")
    return future.result()


def load_component_class(spec: str) -> type:
    """``demo.flaky`` (entry point) or ``package.module:Class``."""
    if ":" in spec:
        mod, _, name = spec.partition(":")
        return getattr(importlib.import_module(mod), name)
    from importlib.metadata import entry_points

    (ep,) = [e for e in entry_points(group="sugarcoat.components") if e.name == spec]
    return ep.load()


def spawn_component(args: list[str]) -> Any:
    """Start this script in a fresh interpreter; return the Popen (stdout piped).

    stderr (the ROS log) goes to a temporary file, never a pipe that could fill up and
    block the child: read it with ``read_stderr(proc)``.
    """
    import subprocess
    import tempfile

    err = tempfile.TemporaryFile(mode="w+")
    proc = subprocess.Popen(  # noqa: S603 - fixed argv, no shell
        [sys.executable, os.path.abspath(__file__), *args],
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=err, text=True,
    )
    proc.err_file = err  # type: ignore[attr-defined]
    return proc


def read_stderr(proc: Any) -> str:
    """What a process started by :func:`spawn_component` wrote on stderr so far."""
    f = proc.err_file
    f.flush()
    f.seek(0)
    return f.read()


def _topics(raw: str | None) -> list[Any]:
    from sugarcoat.io.topic import Topic

    return [Topic(name=t["name"], msg_type=t["type"]) for t in json.loads(raw or "[]")]


def main() -> int:
    p = argparse.ArgumentParser()
    p.add_argument("--type", required=True)
    p.add_argument("--name", required=True)
    p.add_argument("--config", default=None)
    p.add_argument("--config-file", default=None)
    p.add_argument("--inputs", default=None)
    p.add_argument("--outputs", default=None)
    p.add_argument("--run-type", default=None)
    p.add_argument("--fallback-component", default=None)
    a = p.parse_args()

    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    from sugarcoat.core.fallbacks import ComponentFallbacks, Fallback

    rclpy.init()
    cls = load_component_class(a.type)
    kwargs: dict[str, Any] = {}
    if a.run_type:
        kwargs["run_type"] = a.run_type
    node = cls(
        a.name, inputs=_topics(a.inputs), outputs=_topics(a.outputs),
        config=json.loads(a.config) if a.config else None, config_file=a.config_file, **kwargs,
    )
    if a.fallback_component:
        node.fallbacks = ComponentFallbacks(
            on_component_fail=Fallback(getattr(node, a.fallback_component))
        )
    stop = threading.Event()

    def _on_signal(*_: Any) -> None:
        stop.set()
        release = getattr(node, "_release", None)  # demo.flaky's hang
        if release is not None:
            release.set()

    signal.signal(signal.SIGTERM, _on_signal)
    signal.signal(signal.SIGINT, _on_signal)

    def _stdin_watch() -> None:
        sys.stdin.read()
        stop.set()

    threading.Thread(target=_stdin_watch, daemon=True).start()
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    print("READY", flush=True)
    while not stop.is_set() and rclpy.ok():
        executor.spin_once(timeout_sec=0.1)
    executor.remove_node(node)
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
