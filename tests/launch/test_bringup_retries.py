"""The Launcher's bring-up waits out a component's own retries of a failed transition.

A configure/activate that raises is retried by the component (core.transition_retry):
bring-up continues once a retry succeeds, and fails naming the attempts once the
component gave up — in threads and in processes mode.
"""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from sugarcoat.errors import LaunchError
from sugarcoat.launch import Launcher
from tests.upstream.comps import FailsConfig, FailsFirst

REPO = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.ros
MODES = [False, True]


def _launcher(monkeypatch, processes: bool) -> Launcher:
    if processes:  # the children import tests.upstream.comps
        monkeypatch.setenv("PYTHONPATH", str(REPO))
    return Launcher(activation_timeout=40.0)


@pytest.mark.parametrize("processes", MODES, ids=["threads", "processes"])
@pytest.mark.parametrize("where", ["configure", "activate"])
def test_bringup_continues_once_a_retry_succeeds(monkeypatch, processes, where) -> None:
    name = f"retry_ok_{where}_{int(processes)}"
    comp = FailsFirst(name, config=FailsConfig(fallback_rate=20.0, **{f"fail_{where}": 2}))
    later = FailsFirst(f"{name}_dep", config=FailsConfig())
    la = _launcher(monkeypatch, processes)
    la.add_pkg([comp, later], multiprocessing=processes, depends_on={later.get_name(): [name]})
    try:
        la.start()  # today: LaunchError "failed to configure" at the first failure
        states = {n: i.lifecycle_state for n, i in la.status().items()}
        assert states == {name: "active", f"{name}_dep": "active"}
        # the dependent was activated after the component made it
        assert la.activation_times[f"{name}_dep"] >= la.activation_times[name]
        if not processes:
            assert comp.tries[where] == 3 and comp.health_status.is_healthy
    finally:
        la.stop()


@pytest.mark.parametrize("processes", MODES, ids=["threads", "processes"])
def test_bringup_fails_once_the_component_gave_up(monkeypatch, processes) -> None:
    name = f"retry_giveup_{int(processes)}"
    comp = FailsFirst(name, config=FailsConfig(fallback_rate=10.0, fail_configure=100))
    la = _launcher(monkeypatch, processes)
    la.add_pkg([comp], multiprocessing=processes)
    began = time.monotonic()
    with pytest.raises(LaunchError) as ei:
        la.start()
    took = time.monotonic() - began
    # 1 + transition_retries (3) attempts, one every 1/fallback_rate = 0.1 s: not at once,
    # and long before the 40 s activation timeout
    assert "failed to configure after 4 attempts" in str(ei.value)
    assert ei.value.path == f"components.{name}"
    assert 0.3 <= took < 30.0
    if not processes:
        assert comp.tries["configure"] == 4
    assert all(s.lifecycle_state == "down" for s in la.status().values())


def test_a_node_without_retries_still_fails_fast(monkeypatch) -> None:
    class NoRetries(FailsFirst):
        transition_retries = 0

    comp = NoRetries("retry_none", config=FailsConfig(fallback_rate=0.01, fail_configure=1))
    la = _launcher(monkeypatch, False)
    la.add_pkg([comp])
    began = time.monotonic()
    with pytest.raises(LaunchError, match="'retry_none' failed to configure \\(state"):
        la.start()
    assert time.monotonic() - began < 20.0 and comp.tries["configure"] == 1


def test_a_retry_later_than_the_activation_timeout_is_waited_out(monkeypatch) -> None:
    """The deadline moves to the retry schedule: one retry every 1/0.4 = 2.5 s, longer than
    the 1.5 s activation timeout, still brings the component up."""
    comp = FailsFirst("retry_slow", config=FailsConfig(fallback_rate=0.4, fail_configure=1))
    la = Launcher(activation_timeout=1.5)
    la.add_pkg([comp])
    began = time.monotonic()
    try:
        la.start()  # before: ActivationTimeoutError after 1.5 s
        assert time.monotonic() - began >= 2.0 and comp.tries["configure"] == 2
        assert la.status()["retry_slow"].lifecycle_state == "active"
    finally:
        la.stop()
