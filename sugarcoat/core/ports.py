"""Port declarations: the inputs and outputs a component class accepts (upstream's
``AllowedTopics``).

A component class declares ``allowed_inputs`` / ``allowed_outputs`` as a list of
:class:`AllowedTopics` (or a ``{key: AllowedTopics}`` dict, upstream's form): for each port
``key``, the message types it accepts and how many topics it takes (``number_required``
at least, up to ``number_required + number_optional``). ``None`` (the default) accepts
anything. Topics are matched to ports in order (a topic goes to the first port accepting
its type that still needs one, else to the first that may take one more).

:func:`check_ports` is pure (no rclpy): the constructor of
:class:`~sugarcoat.core.component.BaseComponent` raises on the first problem, and
``sugar validate`` reports each at the topic's location.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import attrs

from sugarcoat.errors import ComponentError

__all__ = ["AllowedTopics", "PortIssue", "check_ports", "declared_ports", "raise_port_issues"]


def _names(value: Any) -> tuple[str, ...]:
    items = value if isinstance(value, list | tuple) else [value]
    out = []
    for t in items:
        out.append(t if isinstance(t, str) else getattr(t, "__name__", str(t)))
    return tuple(out)


@attrs.frozen
class AllowedTopics:
    """One port: ``key``, accepted message ``types`` (registered names, ROS names or
    SupportedType classes), ``number_required`` and ``number_optional`` topics."""

    key: str
    types: tuple[str, ...] = attrs.field(converter=_names)
    number_required: int = 1
    number_optional: int = 0

    def __attrs_post_init__(self) -> None:
        if self.number_required < 0 or self.number_optional < 0 or not self.types:
            raise ComponentError(f"port {self.key!r}: counts must be >= 0 and types given",
                                 path=self.key, got=(self.number_required,
                                                     self.number_optional, self.types))

    @property
    def maximum(self) -> int:
        """How many topics the port takes at most."""
        return self.number_required + self.number_optional

    def ros_names(self) -> set[str]:
        """The accepted types as ROS names (``std_msgs/msg/Float32``)."""
        from sugarcoat.io.supported_types import get_type

        return {get_type(t).ros_name() for t in self.types}

    def describe(self) -> str:
        """``key: Float32 (1 required, 1 optional)``."""
        counts = f"{self.number_required} required"
        if self.number_optional:
            counts += f", {self.number_optional} optional"
        return f"{self.key}: {' | '.join(self.types)} ({counts})"

    def to_dict(self) -> dict[str, Any]:
        """JSON-friendly (``sugar components --format json``)."""
        return {"key": self.key, "types": list(self.types),
                "number_required": self.number_required,
                "number_optional": self.number_optional}


@attrs.frozen
class PortIssue:
    """A problem: ``index`` of the topic (None: a missing required topic), the message,
    what was expected and what was found."""

    index: int | None
    message: str
    expected: str
    got: Any


def declared_ports(value: Any) -> list[AllowedTopics] | None:
    """The declaration as a list (a dict's keys name the ports)."""
    if value is None:
        return None
    if isinstance(value, Mapping):
        return [attrs.evolve(p, key=str(k)) if p.key != k else p for k, p in value.items()]
    return list(value)


def check_ports(ports: Any, types: Sequence[str], direction: str) -> list[PortIssue]:
    """Issues of ``types`` (the ROS type name of each topic, in order) against ``ports``.

    Args:
        ports: the class's declaration (None: anything goes).
        types: ROS names of the given topics' message types.
        direction: ``input`` or ``output`` (for the messages).
    """
    declared = declared_ports(ports)
    if declared is None:
        return []
    accepted = [(p, p.ros_names()) for p in declared]
    counts = {p.key: 0 for p in declared}
    issues: list[PortIssue] = []
    allowed = sorted({n for _, names in accepted for n in names})
    for i, ros_type in enumerate(types):
        fits = [p for p, names in accepted if ros_type in names]
        port = next((p for p in fits if counts[p.key] < p.number_required), None) or \
            next((p for p in fits if counts[p.key] < p.maximum), None)
        if port is None:
            if fits:
                issues.append(PortIssue(i, f"one {direction} too many of type {ros_type} "
                                        f"(port {fits[0].describe()})",
                                        f"at most {sum(p.maximum for p in fits)}", ros_type))
            else:
                issues.append(PortIssue(i, f"{direction} type {ros_type} is not accepted by "
                                        "the component's ports", " | ".join(allowed),
                                        ros_type))
            continue
        counts[port.key] += 1
    for p in declared:
        if counts[p.key] < p.number_required:
            issues.append(PortIssue(None, f"missing {direction} for port {p.describe()}",
                                    f"{p.number_required} topic(s) of {' | '.join(p.types)}",
                                    counts[p.key]))
    return issues


def raise_port_issues(name: str, class_name: str, inputs: Sequence[Any],
                      outputs: Sequence[Any], allowed_inputs: Any, allowed_outputs: Any
                      ) -> None:
    """A component's inputs/outputs against its class's port declarations.

    Raises:
        ComponentError: the first issue, with the port's path and the class that declares it.
    """
    for direction, topics, ports in (("input", inputs, allowed_inputs),
                                     ("output", outputs, allowed_outputs)):
        names = [t.msg_type.ros_name() for t in topics]
        for issue in check_ports(ports, names, direction):
            where = f"{direction}s" + (f"[{issue.index}]" if issue.index is not None else "")
            raise ComponentError(
                f"{name}: {issue.message}", path=f"{name}.{where}",
                expected=issue.expected, got=issue.got,
                hint=f"{class_name} declares its ports in {direction}s",
            )
