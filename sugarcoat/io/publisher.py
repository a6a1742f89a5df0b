"""Publisher: convert Python data with the topic's SupportedType and publish it.

Stamped messages (those with a ``std_msgs/Header``) get ``time_stamp`` or the current
time, and keep the ``frame_id`` given (fixing upstream, which dropped it).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

from builtin_interfaces.msg import Time

from sugarcoat.errors import TopicError
from sugarcoat.io.msg_dict import MessageConversionError
from sugarcoat.io.topic import Topic

__all__ = ["Publisher", "to_time_msg"]


def to_time_msg(stamp: Any) -> Time:
    """A ``builtin_interfaces/Time`` from a Time msg, an rclpy Time (``to_msg()``), float
    seconds or int nanoseconds."""
    if isinstance(stamp, Time):
        return stamp
    to_msg = getattr(stamp, "to_msg", None)
    if callable(to_msg):
        out = to_msg()
        if isinstance(out, Time):
            return out
    if isinstance(stamp, bool) or not isinstance(stamp, (int, float)) or stamp < 0:
        raise MessageConversionError(
            "time_stamp must be a Time message, an rclpy Time, seconds (float) or "
            "nanoseconds (int)", path="time_stamp", got=stamp,
        )
    ns = stamp if isinstance(stamp, int) else round(stamp * 1e9)
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


class Publisher:
    """Publishes Python data on an output topic.

    Args:
        output_topic: the topic.
        node_name: the owning node's name (for messages).
    """

    def __init__(self, output_topic: Topic, node_name: str | None = None) -> None:
        self.output_topic = output_topic
        self.node_name = node_name
        self._publisher: Any = None
        self._clock: Any = None
        fields = output_topic.ros_msg_type.get_fields_and_field_types()
        self._has_header = fields.get("header") == "std_msgs/Header"
        self._pre: list[Callable[[Any], Any]] = []
        self._local: Any = None

    def add_preprocessor(self, fn: Callable[[Any], Any]) -> None:
        """Transform the data with ``fn(data) -> data`` before it is converted and published
        (in the order added; a result ``None`` publishes nothing)."""
        if not callable(fn):
            raise TopicError("a publisher preprocessor must be callable", got=fn,
                             path=self.output_topic.name)
        self._pre.append(fn)

    def set_publisher(self, publisher: Any, clock: Any = None, local: Any = None) -> None:
        """Use this rclpy publisher; ``clock`` (a node's clock) stamps messages, else the
        system time. ``local``: its :class:`~sugarcoat.io.intra_process.LocalPublisher`
        (in-process delivery), if any."""
        self._publisher = publisher
        self._clock = clock
        self._local = local

    def attach(self, node: Any, callback_group: Any = None) -> Any:
        """Create the rclpy publisher on ``node`` (the topic's type and QoS; stamps from
        the node's clock) and use it."""
        pub = node.create_publisher(
            self.output_topic.ros_msg_type,
            self.output_topic.name,
            self.output_topic.qos_profile.to_ros(),
            callback_group=callback_group,
        )
        from sugarcoat.io.intra_process import local_publisher

        self.set_publisher(pub, node.get_clock(), local_publisher(node, pub))
        if self.node_name is None:
            self.node_name = node.get_name()
        return pub

    @property
    def local(self) -> Any:
        """The :class:`~sugarcoat.io.intra_process.LocalPublisher` in use, or ``None``."""
        return self._local

    @property
    def publisher(self) -> Any:
        """The underlying rclpy publisher, or ``None`` before it is set."""
        return self._publisher

    def _now(self) -> Time:
        if self._clock is not None:
            return self._clock.now().to_msg()
        return to_time_msg(time.time_ns())

    def to_msg(self, data: Any, frame_id: str | None = None, time_stamp: Any = None,
               **kwargs: Any) -> Any:
        """Convert ``data`` as :meth:`publish` would, without publishing."""
        msg = self.output_topic.msg_type.convert(data, frame_id=frame_id, **kwargs)
        if not isinstance(msg, self.output_topic.ros_msg_type):
            raise MessageConversionError(
                f"{self.output_topic.msg_type.__name__}.convert returned "
                f"{type(msg).__name__}, not {self.output_topic.ros_msg_type.__name__}",
                path=self.output_topic.name,
            )
        if self._has_header:
            header = msg.header
            if frame_id is not None:  # also when a user type overrides convert() itself
                header.frame_id = frame_id
            if time_stamp is not None:
                header.stamp = to_time_msg(time_stamp)
            elif header.stamp.sec == 0 and header.stamp.nanosec == 0:
                header.stamp = self._now()
        return msg

    def publish(self, data: Any, frame_id: str | None = None, time_stamp: Any = None,
                **kwargs: Any) -> Any:
        """Convert ``data`` and publish it.

        Args:
            data: Python data the topic's type converts, a dict of the message's fields
                or a ready message. ``None`` publishes nothing.
            frame_id: set on the header of stamped messages.
            time_stamp: header stamp; default: now, unless a ready message already
                carries a non-zero stamp.
            **kwargs: passed to the type's ``convert``.

        Returns:
            The published message (``None`` if nothing was published). With in-process
            delivery on (threads mode, :mod:`sugarcoat.io.intra_process`), local
            subscribers get this object itself when it was built here from Python data,
            a copy when ``data`` was a ready message: do not modify it afterwards.

        Raises:
            TopicError: no rclpy publisher set. MessageConversionError: bad data.
        """
        if self._publisher is None:
            raise TopicError(f"publisher for {self.output_topic.name!r} is not set up",
                             path=self.output_topic.name,
                             hint="call set_publisher() or attach(node) first")
        for fn in self._pre:
            if data is None:
                break
            data = fn(data)
        if data is None:
            return None
        msg = self.to_msg(data, frame_id=frame_id, time_stamp=time_stamp, **kwargs)
        if self._local is not None:
            self._local.publish(msg, owned=msg is not data)
        else:
            self._publisher.publish(msg)
        return msg

    def __repr__(self) -> str:
        return (f"Publisher({self.output_topic.name!r}, "
                f"{self.output_topic.msg_type.type_name()})")
