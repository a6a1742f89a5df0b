"""A failed configure/activate sets the failure status, runs the fallbacks, is retried."""

from __future__ import annotations

from typing import Any

import pytest

from sugarcoat.config import BaseComponentConfig
from sugarcoat.core import BaseComponent, ComponentFallbacks, Fallback
from sugarcoat.utils import component_action
from tests.core.component_harness import Spinner, wait_for

pytestmark = pytest.mark.ros


class FailsFirst(BaseComponent):
    """``configure``/``activate`` raise the first ``fail_times`` times."""

    def __init__(self, component_name: str, where: str, fail_times: int, **kw: Any) -> None:
        super().__init__(component_name, config=BaseComponentConfig(fallback_rate=20.0), **kw)
        self.where, self.fail_times, self.attempts = where, fail_times, 0
        self.fallback_calls = 0

    def _maybe_fail(self, hook: str) -> None:
        if hook == self.where:
            self.attempts += 1
            if self.attempts <= self.fail_times:
                raise RuntimeError(f"{hook} attempt {self.attempts} fails")

    def custom_on_configure(self) -> None:
        self._maybe_fail("configure")

    def custom_on_activate(self) -> None:
        self._maybe_fail("activate")

    @component_action
    def note(self) -> bool:
        self.fallback_calls += 1
        return False  # never heals by itself: the transition retry does


@pytest.mark.parametrize("where", ["configure", "activate"])
def test_failed_transition_reports_runs_fallbacks_and_is_retried(where, ros_context) -> None:
    comp = FailsFirst(f"retry_{where}", where, fail_times=2, context=ros_context)
    comp.fallbacks = ComponentFallbacks(on_component_fail=Fallback(comp.note))
    seen: list[str] = []
    comp.health_status.on_change(lambda *_: seen.append(comp.health_status.message))
    with Spinner(ros_context, comp):
        if where == "activate":
            assert comp.trigger_configure() is not None and comp.lifecycle_state == "inactive"
        assert comp.start() is False
        assert comp.health_status.is_component_fail
        assert f"{where} failed: RuntimeError" in comp.health_status.message
        target = "inactive" if where == "configure" else "active"
        assert wait_for(lambda: comp.lifecycle_state == target, timeout=10.0)
        assert comp.attempts == 3                      # two failures, then the retry works
        assert wait_for(lambda: comp.health_status.is_healthy, timeout=5.0)
        assert comp.fallback_calls >= 1                # the fallbacks ran meanwhile
    assert any(m and m.startswith(f"{where} failed") for m in seen)


def test_retries_are_bounded(ros_context) -> None:
    comp = FailsFirst("retry_bounded", "configure", fail_times=100, context=ros_context)
    comp.transition_retries = 2
    with Spinner(ros_context, comp):
        assert comp.start() is False
        assert wait_for(lambda: comp.attempts >= 3, timeout=10.0)
        assert not wait_for(lambda: comp.attempts > 3, timeout=1.0)  # 1 + 2 retries
        assert comp.lifecycle_state == "unconfigured" and comp.health_status.is_component_fail
