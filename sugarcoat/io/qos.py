"""QoS settings of a topic, validated; turned into an rclpy QoSProfile on demand."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import attrs

from sugarcoat.errors import TopicError

__all__ = ["DURABILITY", "HISTORY", "QoSConfig", "RELIABILITY"]

HISTORY = ("keep_last", "keep_all")
RELIABILITY = ("reliable", "best_effort")
DURABILITY = ("volatile", "transient_local")
MAX_DEPTH = 1000


def _choice(options: tuple[str, ...]) -> Any:
    def convert(value: Any) -> Any:
        if isinstance(value, str):
            norm = value.strip().lower().replace("-", "_")
            return norm if norm in options else value
        return value

    return convert


def _check_choice(options: tuple[str, ...]) -> Any:
    def check(inst: Any, attribute: attrs.Attribute, value: Any) -> None:
        if value not in options:
            raise TopicError(
                f"invalid QoS {attribute.name} {value!r}",
                path=f"qos.{attribute.name}",
                expected=" | ".join(options),
                got=value,
            )

    return check


def _check_depth(inst: Any, attribute: attrs.Attribute, value: Any) -> None:
    if isinstance(value, bool) or not isinstance(value, int):
        raise TopicError("QoS depth must be an integer", path="qos.depth", expected="int",
                         got=value)
    if not 0 <= value <= MAX_DEPTH:
        raise TopicError("QoS depth out of range", path="qos.depth",
                         expected=f"0..{MAX_DEPTH}", got=value)


@attrs.frozen
class QoSConfig:
    """A topic's QoS.

    Attributes:
        depth: queue size for ``keep_last`` (0..1000).
        history: ``keep_last`` | ``keep_all``.
        reliability: ``reliable`` | ``best_effort``.
        durability: ``volatile`` | ``transient_local``.

    Strings are matched case-insensitively with ``-`` as ``_`` (``KEEP-LAST`` works).
    Instances are immutable (use ``attrs.evolve`` to change one) and hashable.

    Raises:
        TopicError: a value out of range or not one of the choices (``path`` names it).
    """

    depth: int = attrs.field(default=10, validator=_check_depth)
    history: str = attrs.field(default="keep_last", converter=_choice(HISTORY),
                               validator=_check_choice(HISTORY))
    reliability: str = attrs.field(default="reliable", converter=_choice(RELIABILITY),
                                   validator=_check_choice(RELIABILITY))
    durability: str = attrs.field(default="volatile", converter=_choice(DURABILITY),
                                  validator=_check_choice(DURABILITY))

    def to_ros(self) -> Any:
        """The equivalent ``rclpy.qos.QoSProfile`` (imports rclpy)."""
        from rclpy.qos import (
            DurabilityPolicy,
            HistoryPolicy,
            QoSProfile,
            ReliabilityPolicy,
        )

        return QoSProfile(
            history=HistoryPolicy.KEEP_LAST if self.history == "keep_last"
            else HistoryPolicy.KEEP_ALL,
            depth=self.depth,
            reliability=ReliabilityPolicy.RELIABLE if self.reliability == "reliable"
            else ReliabilityPolicy.BEST_EFFORT,
            durability=DurabilityPolicy.VOLATILE if self.durability == "volatile"
            else DurabilityPolicy.TRANSIENT_LOCAL,
        )

    def to_dict(self) -> dict[str, Any]:
        """``{"depth", "history", "reliability", "durability"}``."""
        return attrs.asdict(self)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any] | None, *, path: str = "qos") -> QoSConfig:
        """Build from a dict; unknown keys are errors.

        Args:
            data: the QoS mapping (``None`` → defaults).
            path: prefix of error paths, e.g. ``topics.cmd_vel.qos``.

        Raises:
            TopicError: unknown key or invalid value (``path`` set).
        """
        if data is None:
            return cls()
        if isinstance(data, QoSConfig):
            return data
        if not isinstance(data, Mapping):
            raise TopicError("QoS must be a mapping", path=path, expected="dict", got=data)
        known = [f.name for f in attrs.fields(cls)]
        for key in data:
            if key not in known:
                raise TopicError(f"unknown QoS key {key!r}", path=f"{path}.{key}",
                                 expected=" | ".join(known), got=key)
        try:
            return cls(**dict(data))
        except TopicError as exc:
            exc.path = f"{path}{exc.path[3:]}" if exc.path and exc.path.startswith("qos") \
                else exc.path
            raise
