"""RemoteRetries counts failed attempts from state changes (a pure unit: no ROS)."""

from __future__ import annotations

from types import SimpleNamespace

from sugarcoat.launch.retry_wait import RemoteRetries, class_retries


def _watch(limit: int) -> tuple[RemoteRetries, list]:
    driver = SimpleNamespace(listeners=[])
    asked: list[str] = []
    watch = RemoteRetries(driver, lambda n: asked.append(n) or limit)
    return watch, driver.listeners


def test_failed_attempts_counted_until_gave_up() -> None:
    watch, (listener,) = _watch(2)
    assert watch.outcome("a", "configure") == "retrying"  # its first failure not seen yet
    for _ in range(2):
        listener("a", "configuring")
        listener("a", "unconfigured")
        assert watch.outcome("a", "configure") == "retrying"
    listener("a", "configuring")
    listener("a", "unconfigured")
    assert watch.attempts("a", "configure") == 3
    assert watch.outcome("a", "configure") == "gave_up"


def test_success_resets_and_activate_counts_apart() -> None:
    watch, (listener,) = _watch(1)
    listener("a", "configuring")
    listener("a", "unconfigured")
    listener("a", "configuring")
    listener("a", "inactive")  # the retry worked
    assert watch.attempts("a", "configure") == 0
    listener("a", "activating")
    listener("a", "inactive")
    assert watch.attempts("a", "activate") == 1 and watch.outcome("a", "activate") == "retrying"
    listener("b", "unconfigured")  # a state without its transitional one is no attempt
    assert watch.attempts("b", "configure") == 0


def test_no_retries_is_none_and_the_limit_is_asked_once() -> None:
    watch, _ = _watch(0)
    assert watch.outcome("a", "configure") is None
    assert watch.outcome("a", "configure") is None
    assert watch.outcome("a", "cleanup") is None


def test_class_retries_of_an_unknown_class_is_zero() -> None:
    assert class_retries("no_such_module_xyz:Thing") == 0
    assert class_retries("tests.upstream.comps:FailsFirst") == 3


def test_budget_is_retries_times_the_retry_period() -> None:
    from sugarcoat.launch.description import ComponentSpec
    from sugarcoat.launch.retry_wait import spec_retry_period

    driver = SimpleNamespace(listeners=[])
    watch = RemoteRetries(driver, lambda n: 3, lambda n: 0.5)
    assert watch.budget("a") == 1.5
    assert RemoteRetries(driver, lambda n: 0, lambda n: 0.5).budget("a") == 0.0
    spec = ComponentSpec(name="s", component_type="tests.upstream.comps:FailsFirst",
                         config={"fallback_rate": 4.0})
    assert spec_retry_period(spec) == 0.25
    spec.config = {}  # the config class's default (BaseComponentConfig: 10 Hz)
    assert spec_retry_period(spec) == 0.1
    spec.component_type = "no_such_module_xyz:Thing"
    assert spec_retry_period(spec) == 0.1
