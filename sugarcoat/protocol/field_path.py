"""Field paths: where a value sits inside a message (``pose.position.x``, ``data[0]``).

One grammar, written once: a field name, then ``.name`` or ``[index]`` steps,
``name(.name|[index])*`` (names are identifiers; an index is an integer, negative ones
counting from the end as in Python; the text around is stripped, nothing inside). The
empty text is the empty path (the message itself). Conditions, live values, message
introspection, the system-file checker and the scenario reports parse and print paths
with these functions.

Example:
    >>> parse_path("poses[3].pose.position.x")
    ('poses', 3, 'pose', 'position', 'x')
    >>> format_path(("poses", 3, "pose"))
    'poses[3].pose'
    >>> split_ref("/robot/odom.pose.x")
    ('/robot/odom', ('pose', 'x'))
    >>> join_ref("battery", ("data", 0))
    'battery.data[0]'
"""

from __future__ import annotations

import re
from collections.abc import Iterable

from sugarcoat.errors import ConditionError

__all__ = ["NAME", "PathT", "format_path", "join_ref", "parse_path", "split_ref"]

PathT = tuple[str | int, ...]
"""A field path: names and integer indices (``("pose", "position", "x")``)."""

NAME = r"[A-Za-z_][A-Za-z0-9_]*"
"""A field name."""

_STEP = re.compile(rf"\.?({NAME})|\[(-?\d+)\]")
_REF = re.compile(r"^([^.\[]+)([.\[].*)?$")


def parse_path(text: str) -> PathT:
    """``"pose.pose.position.x"`` / ``"data[0]"`` → the path tuple (``""`` → ``()``).

    Raises:
        ConditionError: the text is not a field path (the message says at which character).
    """
    text = str(text).strip()
    out: list[str | int] = []
    pos = 0
    while pos < len(text):
        m = _STEP.match(text, pos)
        if m is None or (pos == 0 and text.startswith(".")):
            raise ConditionError(
                f"malformed field path {text!r} at character {pos}",
                path=text,
                expected="name(.name|[index])*",
                got=text,
            )
        out.append(m[1] if m[1] is not None else int(m[2]))
        pos = m.end()
    return tuple(out)


def format_path(path: Iterable[str | int]) -> str:
    """``("data", 0, "x")`` → ``"data[0].x"`` (``()`` → ``""``)."""
    out = ""
    for step in path:
        out += f"[{step}]" if isinstance(step, int) else (f".{step}" if out else str(step))
    return out


def join_ref(topic: str, path: Iterable[str | int]) -> str:
    """A topic and a path in one reference: ``battery.data[0]`` (the topic alone for ``()``)."""
    return topic + "".join(f"[{s}]" if isinstance(s, int) else f".{s}" for s in path)


def split_ref(ref: str) -> tuple[str, PathT]:
    """``"topic.field.path"`` → ``("topic", path)``: the topic is everything before the first
    ``.`` or ``[`` (it may be a ROS name with ``/``).

    Raises:
        ConditionError: no topic, a separator without a field, or a malformed path.
    """
    m = _REF.match(ref.strip())
    if m is None:
        raise ConditionError(f"malformed field reference {ref!r}", got=ref,
                             expected="topic.field.path")
    rest = m[2] or ""
    path = parse_path(rest[1:] if rest.startswith(".") else rest)
    if rest and not path:
        raise ConditionError(f"malformed field reference {ref!r}: no field after the topic",
                             got=ref, expected="topic.field.path")
    return m[1], path
