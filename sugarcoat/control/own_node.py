"""A node in its own rclpy context, spun by a daemon thread: what a ROS client of a
running system (the CLI's :class:`~sugarcoat.control.client.ControlClient`, the
dashboard's topic sampler) talks through, without touching the default context."""

from __future__ import annotations

import threading
from typing import Any

__all__ = ["OwnNode"]


class OwnNode:
    """``node`` in a fresh context (no signal handlers), spun until :meth:`close`.

    Args:
        node_name: the node's name.
        thread_name: the spinning thread's name.
    """

    def __init__(self, node_name: str, thread_name: str) -> None:
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.node import Node
        from rclpy.signals import SignalHandlerOptions

        self._ctx = Context()
        rclpy.init(context=self._ctx, signal_handler_options=SignalHandlerOptions.NO)
        self.node: Any = Node(node_name, context=self._ctx)
        self._executor = SingleThreadedExecutor(context=self._ctx)
        self._executor.add_node(self.node)
        self.running = True
        self._thread = threading.Thread(target=self._spin, name=thread_name, daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        while self.running:
            try:
                self._executor.spin_once(timeout_sec=0.1)
            except Exception:  # noqa: BLE001 - shutting down
                if not self.running:
                    return

    def stop_spinning(self) -> None:
        """End the spinning thread (first step of :meth:`close`)."""
        self.running = False
        self._thread.join(timeout=2.0)

    def close(self) -> None:
        """Stop spinning, destroy the node, shut the context down."""
        self.stop_spinning()
        try:
            self._executor.shutdown(timeout_sec=1.0)
            self.node.destroy_node()
        finally:
            self._ctx.try_shutdown()
