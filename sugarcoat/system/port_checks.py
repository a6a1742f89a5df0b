"""``sugar validate``: a component's inputs/outputs against its class's port declarations
(:mod:`sugarcoat.core.ports`), each problem at the topic's location."""

from __future__ import annotations

from typing import Any

__all__ = ["check_component_ports"]


def check_component_ports(checker: Any, cls: type,
                          typed: dict[str, list[tuple[tuple[Any, ...], str | None]]],
                          path: tuple[Any, ...]) -> None:
    """Report port problems of one component (topics of unknown type are skipped)."""
    from sugarcoat.core.ports import check_ports

    for direction, attr in (("inputs", "allowed_inputs"), ("outputs", "allowed_outputs")):
        ports = getattr(cls, attr, None)
        if ports is None:
            continue
        items = typed.get(direction, [])
        if any(t is None for _, t in items):
            continue  # an unknown topic/type is reported already
        for issue in check_ports(ports, [t for _, t in items if t], direction[:-1]):
            where = items[issue.index][0] if issue.index is not None else path + (direction,)
            checker.error(where, issue.message,
                          f"{cls.__name__} accepts {issue.expected}", stage="types")
