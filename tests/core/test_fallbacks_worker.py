"""With a node, a fallback's system actions run in a worker thread (core.fallback_runner):
the executor thread that ticks is never blocked by an action waiting for a ROS reply.

Pure units (the node is only a marker here: no timer is started); the end-to-end version,
on real systems in both modes, is tests/launch/test_fallback_targets.py.
"""

from __future__ import annotations

import threading

import pytest

from sugarcoat.core import fallback_runner
from sugarcoat.core.fallback_runner import FallbackRunner, TickResult, needs_worker
from sugarcoat.core.fallbacks import ComponentFallbacks, Fallback, MethodRef, SpecRef
from sugarcoat.core.status import Status
from sugarcoat.testing import wait_until


class Blocking:
    """A system action (``is_system_action``) that runs until released."""

    is_system_action = True

    def __init__(self, result: object = True) -> None:
        self.result = result
        self.release = threading.Event()
        self.started = threading.Event()
        self.threads: list[str] = []

    def __call__(self) -> object:
        self.threads.append(threading.current_thread().name)
        self.started.set()
        assert self.release.wait(10)
        if isinstance(self.result, Exception):
            raise self.result
        return self.result


def _ended(r: FallbackRunner):  # noqa: ANN202
    """True once no worker thread of ``r`` runs (named ``fallback-<id>-<level>``)."""
    prefix = f"fallback-{id(r):x}-"
    return lambda: not any(t.name.startswith(prefix) for t in threading.enumerate())


def _runner(**fbs: Fallback) -> tuple[FallbackRunner, Status]:
    status = Status()
    return FallbackRunner(ComponentFallbacks(**fbs), status, node=object()), status


def test_system_actions_need_a_worker_and_own_methods_do_not() -> None:
    assert needs_worker(SpecRef({"action": "restart", "component": "battery"}))
    assert needs_worker(Blocking())
    assert not needs_worker(MethodRef("restart"))
    assert not needs_worker(lambda: True)


def test_a_system_action_runs_off_the_ticking_thread_and_recovers() -> None:
    act = Blocking(True)
    r, s = _runner(on_component_fail=Fallback(act, max_retries=2))
    s.set_fail_component(["c"])
    assert r.tick() == TickResult("running", "on_component_fail", 0)  # returns at once
    assert act.started.wait(5)
    assert act.threads != [threading.current_thread().name]
    assert r.tick() == TickResult("running", "on_component_fail", 0)  # no second attempt
    assert r.attempts("on_component_fail") == 1
    act.release.set()
    assert wait_until(lambda: s.is_healthy, 5)  # the worker applied "recovered"
    assert not r.attempt_running and r.tick() == TickResult("healthy")


def test_failed_worker_attempts_count_and_give_up_in_order() -> None:
    act, give = Blocking(False), Blocking(True)
    act.release.set()
    give.release.set()
    r, s = _runner(on_component_fail=Fallback(act, max_retries=2),
                   on_giveup=Fallback([give]))
    s.set_fail_component(["c"])
    outcomes = []
    for _ in range(5):
        assert wait_until(_ended(r), 5)
        outcomes.append(r.tick()[:2])
    # two attempts; giving up starts on_giveup in the same tick; it is done, then exhausted
    assert outcomes == [("running", "on_component_fail"), ("running", "on_component_fail"),
                        ("running", "on_giveup"), ("exhausted", "on_giveup"),
                        ("exhausted", "on_giveup")], outcomes
    assert len(act.threads) == 2 and len(give.threads) == 1
    assert r.given_up and s.is_component_fail  # giving up is final: the failure stays


def test_an_attempt_past_its_bound_fails_and_its_late_result_is_dropped(monkeypatch) -> None:
    monkeypatch.setattr(fallback_runner, "ATTEMPT_TIMEOUT_S", 0.0)
    act = Blocking(True)
    r, s = _runner(on_component_fail=Fallback(act, max_retries=1))
    s.set_fail_component(["c"])
    assert r.tick().outcome == "running"
    assert act.started.wait(5)
    assert r.tick() == TickResult("failed", "on_component_fail", 0)
    act.release.set()
    assert wait_until(_ended(r), 5)
    assert s.is_component_fail  # the worker's late True did not set HEALTHY


@pytest.mark.parametrize("how", ["healthy", "close"])
def test_a_result_after_recovery_or_close_is_dropped(how: str) -> None:
    act = Blocking(False)
    r, s = _runner(on_component_fail=Fallback(act, max_retries=3))
    s.set_fail_component(["c"])
    assert r.tick().outcome == "running"
    assert act.started.wait(5)
    if how == "healthy":
        s.set_healthy()
    else:
        r.close()
    act.release.set()
    assert wait_until(_ended(r), 5) and not r.attempt_running
    if how == "healthy":
        assert r.attempts("on_component_fail") == 0  # reset on recovery, not counted after
        assert r.tick() == TickResult("healthy")
    else:
        assert r.attempts("on_component_fail") == 1 and s.is_component_fail
