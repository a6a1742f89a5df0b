"""bring_up's verdicts against a scripted driver (pure: no ROS)."""

from __future__ import annotations

from concurrent.futures import Future
from typing import Any

import pytest

from sugarcoat.errors import ActivationTimeoutError, LaunchError
from sugarcoat.launch.ordering import DependencyGraph
from sugarcoat.launch.sequencing import bring_up


class ScriptedDriver:
    """Every transition answers at once with ``answer``; ``state`` is fixed per name."""

    def __init__(self, answer: bool, states: dict[str, str]) -> None:
        self.answer, self.states = answer, states

    def transition(self, name: str, label: str, timeout: float = 5.0) -> Future[bool]:
        fut: Future[bool] = Future()
        fut.set_result(self.answer if self.states[name] != "active" else True)
        return fut

    def state(self, name: str) -> str:
        return self.states[name]

    def __getattr__(self, item: str) -> Any:  # nothing else is used by bring_up
        raise AttributeError(item)


def test_a_request_that_ran_out_while_the_component_is_inside_configure_is_a_timeout():
    # seen under load: the request's own timer (what was left of the deadline) fired just
    # before the bring-up's deadline; the component is still "configuring"
    driver = ScriptedDriver(False, {"stuck": "configuring", "fine": "active"})
    with pytest.raises(ActivationTimeoutError) as info:
        bring_up(DependencyGraph(["stuck", "fine"]), driver, ["stuck", "fine"], timeout=5.0)
    assert (info.value.component, info.value.state) == ("stuck", "configuring")


def test_a_refused_configure_is_a_failure_at_once():
    driver = ScriptedDriver(False, {"bad": "unconfigured"})
    with pytest.raises(LaunchError, match="'bad' failed to configure") as info:
        bring_up(DependencyGraph(["bad"]), driver, ["bad"], timeout=5.0)
    assert not isinstance(info.value, ActivationTimeoutError)
