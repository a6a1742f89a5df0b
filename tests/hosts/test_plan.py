"""The host split of a plan (pure: no ROS): which components, events and waits a share has."""

from __future__ import annotations

from pathlib import Path

import pytest

from sugarcoat.errors import SystemFileError
from sugarcoat.system.build import make_plan
from sugarcoat.system.validate import load_system, validate_text
from tests.system.fakes import fake_registry

SPLIT = Path(__file__).parent / "systems" / "split.yaml"
REG = fake_registry()


def _model(text: str):  # noqa: ANN202
    result = validate_text(text, "t.yaml", REG)
    assert result.ok(), [d.to_text() for d in result.errors]
    return result.model


def test_each_share_runs_its_components_and_the_main_host_the_system_events() -> None:
    model = load_system(SPLIT)
    assert model.main_host == "base"
    base = make_plan(model, host="base")
    robot = make_plan(model, host="robot")
    assert [c.name for c in base.components] == ["driver"]
    assert [c.name for c in robot.components] == ["battery"]
    # every event runs in exactly one share
    ran = [e.name for e in base.events] + [e.name for e in robot.events]
    assert sorted(ran) == sorted(model.events)
    assert {e.name for e in base.events} >= {"charged", "low_battery"}
    assert base.runs_system_events and not robot.runs_system_events
    # the cross-host dependency is waited for, never started here
    assert base.remote_depends_on == {"driver": ["battery"]}
    assert base.components[0].depends_on == []
    assert robot.remote_depends_on == {}


def test_only_does_not_drag_a_dependency_of_another_host() -> None:
    model = load_system(SPLIT)
    plan = make_plan(model, only=["driver"], host="base")
    assert [c.name for c in plan.components] == ["driver"]
    with pytest.raises(SystemFileError, match="another host"):
        make_plan(model, only=["battery"], host="base")


def test_unknown_host_and_host_without_hosts_are_refused() -> None:
    model = load_system(SPLIT)
    with pytest.raises(SystemFileError) as err:
        make_plan(model, host="bse")
    assert "did you mean 'base'" in (err.value.hint or "")
    plain = _model("version: 1\nname: t\ncomponents:\n  b: {type: demo.battery}\n")
    with pytest.raises(SystemFileError, match="declares no hosts"):
        make_plan(plain, host="base")


def test_first_host_is_main_without_a_main_key() -> None:
    model = _model("version: 1\nname: t\nhosts:\n  a: {}\n  b: {}\ncomponents:\n"
                   "  x: {type: demo.battery, host: b}\n")
    assert model.main_host == "a"
    assert make_plan(model, host="a").runs_system_events
    assert not make_plan(model, host="b").runs_system_events


_ONLY = """version: 1
name: t
topics:
  battery: {name: /battery_level, type: Float32}
components:
  battery: {type: demo.battery, outputs: [battery]}
  watcher: {type: demo.driver, inputs: [battery]}
events:
  low:
    when: battery.data < 20
    do: [{action: log, msg: low}]
"""


def test_only_split_runs_a_system_event_in_one_part() -> None:
    """Regression: each --only part used to run the Monitor's events (twice in total)."""
    model = _model(_ONLY)
    first = make_plan(model, only=["battery"])
    second = make_plan(model, only=["watcher"])
    assert [e.name for e in first.events] == ["low"]
    assert [e.name for e in second.events] == []
    assert [e.name for e in make_plan(model).events] == ["low"]
