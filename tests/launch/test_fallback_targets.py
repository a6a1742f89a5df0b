"""A component's fallback reaches other components (and itself) over ROS services.

Regression: the fallback runner ticks on the component's executor thread; a system action
there (``restart battery``) waited for a service reply that only this thread could
process, and every such attempt ended with ``'battery/get_state': no answer within 5 s``
— in both modes. Now such attempts run in a worker thread (core.fallback_runner).

The system file (systems/fallback_targets.yaml) runs, in both modes, every action that
targets another component in ``driver``'s ``on_giveup`` (each one "done" runs the next),
and a ``restart`` of ``selfheal`` by itself; the Python-API version runs the same actions
built with :mod:`sugarcoat.actions`. Seen from outside: /rosout and the battery's level.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from tests.examples.observe import run_and_observe

HERE = Path(__file__).resolve().parent
SYSTEM = HERE / "systems" / "fallback_targets.yaml"
API = HERE / "fallback_targets_api.py"
LOG = "rcl_interfaces/msg/Log"
TARGETED = ["set_param", "battery.recharge", "stop", "start", "restart", "set_params"]


def _done(i: int):  # noqa: ANN202
    return lambda m: m.name == "driver" and m.msg == f"fallback on_giveup[{i}] done"


CHECKS = [
    *[("/rosout", LOG, _done(i), f"driver's on_giveup[{i}] ({what}) done")
      for i, what in enumerate(TARGETED)],
    ("/rosout", LOG, lambda m: m.name == "driver" and
     m.msg == "driver: every targeted fallback action ran", "the last on_giveup action ran"),
    # drain 0 (set_param) and level 42 (battery.recharge), kept through stop/start/restart
    ("/fbt_level", "std_msgs/msg/Float32", lambda m: m.data == 42.0, "battery holds 42"),
    ("/rosout", LOG, lambda m: m.name == "selfheal" and
     m.msg == "fallback on_component_fail[0] recovered the component",
     "selfheal's restart of itself recovered it"),
]


def _assert_every_action_ran(run) -> None:  # noqa: ANN001
    # before the fix every attempt ended "no answer within 5 s" and none was done
    assert run.observed, run.why()
    assert "Traceback" not in run.output
    order = [run.first_seen[what] for *_, what in CHECKS[:len(TARGETED) + 1]]
    assert order == sorted(order), run.first_seen


@pytest.mark.parametrize("mode", ["processes", "threads"])
def test_fallback_actions_reach_other_components_and_itself(mode: str) -> None:
    _assert_every_action_ran(run_and_observe(
        [str(SYSTEM), "--no-live", "--mode", mode, "--duration", "60"], CHECKS, timeout=40.0))


@pytest.mark.parametrize("mode", ["processes", "threads"])
def test_python_api_fallback_actions_reach_other_components(mode: str) -> None:
    _assert_every_action_ran(run_and_observe(
        [], CHECKS, timeout=40.0, command=[sys.executable, str(API), mode, "60"]))
