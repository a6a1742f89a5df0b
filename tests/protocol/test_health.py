"""Health levels and their names (pure: no ROS)."""

from __future__ import annotations

from pathlib import Path

import pytest

from sugarcoat.protocol.health import (
    FALLBACK_BY_LEVEL,
    FALLBACK_LEVELS,
    LEVEL_NAMES,
    LEVELS,
    health_name,
)

# level -> name, fallback run first
TABLE = [
    (0, "healthy", None),
    (1, "algorithm_fail", "on_algorithm_fail"),
    (2, "component_fail", "on_component_fail"),
    (3, "system_fail", "on_system_fail"),
    (4, "general_fail", None),
]


@pytest.mark.parametrize(("level", "name", "fallback"), TABLE)
def test_level_table(level: int, name: str, fallback: str | None) -> None:
    assert LEVEL_NAMES[level] == name
    assert LEVELS[name] == level
    assert health_name(level) == name
    assert FALLBACK_BY_LEVEL.get(level) == fallback


@pytest.mark.parametrize("level", [None, -1, 5, 99])
def test_unknown_levels(level: int | None) -> None:
    assert health_name(level) == "unknown"


def test_a_level_fallback_is_spelled_after_its_level() -> None:
    for level, key in FALLBACK_BY_LEVEL.items():
        assert key == f"on_{LEVEL_NAMES[level]}"
    assert set(FALLBACK_BY_LEVEL.values()) < set(FALLBACK_LEVELS)


def test_levels_match_component_status() -> None:
    msg = pytest.importorskip("sugarcoat_interfaces.msg").ComponentStatus
    assert (msg.HEALTHY, msg.FAILURE_ALGORITHM_LEVEL, msg.FAILURE_COMPONENT_LEVEL,
            msg.FAILURE_SYSTEM_LEVEL, msg.GENERAL_FAILURE) == tuple(LEVEL_NAMES)


def test_the_contract_documents_these_names() -> None:
    """docs/system-file.md spells the fallback keys; docs/control-plane.md the health field."""
    root = Path(__file__).resolve().parents[2]
    system_file = (root / "docs" / "system-file.md").read_text()
    control = (root / "docs" / "control-plane.md").read_text()
    for key in FALLBACK_LEVELS:
        assert f"`{key}`" in system_file, key
    assert "|".join(LEVEL_NAMES.values()) in control
    for doc in (system_file, control):
        assert "_failure" not in doc
