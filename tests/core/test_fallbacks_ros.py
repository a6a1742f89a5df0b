"""Fallbacks on real ROS: the runner ticks at fallback_rate only while failing."""

from __future__ import annotations

import time

import pytest

from sugarcoat.core.fallbacks import ComponentFallbacks, Fallback
from sugarcoat.demo.flaky import FlakyComponent
from tests.core.component_harness import Spinner, wait_for

pytestmark = pytest.mark.ros


def test_fallback_heals_and_timer_idles_when_healthy(ros_context) -> None:
    comp = FlakyComponent("fb_flaky", config={"fail_after": 0.0, "fallback_rate": 20.0},
                          context=ros_context)
    attempts: list[float] = []

    def fix_on_third() -> bool:
        attempts.append(time.monotonic())
        return len(attempts) >= 3 and comp.fix()

    comp.fallbacks = ComponentFallbacks(on_component_fail=Fallback(fix_on_third, max_retries=5))
    with Spinner(ros_context, comp):
        comp.trigger_configure()
        comp.trigger_activate()
        runner = comp.fallback_runner
        assert runner is not None and not runner.timer_running  # healthy: idle
        time.sleep(0.2)
        assert attempts == []
        assert comp.fail_now()
        assert comp.health_status.is_component_fail
        assert wait_for(lambda: comp.health_status.is_healthy, 3)
        assert len(attempts) == 3 and comp.fixes == 1
        gap = (attempts[2] - attempts[0]) / 2
        assert 0.03 < gap < 0.2, gap  # ~50 ms at 20 Hz
        assert wait_for(lambda: not runner.timer_running, 1)
        assert runner.attempts("on_component_fail") == 0  # counters reset on recovery


def test_giveup_runs_after_retries(ros_context) -> None:
    comp = FlakyComponent("fb_giveup", config={"fail_after": 0.0, "fallback_rate": 50.0},
                          context=ros_context)
    tried: list[str] = []
    comp.fallbacks = ComponentFallbacks(
        on_any_fail=Fallback(lambda: tried.append("any") or False, max_retries=2),
        on_giveup=Fallback(lambda: tried.append("giveup") or False, max_retries=1),
    )
    with Spinner(ros_context, comp):
        comp.trigger_configure()
        comp.trigger_activate()
        comp.fail_now()
        assert wait_for(lambda: len(tried) == 3, 3)
        assert wait_for(lambda: not comp.fallback_runner.timer_running, 1)
        time.sleep(0.1)
        assert tried == ["any", "any", "giveup"]
        assert comp.fallback_runner.given_up and comp.health_status.is_component_fail


def test_restart_as_fallback_from_data_form(ros_context) -> None:
    comp = FlakyComponent("fb_restart", config={"fail_after": 0.2, "fallback_rate": 20.0,
                                                "loop_rate": 50.0},
                          fallbacks={"on_component_fail": {"do": "restart"}},
                          context=ros_context)
    activations: list[float] = []
    original = comp.custom_on_activate

    def counting() -> None:
        activations.append(time.monotonic())
        original()

    comp.custom_on_activate = counting  # type: ignore[method-assign]
    with Spinner(ros_context, comp):
        assert comp.start()
        assert wait_for(lambda: len(activations) >= 3, 5)  # fails, restarts, fails again...
        assert comp.lifecycle_state == "active"
        assert comp.fixes == 0
        gaps = [b - a for a, b in zip(activations, activations[1:], strict=False)]
        assert all(g >= 0.19 for g in gaps), gaps  # each activation fails after fail_after
