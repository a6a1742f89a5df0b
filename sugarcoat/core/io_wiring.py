"""Inputs and outputs of a component: subscriptions, callbacks, publishers, topic swaps.

:class:`IOWiring` turns the component's input :class:`~sugarcoat.io.topic.Topic` list into
subscriptions wired to :class:`~sugarcoat.io.callbacks.GenericCallback` objects
(``callbacks[topic.name]``) and its outputs into
:class:`~sugarcoat.io.publisher.Publisher` objects (``publishers[topic.name]``). Every
subscription callback is guarded: an exception in decoding or in the component's handler is
logged and reported through ``on_error`` — it never escapes into the executor.
:meth:`IOWiring.replace` is all or nothing: a refused replacement leaves the old topic live.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from sugarcoat.errors import TopicError

__all__ = ["IOWiring"]


class IOWiring:
    """Creates and destroys a component's ROS entities for its topics.

    Args:
        node: the rclpy node.
        inputs: input topics.
        outputs: output topics.
        callback_group: for the subscriptions.
        on_input: called as ``on_input(topic_name, msg)`` after each message is decoded.
        on_error: called as ``on_error(where, exc)`` when a callback raised.
    """

    def __init__(
        self,
        node: Any,
        inputs: Sequence[Any],
        outputs: Sequence[Any],
        callback_group: Any = None,
        on_input: Callable[[str, Any], None] | None = None,
        on_error: Callable[[str, BaseException], None] | None = None,
    ) -> None:
        self._node = node
        self.inputs: list[Any] = list(inputs)
        self.outputs: list[Any] = list(outputs)
        self._group = callback_group
        self._on_input = on_input
        self._on_error = on_error
        self.callbacks: dict[str, Any] = {}
        self.publishers: dict[str, Any] = {}
        self._subs: dict[str, Any] = {}
        self._ros_pubs: dict[str, Any] = {}

    # --- creation ------------------------------------------------------------------------
    def _make_callback(self, topic: Any) -> Any:
        from sugarcoat.io.callbacks import make_callback

        return make_callback(topic, node_name=self._node.get_name())

    def _subscribe(self, topic: Any) -> None:
        cb = self.callbacks.get(topic.name) or self._make_callback(topic)
        self.callbacks[topic.name] = cb
        name = topic.name

        def _guarded(msg: Any) -> None:
            try:
                cb.callback(msg)
                if self._on_input is not None:
                    self._on_input(name, msg)
            except Exception as exc:  # noqa: BLE001 - never let a callback kill spin
                if self._on_error is not None:
                    self._on_error(f"input {name}", exc)

        from sugarcoat.io.intra_process import subscribe

        self._subs[name] = subscribe(
            self._node, topic.ros_msg_type, name, _guarded, topic.qos_profile.to_ros(),
            callback_group=self._group,
        )

    def _unsubscribe(self, sub: Any) -> None:
        from sugarcoat.io.intra_process import unsubscribe

        unsubscribe(self._node, sub)

    def subscription(self, topic_name: str) -> Any:
        """The rclpy subscription of an input topic, or None."""
        return self._subs.get(topic_name)

    def _unadvertise(self, pub: Any) -> None:
        from sugarcoat.io.intra_process import unadvertise

        unadvertise(self._node, pub)

    def _advertise(self, topic: Any) -> None:
        from sugarcoat.io.intra_process import local_publisher
        from sugarcoat.io.publisher import Publisher

        pub = self.publishers.get(topic.name) or Publisher(topic, node_name=self._node.get_name())
        ros_pub = self._node.create_publisher(
            topic.ros_msg_type, topic.name, topic.qos_profile.to_ros()
        )
        pub.set_publisher(ros_pub, self._node.get_clock(), local_publisher(self._node, ros_pub))
        self.publishers[topic.name] = pub
        self._ros_pubs[topic.name] = ros_pub

    def create(self) -> None:
        """Create every subscription and publisher (idempotent)."""
        for topic in self.inputs:
            if topic.name not in self._subs:
                self._subscribe(topic)
        for topic in self.outputs:
            if topic.name not in self._ros_pubs:
                self._advertise(topic)

    def destroy(self) -> None:
        """Destroy every subscription and publisher; forget callbacks and publishers."""
        for sub in self._subs.values():
            self._unsubscribe(sub)
        for pub in self._ros_pubs.values():
            self._unadvertise(pub)
        self._subs.clear()
        self._ros_pubs.clear()
        self.callbacks.clear()
        self.publishers.clear()

    # --- replacing -----------------------------------------------------------------------
    def replace(self, direction: str, old_name: str, new_name: str, msg_type: Any = None) -> Any:
        """Replace an input or output topic by another (live if entities exist).

        Args:
            direction: ``input`` or ``output``.
            old_name: the current topic name.
            new_name: the new topic name.
            msg_type: a SupportedType spec for the new topic; None keeps the old type.

        Returns:
            The new Topic.

        Raises:
            TopicError: unknown direction or old topic, or a bad new type/name.
        """
        import attrs

        if direction not in ("input", "output"):
            raise TopicError("direction must be 'input' or 'output'", got=direction)
        topics = self.inputs if direction == "input" else self.outputs
        idx = next((i for i, t in enumerate(topics) if t.name == old_name), None)
        if idx is None:
            raise TopicError(
                f"no {direction} topic named {old_name!r}",
                expected=[t.name for t in topics],
                got=old_name,
            )
        old = topics[idx]
        try:
            new = attrs.evolve(old, name=new_name, msg_type=msg_type or old.msg_type)
        except TopicError:
            raise
        except Exception as exc:  # noqa: BLE001 - surface as a TopicError
            raise TopicError(f"cannot build topic {new_name!r}: {exc}") from exc
        live = (old_name in self._subs) if direction == "input" else (old_name in self._ros_pubs)
        if not live:  # nothing created yet: create() will build the new one
            topics[idx] = new
            (self.callbacks if direction == "input" else self.publishers).pop(old_name, None)
            return new
        if direction == "input":
            self._swap(topics, idx, old, new, self.callbacks, self._subs,
                       self._unsubscribe, self._subscribe)
        else:
            self._swap(topics, idx, old, new, self.publishers, self._ros_pubs,
                       self._unadvertise, self._advertise)
        return new

    def _swap(self, topics: list[Any], idx: int, old: Any, new: Any, wrappers: dict[str, Any],
              entities: dict[str, Any], destroy: Callable[[Any], Any],
              create: Callable[[Any], None]) -> None:
        """Replace a live entity, all or nothing: when the new one cannot be created (a type
        the middleware refuses for that name...), the old topic, its callback or publisher
        object and a live entity for it are back as before, and TopicError says why."""
        wrapper = wrappers.pop(old.name, None)
        destroy(entities.pop(old.name))
        topics[idx] = new
        try:
            create(new)
        except Exception as exc:  # noqa: BLE001 - rolled back, then reported
            wrappers.pop(new.name, None)
            entity = entities.pop(new.name, None)
            if entity is not None:
                destroy(entity)
            topics[idx] = old
            if wrapper is not None:
                wrappers[old.name] = wrapper
            try:
                create(old)
            except Exception as again:  # noqa: BLE001
                raise TopicError(
                    f"cannot replace {old.name!r} by {new.name!r} ({type(exc).__name__}: "
                    f"{exc}), and {old.name!r} could not be recreated: {again}") from exc
            raise TopicError(
                f"cannot replace {old.name!r} by {new.name!r} ({new.msg_type.type_name()}): "
                f"{type(exc).__name__}: {exc}",
                hint=f"nothing changed: {old.name!r} ({old.msg_type.type_name()}) is kept") from exc
