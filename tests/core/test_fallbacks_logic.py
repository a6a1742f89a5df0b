"""Fallback resolution and counters, tick by tick, without ROS (expected outcome beside)."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sugarcoat.core.fallback_runner import FallbackRunner, TickResult
from sugarcoat.core.fallbacks import ComponentFallbacks, Fallback
from sugarcoat.core.status import Status
from sugarcoat.errors import FallbackError


class Act:
    """A fallback action returning scripted results (then the last one forever)."""

    def __init__(self, name: str, *results: object) -> None:
        self.name, self.results, self.calls = name, list(results) or [False], 0

    def __call__(self) -> object:
        self.calls += 1
        r = self.results[min(self.calls - 1, len(self.results) - 1)]
        if isinstance(r, Exception):
            raise r
        return r


def runner(**fbs: Fallback) -> tuple[FallbackRunner, Status]:
    status = Status()
    return FallbackRunner(ComponentFallbacks(**fbs), status), status


def test_healthy_tick_does_nothing() -> None:
    a = Act("a", True)
    r, s = runner(on_any_fail=Fallback(a))
    assert r.tick() == TickResult("healthy")
    assert a.calls == 0


def test_single_action_retried_then_giveup() -> None:
    a, g = Act("a", False), Act("g", False)
    r, s = runner(on_component_fail=Fallback(a, max_retries=2), on_giveup=Fallback(g, 1))
    s.set_fail_component(["c"])
    assert r.tick() == ("failed", "on_component_fail", 0)  # attempt 1
    assert r.tick() == ("failed", "on_component_fail", 0)  # attempt 2
    assert r.tick() == ("failed", "on_giveup", 0)          # exhausted → giveup, same tick
    assert r.given_up
    assert r.tick() == ("exhausted", "on_giveup", None)          # giveup had 1 attempt
    assert r.tick() == ("exhausted", "on_giveup", None)
    assert (a.calls, g.calls) == (2, 1)


def test_list_each_action_in_turn() -> None:
    a, b = Act("a", False), Act("b", False, True)
    r, s = runner(on_any_fail=Fallback([a, b], max_retries=2))
    s.set_failure()
    assert r.tick() == ("failed", "on_any_fail", 0)
    assert r.tick() == ("failed", "on_any_fail", 0)
    assert r.tick() == ("failed", "on_any_fail", 1)
    assert r.tick() == ("recovered", "on_any_fail", 1)
    assert s.is_healthy
    assert r.attempts("on_any_fail") == 0  # reset once HEALTHY was observed


def test_list_without_max_retries_tries_each_once() -> None:
    a, b = Act("a"), Act("b")
    r, s = runner(on_any_fail=Fallback([a, b]))
    s.set_failure()
    assert [r.tick().outcome for _ in range(3)] == ["failed", "failed", "exhausted"]
    assert (a.calls, b.calls) == (1, 1)


def test_single_without_max_retries_forever() -> None:
    a = Act("a")
    r, s = runner(on_any_fail=Fallback(a))
    s.set_failure()
    for _ in range(50):
        assert r.tick().outcome == "failed"
    assert not r.given_up


def test_resolution_order_specific_then_any() -> None:
    alg, comp, sys_, any_ = Act("alg"), Act("comp"), Act("sys"), Act("any")
    r, s = runner(on_algorithm_fail=Fallback(alg), on_component_fail=Fallback(comp),
                  on_system_fail=Fallback(sys_), on_any_fail=Fallback(any_))
    s.set_fail_algorithm(["planner"])
    assert r.tick().level == "on_algorithm_fail"
    s.set_fail_component(["x"])
    assert r.tick().level == "on_component_fail"
    s.set_fail_system(["/scan"])
    assert r.tick().level == "on_system_fail"
    s.set_failure()  # general failure: only on_any_fail
    assert r.tick().level == "on_any_fail"


def test_specific_missing_falls_back_to_any() -> None:
    any_ = Act("any", True)
    r, s = runner(on_any_fail=Fallback(any_))
    s.set_fail_system(["/scan"])
    assert r.tick() == ("recovered", "on_any_fail", 0)


def test_no_fallback() -> None:
    r, s = runner(on_algorithm_fail=Fallback(Act("a")))
    s.set_fail_component()
    assert r.tick() == ("no_fallback", None, None)


def test_giveup_first_when_given_up() -> None:
    comp, g = Act("comp"), Act("g")
    r, s = runner(on_component_fail=Fallback(comp, max_retries=1),
                  on_any_fail=Fallback(Act("any")), on_giveup=Fallback(g, max_retries=3))
    s.set_fail_component()
    assert r.tick() == ("failed", "on_component_fail", 0)
    assert r.tick() == ("failed", "on_giveup", 0)
    s.set_fail_algorithm()  # still given up: giveup first, not on_any_fail
    assert r.tick() == ("failed", "on_giveup", 0)


def test_exception_counts_as_failed_attempt_and_truthy_value_recovers() -> None:
    a = Act("a", RuntimeError("boom"), "ok")
    r, s = runner(on_any_fail=Fallback(a, max_retries=5))
    s.set_failure()
    assert r.tick() == ("failed", "on_any_fail", 0)
    assert r.tick() == ("recovered", "on_any_fail", 0)
    assert s.is_healthy


def test_counters_reset_after_recovery() -> None:
    a = Act("a", False, True, False, False, True)
    r, s = runner(on_any_fail=Fallback(a, max_retries=2))
    s.set_failure()
    assert r.tick().outcome == "failed"
    assert r.tick().outcome == "recovered"   # 2 attempts used, then HEALTHY → reset
    s.set_failure()
    assert r.tick().outcome == "failed"      # a fresh budget of 2
    assert r.tick().outcome == "failed"
    assert r.tick().outcome == "exhausted"


def test_giveup_reset_after_external_recovery() -> None:
    r, s = runner(on_any_fail=Fallback(Act("a"), max_retries=0))
    s.set_failure()
    assert r.tick() == ("exhausted", "on_any_fail", None)  # max_retries=0: give up at once
    assert r.given_up
    s.set_healthy()  # the component healed by itself
    assert not r.given_up


def test_bad_fallbacks() -> None:
    with pytest.raises(FallbackError):
        Fallback("restart")  # type: ignore[arg-type]
    with pytest.raises(FallbackError):
        Fallback([])
    with pytest.raises(FallbackError):
        Fallback(lambda: True, max_retries=-1)
    with pytest.raises(FallbackError):
        ComponentFallbacks(on_any_fail=lambda: True)  # type: ignore[arg-type]


# --- data form (processes mode, system files) ---------------------------------------------
def test_from_dict_to_dict_roundtrip_and_binding(ros_context) -> None:
    import sugarcoat.actions  # noqa: F401 - registers the system-action builder
    from sugarcoat.core.fallbacks import MethodRef, SpecRef
    from sugarcoat.demo.flaky import FlakyComponent

    data = {
        "on_component_fail": {"do": ["fix", {"action": "restart"}], "max_retries": 3},
        "on_any_fail": {"do": {"method": "set_param",
                               "kwargs": {"name": "fail_after", "value": 0.0}}},
        "on_giveup": {"do": {"action": "log", "msg": "gave up"}, "max_retries": None},
    }
    fbs = ComponentFallbacks.from_dict(data, owner="fl")
    comp_fail = fbs.on_component_fail
    assert isinstance(comp_fail.actions[0], MethodRef) and comp_fail.max_retries == 3
    assert isinstance(comp_fail.actions[1], MethodRef)  # restart of itself
    assert isinstance(fbs.on_giveup.actions[0], SpecRef)
    assert fbs.to_dict()["on_component_fail"] == {"do": ["fix", "restart"], "max_retries": 3}
    assert fbs.to_dict()["on_giveup"] == {"do": {"action": "log", "msg": "gave up"},
                                          "max_retries": None}
    with pytest.raises(FallbackError):
        fbs.on_component_fail.actions[0]()  # not bound yet
    comp = FlakyComponent("fl", fallbacks=data, context=ros_context)
    try:
        comp.trigger_configure()
        assert comp.fallbacks.on_component_fail.actions[0]() is True and comp.fixes == 1
        assert comp.fallbacks.on_any_fail.actions[0]() is True
        assert comp.config.fail_after == 0.0
        comp.fallbacks.on_giveup.actions[0]()  # a system action bound to the node
        # a bound method describes itself by name
        assert Fallback(comp.fix).to_dict() == {"do": "fix", "max_retries": None}
        with pytest.raises(FallbackError):
            Fallback(lambda: True).to_dict()
        with pytest.raises(FallbackError, match="no action named"):
            comp.fallbacks = {"on_any_fail": {"do": "nonexistent"}}
        with pytest.raises(FallbackError):
            comp.fallbacks = {"on_any_fail": {"do": "other.fix"}}
        with pytest.raises(FallbackError):
            ComponentFallbacks.from_dict({"on_whatever": {"do": "fix"}})
    finally:
        comp.destroy_node()


# --- property: the runner calls actions in the documented order ----------------------------
@settings(max_examples=200, deadline=None)
@given(n=st.integers(1, 4), m=st.one_of(st.none(), st.integers(0, 4)),
       results=st.lists(st.booleans(), min_size=0, max_size=30))
def test_call_order_matches_the_documented_rule(n: int, m: int | None,
                                                results: list[bool]) -> None:
    calls: list[int] = []
    it = iter(results)

    def make(i: int):
        def act() -> bool:
            calls.append(i)
            return next(it, False)
        return act

    actions = [make(i) for i in range(n)]
    fb = Fallback(actions if n > 1 else actions[0], max_retries=m)
    r, s = runner(on_any_fail=fb)
    s.set_failure()
    for _ in range(40):
        r.tick()
    per = m if m is not None else (None if n == 1 else 1)
    planned = [i for i in range(n) for _ in range(per if per is not None else 40)][:40]
    expected: list[int] = []
    res = iter(results)
    for i in planned:
        expected.append(i)
        if next(res, False):
            break
    assert calls == expected
    healed = bool(expected) and len(expected) <= len(results) and results[len(expected) - 1]
    assert s.is_healthy == healed


def test_giveup_actions_that_succeed_are_done_and_the_failure_stays() -> None:
    a, g1, g2 = Act("a", False), Act("g1", "logged"), Act("g2", False, True)
    r, s = runner(on_component_fail=Fallback(a, max_retries=1),
                  on_giveup=Fallback([g1, g2], max_retries=2))
    s.set_fail_component(["c"])
    assert r.tick() == ("failed", "on_component_fail", 0)
    assert r.tick() == ("done", "on_giveup", 0)   # given up; g1 succeeds once: done
    assert r.tick() == ("failed", "on_giveup", 1)
    assert r.tick() == ("done", "on_giveup", 1)
    assert r.tick() == ("exhausted", "on_giveup", None)
    assert (a.calls, g1.calls, g2.calls) == (1, 1, 2)
    assert s.is_component_fail and r.given_up


def test_a_fallback_set_params_without_component_sets_its_own_params(ros_context) -> None:
    """Regression: ``{action: set_params, params: {...}}`` in a fallback (validated, its
    component defaulting to the owner) became a system action without a component."""
    from sugarcoat.core.fallbacks import MethodRef
    from sugarcoat.demo.flaky import FlakyComponent

    data = {"on_any_fail": {"do": {"action": "set_params", "params": {"fail_after": 0.0}}}}
    assert isinstance(ComponentFallbacks.from_dict(data, owner="fp").on_any_fail.actions[0],
                      MethodRef)
    comp = FlakyComponent("fp", fallbacks=data, context=ros_context)
    try:
        comp.trigger_configure()
        assert comp.config.fail_after != 0.0
        assert comp.fallbacks.on_any_fail.actions[0]() is True
        assert comp.config.fail_after == 0.0
    finally:
        comp.destroy_node()
