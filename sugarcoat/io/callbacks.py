"""Subscription callbacks: keep the latest message of a topic and decode it on demand.

The callback itself only stores the message (cheap, in the executor thread); decoding to
Python data happens in :meth:`GenericCallback.get_output`, through the topic's
``SupportedType.decode``. rclpy is imported only by :meth:`GenericCallback.subscribe`.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from typing import Any

from sugarcoat.io.topic import Topic

__all__ = ["GenericCallback", "make_callback"]


class GenericCallback:
    """Holds the latest message of an input topic.

    Args:
        input_topic: the topic subscribed to.
        node_name: the node the subscription lives in (for log messages).

    Attributes:
        input_topic: the topic.
        node_name: the owning node's name, if known.
    """

    def __init__(self, input_topic: Topic, node_name: str | None = None) -> None:
        self.input_topic = input_topic
        self.node_name = node_name
        self._lock = threading.Lock()
        self._msg: Any = None
        self._last_msg_time: float | None = None
        self._count = 0
        self._extra: list[Callable[[Any], Any]] = []
        self._subscription: Any = None
        self._post: list[Callable[[Any], Any]] = []

    # -- receiving ------------------------------------------------------------------------

    def callback(self, msg: Any) -> None:
        """The subscription callback: store ``msg``, then run the extra callables."""
        with self._lock:
            self._msg = msg
            self._last_msg_time = time.monotonic()
            self._count += 1
            extra = list(self._extra)
        for fn in extra:
            try:
                fn(msg)
            except Exception as exc:  # one failing hook must not starve the others
                self._log_error(f"callback hook {fn!r} on {self.input_topic.name} failed: "
                                f"{type(exc).__name__}: {exc}")

    def add_postprocessor(self, fn: Callable[[Any], Any]) -> None:
        """Transform the decoded output with ``fn(output) -> output`` in
        :meth:`get_output` (in the order added)."""
        if not callable(fn):
            raise TypeError(f"a callback postprocessor must be callable, got {fn!r}")
        with self._lock:
            self._post.append(fn)

    def on_callback_execute(self, fn: Callable[[Any], Any]) -> None:
        """Run ``fn(msg)`` after every message (in the executor thread)."""
        if not callable(fn):
            raise TypeError(f"on_callback_execute needs a callable, got {fn!r}")
        with self._lock:
            self._extra.append(fn)

    # -- reading --------------------------------------------------------------------------

    @property
    def msg(self) -> Any:
        """The latest raw message (``None`` before the first or after a clear)."""
        return self._msg

    @property
    def got_msg(self) -> bool:
        """Whether a message is held (arrived and not cleared)."""
        return self._msg is not None

    @property
    def last_msg_time(self) -> float | None:
        """``time.monotonic()`` of the latest message, ``None`` before the first."""
        return self._last_msg_time

    @property
    def msg_count(self) -> int:
        """Messages received so far (not reset by clears)."""
        return self._count

    @property
    def frame_id(self) -> str | None:
        """``header.frame_id`` of the latest message, if it has a header."""
        header = getattr(self._msg, "header", None)
        return getattr(header, "frame_id", None)

    def is_stale(self, now: float | None = None) -> bool:
        """True if no message is held or it is older than the topic's ``data_timeout``
        (a timeout ≤ 0 never goes stale)."""
        last = self._last_msg_time
        if self._msg is None or last is None:
            return True
        timeout = self.input_topic.data_timeout
        if timeout <= 0:
            return False
        return (time.monotonic() if now is None else now) - last > timeout

    def get_output(self, clear_last: bool = False, **kwargs: Any) -> Any:
        """The latest message decoded to Python data (``None`` if none).

        Args:
            clear_last: forget the message afterwards.
            **kwargs: passed to the type's ``decode`` (e.g. ``with_angles=True``).
        """
        with self._lock:
            msg = self._msg
            if clear_last:
                self._msg = None
        if msg is None:
            return None
        out = self._get_output(msg, **kwargs)
        for fn in list(self._post):
            out = fn(out)
        return out

    def _get_output(self, msg: Any, **kwargs: Any) -> Any:
        """Decode one message; subclasses may override."""
        return self.input_topic.msg_type.decode(msg, **kwargs)

    def clear_last_msg(self) -> None:
        """Forget the latest message."""
        with self._lock:
            self._msg = None

    # -- wiring ---------------------------------------------------------------------------

    def subscribe(self, node: Any, callback_group: Any = None) -> Any:
        """Create the rclpy subscription on ``node`` (topic's type and QoS) and keep it
        (registered for in-process delivery: :func:`sugarcoat.io.intra_process.subscribe`)."""
        from sugarcoat.io.intra_process import subscribe

        self._subscription = subscribe(
            node,
            self.input_topic.ros_msg_type,
            self.input_topic.name,
            self.callback,
            self.input_topic.qos_profile.to_ros(),
            callback_group=callback_group,
        )
        if self.node_name is None:
            self.node_name = node.get_name()
        return self._subscription

    @property
    def subscription(self) -> Any:
        """The rclpy subscription made by :meth:`subscribe`, if any."""
        return self._subscription

    def _log_error(self, text: str) -> None:
        from rclpy.logging import get_logger

        get_logger(self.node_name or "sugarcoat.io").error(text)

    def __repr__(self) -> str:
        return (f"{type(self).__name__}({self.input_topic.name!r}, "
                f"{self.input_topic.msg_type.type_name()})")


def make_callback(topic: Topic, node_name: str | None = None) -> GenericCallback:
    """The callback object for ``topic``: its type's ``callback`` class, else
    :class:`GenericCallback`."""
    cls = topic.msg_type.callback or GenericCallback
    if not (isinstance(cls, type) and issubclass(cls, GenericCallback)):
        raise TypeError(f"{topic.msg_type.__name__}.callback must be a GenericCallback subclass")
    return cls(topic, node_name)
