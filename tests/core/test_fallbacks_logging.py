"""Fallbacks and every variable-level log site on real rclpy loggers.

rclpy binds a logging call site to the first severity used there ("Logger severity cannot be
changed between calls"); a site that logs at a level chosen at run time must go through
:func:`sugarcoat.logs.log_at`. These tests log from every such site at every level, in an
order that changes the level between calls, and run the two fallback scenarios that broke.
"""

from __future__ import annotations

import ast
import itertools
import threading
import time
from pathlib import Path
from typing import Any

import pytest

import sugarcoat
from sugarcoat import actions
from sugarcoat.core.action import ActionContext
from sugarcoat.core.fallback_runner import FallbackRunner
from sugarcoat.core.fallbacks import ComponentFallbacks, Fallback
from sugarcoat.core.status import Status
from sugarcoat.demo.flaky import FlakyComponent, FlakyConfig
from sugarcoat.logs import LOG_LEVELS, log_at
from tests.core.component_harness import Spinner, wait_for

LEVELS = list(LOG_LEVELS)  # debug info warn warning error fatal


def _switching_order() -> list[str]:
    """Every level after every other one (so each site sees a change of level)."""
    return [lvl for pair in itertools.permutations(LEVELS, 2) for lvl in pair]


def test_no_dynamic_level_logging_call_in_the_package() -> None:
    """``getattr(logger, level)(...)`` is the bug class: none left in sugarcoat/."""
    root = Path(sugarcoat.__file__).parent
    offenders = []
    for path in root.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Call) and \
                    isinstance(node.func.func, ast.Name) and node.func.func.id == "getattr" \
                    and "log" in ast.unparse(node.func.args[0]).lower():
                offenders.append(f"{path.relative_to(root)}:{node.lineno}")
    assert offenders == [], offenders


@pytest.mark.ros
def test_log_at_every_level_on_an_rclpy_logger(ros_context) -> None:
    from rclpy.node import Node

    node = Node("log_at_levels", context=ros_context)
    try:
        logger = node.get_logger()
        for level in _switching_order():
            log_at(logger, level, f"log_at {level}")
    finally:
        node.destroy_node()


@pytest.mark.ros
def test_every_variable_level_site_logs_at_every_level(ros_context) -> None:
    """The two sites: the fallback runner's messages and the ``log`` system action."""
    from rclpy.node import Node

    node = Node("log_sites", context=ros_context)
    try:
        runner = FallbackRunner(ComponentFallbacks(), Status(), logger=node.get_logger())
        ctx = ActionContext(node)
        for level in _switching_order():
            runner._say(level, f"runner {level}")
            act = actions.log(f"action {level}", level=level)
            act.bind(ctx)
            assert act() == f"action {level}"
            child = actions.log(f"child {level}", level=level, logger_name="sub")
            child.bind(ctx)
            assert child() == f"child {level}"
    finally:
        node.destroy_node()


class _Healer(FlakyComponent):
    """Flaky without its own fault timer; counts the calls of two fixes."""

    def __init__(self, name: str, config: FlakyConfig | None = None, **kwargs: Any) -> None:
        super().__init__(name, config=config, **kwargs)
        self.calls: list[str] = []

    def fix_raise(self) -> bool:
        self.calls.append("raise")
        raise RuntimeError("fix_raise: no luck")

    def fix_true(self) -> bool:
        self.calls.append("true")
        return True


def test_a_raising_fix_then_a_working_one_recovers(ros_context) -> None:
    comp = _Healer("fb_log_heal", config={"fail_after": 0.0, "fallback_rate": 20.0},
                   context=ros_context)
    comp.fallbacks = ComponentFallbacks(on_algorithm_fail=Fallback(
        [comp.fix_raise, comp.fix_true], max_retries=1))
    with Spinner(ros_context, comp):
        comp.trigger_configure()
        comp.trigger_activate()
        comp.health_status.set_fail_algorithm(["algo"], msg="test")
        assert wait_for(lambda: comp.health_status.is_healthy, 5), comp.health_status.value
        assert comp.calls == ["raise", "true"]
        assert wait_for(lambda: not comp.fallback_runner.timer_running, 1)
        assert comp.health_status.is_healthy
        assert not comp.fallback_runner.given_up


def test_on_giveup_log_runs_once(ros_context) -> None:
    """Two failed attempts, give-up, then the give-up log once (not at every tick); the
    failure stays reported."""
    from rcl_interfaces.msg import Log
    from rclpy.node import Node

    comp = FlakyComponent("fb_log_giveup", config={"fail_after": 0.0, "fallback_rate": 20.0},
                          context=ros_context)
    attempts: list[float] = []
    comp.fallbacks = ComponentFallbacks(
        on_component_fail=Fallback(lambda: attempts.append(time.monotonic()) or False,
                                   max_retries=2),
        on_giveup=Fallback.from_dict({"do": {"action": "log", "msg": "driver gave up"}}),
    )
    listener = Node("fb_log_listener", context=ros_context)
    seen: list[str] = []
    lock = threading.Lock()

    def on_log(msg: Any) -> None:
        if msg.msg == "driver gave up":
            with lock:
                seen.append(msg.name)

    listener.create_subscription(Log, "/rosout", on_log, 100)
    with Spinner(ros_context, comp, listener):
        comp.trigger_configure()
        comp.trigger_activate()
        assert comp.fail_now()
        assert wait_for(lambda: seen, 5), "the give-up log never came"
        runner = comp.fallback_runner
        assert wait_for(lambda: not runner.timer_running, 2)
        # a 1 s window at 20 Hz: 20 more give-up logs if it kept running
        assert not wait_for(lambda: len(seen) > 1, 1.0), seen
        assert len(attempts) == 2
        assert runner.given_up and comp.health_status.is_component_fail
