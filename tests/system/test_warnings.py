"""Warnings: inputs nothing publishes, outputs nothing reads, watched topics nobody writes."""

from __future__ import annotations

from sugarcoat.system.validate import validate_text
from tests.system.fakes import fake_registry

TEXT = """\
version: 1
name: w
topics:
  level: {name: /level, type: Float32}
  ext: {name: /external, type: Float32}
  cmd: {name: /cmd, type: Twist}
components:
  driver: {type: demo.driver, inputs: [ext], outputs: [cmd]}
  battery: {type: demo.battery, outputs: [level]}
events:
  e:
    when: level.data < 3 and ext.data > 1
    do: [driver.halt]
"""


def test_warnings_are_located_and_do_not_fail_unless_strict() -> None:
    result = validate_text(TEXT, "w.yaml", registry=fake_registry())
    assert result.errors == [] and result.model is not None
    got = sorted((d.line, d.col, d.path, d.message) for d in result.warnings)
    assert got == [
        (8, 40, "components.driver.inputs[0]", "nothing in this system publishes '/external'"),
        (8, 56, "components.driver.outputs[0]", "nothing in this system reads '/cmd'"),
        (12, 30, "events.e.when",
         "nothing in this system publishes '/external', which this condition watches"),
    ]
    assert result.ok() and not result.ok(strict=True)
    assert all(d.stage == "graph" and d.hint for d in result.warnings)
