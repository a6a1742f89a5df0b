"""The ``publish_message`` system action."""

from __future__ import annotations

import copy
from typing import Any

from sugarcoat.core.action import Action, ActionContext, system_action
from sugarcoat.errors import ActionError
from sugarcoat.limits import MAX_PERIOD_S, MAX_PUBLISH_RATE_HZ, check_rate, check_seconds

from ._common import _factory, _limited

__all__ = ["publish_message"]


def _to_msg(ctx: ActionContext, topic: Any, msg: Any, frame_id: str | None = None) -> Any:
    """Convert ``msg`` as a component's output would be (``sugarcoat.io.Publisher.to_msg``).

    The topic's SupportedType converts it (a ready message passes, a dict of fields goes
    through ``msg_from_dict``, other data through the type's ``convert``); a message with a
    ``std_msgs/Header`` gets ``frame_id`` (when given) and, when its stamp is zero, the
    node's current time. A ready message is copied first: the Action keeps that object
    for every firing, and stamping it in place would freeze its first stamp.
    """
    if isinstance(msg, topic.ros_msg_type):
        msg = copy.deepcopy(msg)
    return ctx.io_publisher(topic).to_msg(msg, frame_id=frame_id)


@system_action("publish_message")
def _publish_message(ctx: ActionContext, topic: Any, msg: Any, publish_rate: float | None = None,
                     publish_period: float | None = None, wait_for_subscriber: float = 1.0,
                     frame_id: str | None = None) -> bool:
    pub = ctx.publisher(topic)
    if publish_rate is None:
        ctx.wait_matched(topic, wait_for_subscriber)  # the first message is not lost
        pub.publish(_to_msg(ctx, topic, msg, frame_id))  # stamped now, after the wait
        return True
    end = None if publish_period is None else ctx.now() + publish_period
    pub.publish(_to_msg(ctx, topic, msg, frame_id))  # a conversion error is raised here
    holder: list[Any] = []

    def stop() -> None:
        if holder:
            ctx.cancel_timer(holder[0])

    def tick() -> None:
        if end is not None and ctx.now() >= end - 1e-4:
            stop()
            return
        try:  # converted again so that each message gets its own stamp
            pub.publish(_to_msg(ctx, topic, msg, frame_id))
        except Exception as err:  # never raise into the executor
            ctx.logger.error(f"publish_message on {topic.name}: {err}; stopped")
            stop()

    holder.append(ctx.create_timer(1.0 / publish_rate, tick))
    return True


def _prepare_publish(ctx: ActionContext, topic: Any, *_: Any, **__: Any) -> None:
    ctx.publisher(topic)


_publish_message.prepare = _prepare_publish  # type: ignore[attr-defined]


@_factory(_publish_message)
def publish_message(topic: Any, msg: Any, publish_rate: float | None = None,
                    publish_period: float | None = None,
                    wait_for_subscriber: float = 1.0, frame_id: str | None = None) -> Action:
    """Publish ``msg`` on ``topic`` once, or at ``publish_rate`` Hz (for ``publish_period`` s,
    forever if None).

    Args:
        topic: a ``Topic``.
        msg: a message of the topic's type, a dict of its fields (may hold live values),
            or data its SupportedType converts.
        publish_rate: Hz; None publishes once.
        publish_period: seconds of publishing at the rate; None: until shutdown.
        wait_for_subscriber: once-only: seconds to wait for a subscriber to match first.
        frame_id: set on the header of stamped messages (may be a live value).

    Messages are converted with the topic's SupportedType like a component's outputs
    (``sugarcoat.io.Publisher``): stamped ones get the node's time when their stamp is
    zero (each message at a rate gets its own) and keep ``frame_id``.
    """
    if not hasattr(topic, "ros_msg_type"):
        raise ActionError("publish_message needs a Topic", path="topic", got=topic)
    if publish_rate is not None:
        publish_rate = _limited(check_rate, publish_rate, "publish_rate",
                                maximum=MAX_PUBLISH_RATE_HZ)
    if publish_period is not None:
        publish_period = _limited(check_seconds, publish_period, "publish_period",
                                  maximum=MAX_PERIOD_S, positive=True)
    if publish_period is not None and publish_rate is None:
        raise ActionError("publish_period needs publish_rate", path="publish_period")
    if frame_id is not None and not isinstance(frame_id, str):
        raise ActionError("frame_id must be a string", path="frame_id", got=frame_id)
    return Action(_publish_message, (topic, msg),
                  {"publish_rate": publish_rate, "publish_period": publish_period,
                   "wait_for_subscriber": wait_for_subscriber, "frame_id": frame_id},
                  name="publish_message")
