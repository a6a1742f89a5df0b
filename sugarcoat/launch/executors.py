"""Spinning in-process nodes (threads mode) with executors that survive callbacks' errors.

Strategies (measured in ``bench/threads_executor_options.py``, see docs/internals.md):

- ``auto`` (default): one executor per node, each in its own thread — rclpy's
  ``EventsExecutor`` where it works, a ``SingleThreadedExecutor`` for a node that uses
  guard conditions (the EventsExecutor refuses them: the node is moved to a
  SingleThreadedExecutor at the first "Guard conditions not supported").
- ``per-node``: one ``SingleThreadedExecutor`` per node, each in its own thread.
- ``shared``: one ``SingleThreadedExecutor`` for every node in one thread.
- ``multi``: one ``MultiThreadedExecutor`` (collapses above ~300 Hz: see the notes).
- ``events``: an ``EventsExecutor`` per node; ``events-shared``: one for every node.

Every loop is ``while running: executor.spin_once(timeout)``; an exception escaping a
callback is logged, counted and reported to ``on_error``, and the loop goes on.

``spin_once`` of rclpy's executors does not return on ``wake()`` (it only rebuilds its wait
set), so each SingleThreadedExecutor loop owns a guard condition (made on its node) whose
callback lets ``spin_once`` return at once: ``stop()`` is prompt. EventsExecutor loops use
a short ``spin_once`` timeout instead (its idle wake-ups are cheap C++).
"""

from __future__ import annotations

import contextlib
import logging
import sys
import threading
from collections.abc import Callable, Iterator
from typing import Any

__all__ = ["ExecutorPool", "STRATEGIES"]

STRATEGIES = ("auto", "per-node", "shared", "multi", "events", "events-shared")
_log = logging.getLogger("sugarcoat.launch.executors")
_NO_GUARDS = "Guard conditions not supported"
_EVENTS_TIMEOUT = 0.25


def _make_executor(kind: str, context: Any) -> Any:
    from rclpy.executors import MultiThreadedExecutor, SingleThreadedExecutor

    if kind == "multi":
        return MultiThreadedExecutor(context=context)
    if kind in ("events", "events-shared"):
        from rclpy.experimental import EventsExecutor

        with _real_stderr():
            return EventsExecutor(context=context)
    return SingleThreadedExecutor(context=context)


@contextlib.contextmanager
def _real_stderr() -> Iterator[None]:
    """rclpy's EventsExecutor calls ``faulthandler.enable()``, which needs a stderr with a
    file descriptor: under a captured stderr (typer's CliRunner, embedding) lend it the
    process's real one for the call."""
    try:
        sys.stderr.fileno()
    except (AttributeError, OSError, ValueError):
        saved, sys.stderr = sys.stderr, sys.__stderr__
        try:
            yield
        finally:
            sys.stderr = saved
        return
    yield


class _Loop:
    """One spinning thread: its executor (may be swapped), thread, label, node."""

    __slots__ = ("executor", "thread", "label", "node", "events", "stop")

    def __init__(self, executor: Any, label: str, node: Any, events: bool) -> None:
        self.executor = executor
        self.label = label
        self.node = node
        self.events = events
        self.stop = False
        self.thread: threading.Thread | None = None


class ExecutorPool:
    """Spins a set of nodes in background threads.

    Args:
        strategy: one of :data:`STRATEGIES`.
        context: the rclpy context of the nodes.
        spin_timeout: ``spin_once`` timeout of SingleThreadedExecutor loops (s);
            ``stop()`` wakes them earlier.
        on_error: ``fn(node_name, exception)`` for an exception escaping a callback.
    """

    def __init__(
        self,
        strategy: str = "auto",
        context: Any = None,
        spin_timeout: float = 1.0,
        on_error: Callable[[str, BaseException], None] | None = None,
    ) -> None:
        if strategy not in STRATEGIES:
            raise ValueError(f"unknown executor strategy {strategy!r}; one of {STRATEGIES}")
        self.strategy = strategy
        self._context = context
        self._timeout = spin_timeout
        self._on_error = on_error
        self._running = threading.Event()
        self._loops: list[_Loop] = []
        self._shared: _Loop | None = None
        self._guards: list[tuple[Any, Any]] = []
        self.errors: dict[str, int] = {}

    # --- adding and removing nodes -------------------------------------------------------
    def add(self, node: Any, name: str | None = None) -> None:
        """Spin ``node`` (may be called before or after other nodes started spinning)."""
        label = name or node.get_name()
        if self.strategy in ("shared", "multi", "events-shared"):
            if self._shared is None:
                events = self.strategy == "events-shared"
                loop = _Loop(_make_executor(self.strategy, self._context), "shared", node, events)
                loop.executor.add_node(node)
                if not events:
                    self._guard(node)
                self._shared = loop
                self._spawn(loop)
            else:
                self._shared.executor.add_node(node)
            return
        events = self.strategy == "events" or (
            self.strategy == "auto" and not list(getattr(node, "guards", []))
        )
        loop = _Loop(_make_executor("events" if events else "per-node", self._context), label,
                     node, events)
        loop.executor.add_node(node)
        if not events:
            self._guard(node)
        self._spawn(loop)

    def remove(self, node: Any) -> None:
        """Stop spinning ``node`` (its own executor thread ends) and join that thread."""
        for loop in list(self._loops):
            if loop is self._shared:
                if node in loop.executor.get_nodes():
                    loop.executor.remove_node(node)
                continue
            if loop.node is not node:
                continue
            self._loops.remove(loop)
            loop.stop = True
            self._trigger(node)
            if loop.thread is not None:
                loop.thread.join(timeout=2.0)
            try:
                loop.executor.remove_node(node)
                loop.executor.shutdown(timeout_sec=0.5)
            except Exception:  # noqa: S110 - context already down
                pass
            self._drop_guard(node)

    def _guard(self, node: Any) -> None:
        self._guards.append((node, node.create_guard_condition(lambda: None)))

    def _trigger(self, node: Any) -> None:
        for owner, guard in self._guards:
            if owner is node:
                guard.trigger()

    def _drop_guard(self, node: Any) -> None:
        for owner, guard in list(self._guards):
            if owner is node:
                self._guards.remove((owner, guard))
                try:
                    node.destroy_guard_condition(guard)
                except Exception:  # noqa: S110
                    pass

    # --- the loops -------------------------------------------------------------------------
    def _spawn(self, loop: _Loop) -> None:
        self._running.set()
        loop.thread = threading.Thread(
            target=self._run, args=(loop,), name=f"sugar-spin-{loop.label}", daemon=True
        )
        self._loops.append(loop)
        loop.thread.start()

    def _to_single_threaded(self, loop: _Loop) -> None:
        """Move a node the EventsExecutor refuses to a SingleThreadedExecutor."""
        _log.info("%s uses guard conditions: spinning it with a SingleThreadedExecutor",
                  loop.label)
        try:
            loop.executor.remove_node(loop.node)
            loop.executor.shutdown(timeout_sec=0.5)
        except Exception:  # noqa: S110 - best effort
            pass
        executor = _make_executor("per-node", self._context)
        executor.add_node(loop.node)
        loop.executor = executor
        loop.events = False
        self._guard(loop.node)

    def _run(self, loop: _Loop) -> None:
        from rclpy.executors import ExternalShutdownException

        while self._running.is_set() and not loop.stop:
            try:
                loop.executor.spin_once(
                    timeout_sec=_EVENTS_TIMEOUT if loop.events else self._timeout)
            except (ExternalShutdownException, KeyboardInterrupt):
                return
            except Exception as exc:
                if self._context is not None and not self._context.ok():
                    return
                if loop.events and _NO_GUARDS in str(exc) and loop is not self._shared:
                    self._to_single_threaded(loop)
                    continue
                self.errors[loop.label] = self.errors.get(loop.label, 0) + 1
                _log.error("uncaught exception in a callback of %s: %r", loop.label, exc)
                if self._on_error is not None:
                    try:
                        self._on_error(loop.label, exc)
                    except Exception:
                        _log.exception("on_error handler failed")

    @property
    def threads(self) -> list[threading.Thread]:
        """The spinning threads."""
        return [loop.thread for loop in self._loops if loop.thread is not None]

    def stop(self, timeout: float = 2.0) -> bool:
        """Stop every loop and join the threads; True if all ended in time."""
        self._running.clear()
        for _node, guard in self._guards:
            try:
                guard.trigger()
            except Exception:  # noqa: S110 - already destroyed
                pass
        for loop in self._loops:
            try:
                loop.executor.wake()
            except Exception:  # noqa: S110 - already shut down
                pass
        ok = True
        for loop in self._loops:
            if loop.thread is not None:
                loop.thread.join(timeout=timeout)
                ok = ok and not loop.thread.is_alive()
        if ok:
            for loop in self._loops:
                try:
                    loop.executor.shutdown(timeout_sec=0.5)
                except Exception:  # noqa: S110
                    pass
            for node, guard in self._guards:
                try:
                    node.destroy_guard_condition(guard)
                except Exception:  # noqa: S110 - node already destroyed
                    pass
            self._guards.clear()
        self._loops.clear()
        self._shared = None
        return ok
