"""PeerWatch's liveness rules (pure: a fake node and clock; the real DDS path is covered by
test_split_local and test_netns)."""

from __future__ import annotations

from types import SimpleNamespace
from typing import Any

from sugarcoat.control.peers import PeerWatch


class _Node:
    def create_subscription(self, *args: Any) -> object:
        return object()


def _state(host: str, phase: str = "running", **comps: str) -> Any:
    return SimpleNamespace(system="s", host=host, phase=phase, components=[
        SimpleNamespace(name=n, lifecycle_state=st) for n, st in comps.items()])


def test_silent_host_is_lost_once_then_back() -> None:
    now = [100.0]
    watch = PeerWatch(_Node(), "s", "base", {"base": ["d"], "robot": ["b"]}, lost_after=2.5,
                      clock=lambda: now[0])
    watch.on_state(_state("robot", b="active"))
    assert watch.active("b") and watch.check() == ([], [])
    now[0] += 2.4
    assert watch.check() == ([], [])
    now[0] += 0.2
    assert watch.check() == (["robot"], [])
    assert not watch.active("b")  # a lost host's component is not ACTIVE for depends_on
    assert watch.check() == ([], [])  # reported once
    watch.on_state(_state("robot", b="active"))
    assert watch.check() == ([], ["robot"])
    assert watch.active("b")


def test_own_samples_other_systems_and_clean_exits_are_not_peers() -> None:
    now = [0.0]
    watch = PeerWatch(_Node(), "s", "base", {}, clock=lambda: now[0])
    watch.on_state(_state("base", d="active"))
    other = _state("robot", b="active")
    other.system = "t"
    watch.on_state(other)
    assert watch.seen() == {}
    watch.on_state(_state("robot", b="active"))
    watch.on_state(_state("robot", phase="stopping"))
    now[0] += 10.0
    assert watch.check() == ([], [])  # a clean exit is not a loss
    assert not watch.active("b")
