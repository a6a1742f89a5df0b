"""The suite's hypothesis profile (tests/conftest.py): no wall-clock deadline, no health
check that depends on the machine's load, a fixed derandomised seed in CI."""

from __future__ import annotations

import os
import time

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

_draws = {"n": 0}


def _slow_at_first(x: int) -> int:
    """The first draws are slow, as on a loaded 2-core machine (generation > 1 s)."""
    _draws["n"] += 1
    if _draws["n"] <= 12:
        time.sleep(0.12)
    return x


def test_the_suite_profile_is_loaded() -> None:
    current = settings.default
    assert current.deadline is None
    assert HealthCheck.too_slow in current.suppress_health_check
    assert current.derandomize == bool(os.environ.get("CI"))


@given(st.builds(_slow_at_first, st.integers()))
def test_slow_generation_under_load_is_not_a_failure(x: int) -> None:
    time.sleep(0.001)
    assert isinstance(x, int)
