"""Health levels of a component, their names, and the fallback level each one runs.

The levels are those of ``sugarcoat_interfaces/ComponentStatus`` (0 healthy ... 4 general
failure). Their names are spelled as the system-file contract spells them
(``docs/system-file.md``: ``on_component_fail``; the scenario ``status`` steps, the control
plane's ``health`` field): ``component_fail``, never ``component_failure``.

Example:
    >>> LEVEL_NAMES[2], LEVELS["component_fail"], FALLBACK_BY_LEVEL[2]
    ('component_fail', 2, 'on_component_fail')
    >>> health_name(None)
    'unknown'
"""

from __future__ import annotations

__all__ = [
    "ALGORITHM_FAIL",
    "COMPONENT_FAIL",
    "FALLBACK_BY_LEVEL",
    "FALLBACK_LEVELS",
    "GENERAL_FAIL",
    "HEALTHY",
    "LEVELS",
    "LEVEL_NAMES",
    "SYSTEM_FAIL",
    "UNKNOWN",
    "health_name",
]

HEALTHY = 0
ALGORITHM_FAIL = 1
COMPONENT_FAIL = 2
SYSTEM_FAIL = 3
GENERAL_FAIL = 4

LEVEL_NAMES: dict[int, str] = {
    HEALTHY: "healthy",
    ALGORITHM_FAIL: "algorithm_fail",
    COMPONENT_FAIL: "component_fail",
    SYSTEM_FAIL: "system_fail",
    GENERAL_FAIL: "general_fail",
}
"""Level → its name."""

LEVELS: dict[str, int] = {name: level for level, name in LEVEL_NAMES.items()}
"""Name → level (a scenario's ``status: {level: NAME}``)."""

UNKNOWN = "unknown"
"""The health of a component nobody heard from."""

FALLBACK_LEVELS: tuple[str, ...] = (
    "on_any_fail", "on_component_fail", "on_algorithm_fail", "on_system_fail", "on_giveup")
"""The fallback keys of a component, in the order the system file documents (and the graph
draws) them."""

FALLBACK_BY_LEVEL: dict[int, str] = {
    ALGORITHM_FAIL: "on_algorithm_fail",
    COMPONENT_FAIL: "on_component_fail",
    SYSTEM_FAIL: "on_system_fail",
}
"""The level-specific fallback a failure runs first (else ``on_any_fail``)."""


def health_name(level: int | None) -> str:
    """The name of ``level`` (:data:`UNKNOWN` for None or a level out of the table)."""
    if level is None:
        return UNKNOWN
    return LEVEL_NAMES.get(int(level), UNKNOWN)
