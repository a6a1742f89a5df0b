"""The typed model the loader fills: normalised actions, locations, equality."""

from __future__ import annotations

import pytest

from sugarcoat.system.conditions import Compare
from sugarcoat.system.model import SystemFile
from sugarcoat.system.validate import validate_text
from tests.system.fakes import fake_registry

TEXT = """\
version: 1
name: m
topics:
  battery: {name: /battery_level, type: Float32}
components:
  battery: {type: demo.battery, outputs: [battery], config: {drain_per_second: 2}}
  driver:
    type: demo.driver
    inputs: [battery, {name: /extra, type: Float32}]
    depends_on: [battery]
    fallbacks:
      on_component_fail: {do: [restart, {action: stop}], max_retries: 2}
events:
  low:
    when: battery.data < 20
    keep_event_delay: 1
    for: 2
    do: [driver.halt, {action: restart, component: battery},
         {action: driver.set_speed, args: {speed: 0.1}}]
"""


def _model() -> SystemFile:
    result = validate_text(TEXT, "m.yaml", registry=fake_registry())
    assert result.errors == []
    assert result.model is not None
    return result.model


def test_model_contents_and_normalised_actions() -> None:
    m = _model()
    assert (m.version, m.name, m.launch.mode, m.launch.restart.policy) == (
        1, "m", "threads", "on-failure")
    driver = m.components["driver"]
    assert [t.name for t in driver.inputs] == ["/battery_level", "/extra"]
    assert driver.inputs[0] is m.topics["battery"] and driver.inputs[1].key is None
    fb = driver.fallbacks.on_component_fail
    assert fb.max_retries == 2
    assert [(a.action, a.component, a.method) for a in fb.do] == [
        ("restart", "driver", "restart"), ("stop", "driver", None)]
    ev = m.events["low"]
    assert ev.when == Compare("battery", ("data",), "<", 20)
    assert (ev.keep_event_delay, ev.for_) == (1.0, 2.0) and isinstance(ev.for_, float)
    assert [(a.action, a.component, a.method, a.params) for a in ev.do] == [
        ("driver.halt", "driver", "halt", {}),
        ("restart", "battery", None, {}),
        ("driver.set_speed", "driver", "set_speed", {"speed": 0.1})]
    assert (ev.loc.line, ev.loc.col) == (15, 5) and ev.do[1].loc.line == 18


def test_locations_do_not_affect_equality() -> None:
    shifted = validate_text("\n\n" + TEXT, "other.yaml", registry=fake_registry()).model
    assert shifted == _model()
    assert shifted.events["low"].loc != _model().events["low"].loc
    assert [t.name for t in shifted.all_topics()] == ["/battery_level", "/extra"]


@pytest.mark.parametrize("key", ["intra_process", "shm_delivery"])
def test_launch_delivery_switches_default_true_false_and_a_located_error(key: str) -> None:
    assert getattr(_model().launch, key) is True
    off = validate_text(TEXT.replace("name: m\n", f"name: m\nlaunch: {{{key}: false}}\n"),
                        "m.yaml", registry=fake_registry())
    assert off.errors == [] and off.model is not None
    assert getattr(off.model.launch, key) is False
    bad = validate_text(TEXT.replace("name: m\n", f"name: m\nlaunch:\n  {key}: \"true\"\n"),
                        "m.yaml", registry=fake_registry())
    (err,) = bad.errors
    assert (err.path, err.line, err.stage) == (f"launch.{key}", 4, "schema"), err


@pytest.mark.parametrize("key", ["intra_process", "shm_delivery"])
def test_build_launcher_passes_the_delivery_switches(key: str) -> None:
    from sugarcoat.system.build import build_launcher

    off = validate_text(TEXT.replace("name: m\n", f"name: m\nlaunch: {{{key}: false}}\n"),
                        "m.yaml")
    assert off.model is not None, [d.to_text() for d in off.diagnostics]
    assert getattr(build_launcher(off.model, mode="threads").launcher, key) is False
