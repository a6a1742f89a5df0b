"""Latest values of a system's topics, sampled at a bounded rate in their own node and thread.

The subscriptions are raw (serialized bytes kept, nothing decoded) and best effort with
depth 1, so a fast topic costs the system nothing more than one more best-effort reader,
and this process one ``bytes`` copy per message. A sampling thread decodes the latest
message of each topic at most :data:`DEFAULT_RATE` times a second: numbers become a
bounded series (the page plots it), strings text, pictures PNG, anything else its fields
(at most :data:`MAX_FIELDS_JSON` bytes of JSON).
"""

from __future__ import annotations

import json
import math
import threading
import time
from collections import deque
from collections.abc import Callable
from typing import Any

from sugarcoat.control.own_node import OwnNode
from sugarcoat.limits import check_rate
from sugarcoat.ui.images import compressed_image, grid_png, image_png

__all__ = ["TopicSampler", "DEFAULT_RATE", "MAX_RATE", "SERIES", "MAX_FIELDS_JSON"]

#: samples per second per topic (default) and at most
DEFAULT_RATE = 4.0
MAX_RATE = 20.0
#: points kept per numeric topic
SERIES = 120
#: bytes of a topic's fields as JSON, beyond which they are cut
MAX_FIELDS_JSON = 4096
#: topics followed at most
MAX_TOPICS = 256

_NUMERIC = {"float", "double", "int8", "uint8", "int16", "uint16", "int32", "uint32",
            "int64", "uint64", "byte", "octet", "boolean", "char"}


def _kind(ros_name: str, msg_cls: type) -> str:
    if ros_name in ("sensor_msgs/msg/Image", "sensor_msgs/msg/CompressedImage",
                    "nav_msgs/msg/OccupancyGrid"):
        return "image"
    fields = getattr(msg_cls, "_fields_and_field_types", {})
    if list(fields) == ["data"]:
        if fields["data"] in _NUMERIC:
            return "number"
        if fields["data"].startswith("string"):
            return "text"
    return "fields"


class _Topic:
    def __init__(self, system: str, name: str, type_name: str, msg_cls: type,
                 ros_name: str) -> None:
        self.system = system
        self.name = name
        self.type_name = type_name
        self.msg_cls = msg_cls
        self.ros_name = ros_name
        self.kind = _kind(ros_name, msg_cls)
        self.raw: bytes | None = None
        self.received = 0
        self.decoded = 0
        self.series: deque[tuple[float, float]] = deque(maxlen=SERIES)
        self.value: Any = None
        self.image: tuple[str, bytes] | None = None
        self.error = ""
        self.stamp = 0.0

    def view(self) -> dict[str, Any]:
        out: dict[str, Any] = {"system": self.system, "topic": self.name,
                               "type": self.type_name, "ros_type": self.ros_name,
                               "kind": self.kind, "messages": self.received,
                               "stamp": self.stamp, "error": self.error}
        if self.kind == "number":
            out["series"] = list(self.series)
            out["value"] = self.series[-1][1] if self.series else None
        elif self.kind == "image":
            out["value"] = None
            out["image_seq"] = self.decoded if self.image else 0
        else:
            out["value"] = self.value
        return out


class TopicSampler:
    """Follows topics of running systems; ``views()`` gives their latest values.

    Args:
        rate: samples per second per topic (bounded by :data:`MAX_RATE`).
        on_sample: called from the sampling thread with the views that changed.
    """

    def __init__(self, rate: float = DEFAULT_RATE,
                 on_sample: Callable[[list[dict[str, Any]]], Any] | None = None) -> None:
        self.rate = check_rate(rate, what="topic sampling rate", maximum=MAX_RATE)
        self.on_sample = on_sample
        self._own = OwnNode(f"_sugar_ui_sampler_{id(self) & 0xFFFF:x}", "sugar-ui-topics")
        self.node = self._own.node
        self._topics: dict[tuple[str, str], _Topic] = {}
        self._lock = threading.Lock()
        self._running = True
        self._sample_thread = threading.Thread(target=self._sample_loop,
                                               name="sugar-ui-sample", daemon=True)
        self._sample_thread.start()

    def follow(self, system: str, name: str, type_name: str) -> None:
        """Follow topic ``name`` of ``system`` (``type_name`` as in the system file).

        Raises:
            SugarcoatError: the type is unknown here (the view shows the error instead).
        """
        from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

        from sugarcoat.io.introspection import ros_name_of
        from sugarcoat.io.supported_types import get_type

        key = (system, name)
        with self._lock:
            if key in self._topics or len(self._topics) >= MAX_TOPICS:
                return
        msg_cls = get_type(type_name).get_ros_type()
        topic = _Topic(system, name, type_name, msg_cls, ros_name_of(msg_cls))
        qos = QoSProfile(depth=1, history=HistoryPolicy.KEEP_LAST,
                         reliability=ReliabilityPolicy.BEST_EFFORT)

        def on_raw(data: bytes, t: _Topic = topic) -> None:
            t.raw = data
            t.received += 1

        self.node.create_subscription(msg_cls, name, on_raw, qos, raw=True)
        with self._lock:
            self._topics[key] = topic

    def _decode(self, t: _Topic, raw: bytes) -> None:
        from rclpy.serialization import deserialize_message

        from sugarcoat.io.msg_dict import msg_to_dict

        msg = deserialize_message(raw, t.msg_cls)
        t.stamp = time.time()
        t.error = ""
        if t.kind == "number":
            v = float(msg.data)
            t.series.append((round(t.stamp, 3), v if math.isfinite(v) else 0.0))
        elif t.kind == "text":
            t.value = str(msg.data)[:MAX_FIELDS_JSON]
        elif t.kind == "image":
            if t.ros_name.endswith("CompressedImage"):
                t.image = compressed_image(msg)
            elif t.ros_name.endswith("OccupancyGrid"):
                t.image = ("image/png", grid_png(msg))
            else:
                t.image = ("image/png", image_png(msg))
        else:
            data = msg_to_dict(msg)
            text = json.dumps(data, default=str)
            t.value = data if len(text) <= MAX_FIELDS_JSON else {
                "_truncated": f"fields of {len(text)} bytes left out"}

    def _sample_loop(self) -> None:
        period = 1.0 / self.rate
        while self._running:
            start = time.monotonic()
            changed = []
            with self._lock:
                topics = list(self._topics.values())
            for t in topics:
                if t.received == t.decoded or t.raw is None:
                    continue
                raw, t.decoded = t.raw, t.received
                try:
                    self._decode(t, raw)
                except Exception as exc:  # noqa: BLE001 - a peer's message is input
                    t.error = f"{type(exc).__name__}: {exc}"[:300]
                changed.append(t.view())
            if changed and self.on_sample is not None:
                self.on_sample(changed)
            time.sleep(max(0.0, period - (time.monotonic() - start)))

    def views(self, system: str) -> list[dict[str, Any]]:
        """The latest value of each followed topic of ``system``."""
        with self._lock:
            return [t.view() for (s, _), t in sorted(self._topics.items()) if s == system]

    def image(self, system: str, name: str) -> tuple[str, bytes] | None:
        """``(media type, bytes)`` of the latest picture on topic ``name``, if any."""
        with self._lock:
            t = self._topics.get((system, name))
        return t.image if t is not None else None

    def close(self) -> None:
        """Stop sampling and spinning; destroy the node and the context."""
        if not self._running:
            return
        self._running = False
        self._own.stop_spinning()
        self._sample_thread.join(timeout=2.0)
        self._own.close()
