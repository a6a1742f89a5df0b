"""Restart policy: which ends restart, backoff, window, give-up (pure units)."""

from __future__ import annotations

import pytest

from sugarcoat.errors import LaunchError
from sugarcoat.launch.policy import RestartPolicy, RestartTracker


def test_should_restart_by_policy():
    assert RestartPolicy("on-failure").should_restart(1)
    assert RestartPolicy("on-failure").should_restart(-9)
    assert RestartPolicy("on-failure").should_restart(0, hung=True)
    assert not RestartPolicy("on-failure").should_restart(0)
    assert RestartPolicy("always").should_restart(0)
    assert not RestartPolicy("never").should_restart(1, hung=True)


def test_backoff_doubles_up_to_max():
    p = RestartPolicy(backoff=0.5, max_backoff=3.0)
    assert [p.delay(n) for n in range(1, 6)] == [0.5, 1.0, 2.0, 3.0, 3.0]


def test_tracker_gives_up_after_max_restarts_in_window():
    t = RestartTracker(RestartPolicy(max_restarts=2, window=10.0, backoff=0.1))
    assert t.next_restart(1, now=0.0) == pytest.approx(0.1)
    assert t.next_restart(1, now=1.0) == pytest.approx(0.2)
    assert t.next_restart(1, now=2.0) is None
    assert t.gave_up and t.total == 2


def test_window_forgets_old_restarts():
    t = RestartTracker(RestartPolicy(max_restarts=1, window=5.0, backoff=0.1))
    assert t.next_restart(1, now=0.0) == pytest.approx(0.1)
    assert t.next_restart(1, now=6.0) == pytest.approx(0.1)
    assert not t.gave_up


def test_clean_exit_under_on_failure_is_not_a_giveup():
    t = RestartTracker(RestartPolicy("on-failure"))
    assert t.next_restart(0) is None
    assert not t.gave_up


@pytest.mark.parametrize("bad", [{"policy": "sometimes"}, {"backoff": -1}, {"max_restarts": -1}])
def test_bad_policy_values(bad):
    with pytest.raises(LaunchError) as info:
        RestartPolicy(**bad)
    assert info.value.path.startswith("launch.restart")


def test_round_trip_dict():
    p = RestartPolicy("always", 5, 30.0, 0.2, 4.0)
    assert RestartPolicy.from_dict(p.to_dict()) == p
    assert RestartPolicy.from_dict(None) == RestartPolicy()
