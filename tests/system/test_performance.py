"""Validation scales: 1,000 components and 3,000 events validate in well under a second."""

from __future__ import annotations

import time
from pathlib import Path

from sugarcoat.system.registry import default_registry
from sugarcoat.system.validate import schema_validator, validate_file


def big_system(n_comp: int = 1000, n_events: int = 3000) -> str:
    """A generated system: one battery per topic, three events per battery."""
    lines = ["version: 1", "name: big", "topics:"]
    lines += [f"  level{i}: {{name: /level{i}, type: Float32}}" for i in range(n_comp)]
    lines.append("components:")
    for i in range(n_comp):
        lines += [f"  battery{i}:", "    type: demo.battery", f"    outputs: [level{i}]",
                  "    config: {loop_rate: 5.0, drain_per_second: 1.0}"]
    lines.append("events:")
    for j in range(n_events):
        i = j % n_comp
        lines += [f"  ev{j}:",
                  f"    when: level{i}.data < {j % 50}.5 and not level{(i + 1) % n_comp}",
                  "    on_change: true",
                  f"    do: [battery{i}.recharge,"
                  f" {{action: log, msg: \"low ${{level{i}.data}}\"}}]"]
    return "\n".join(lines) + "\n"


def test_big_system_validates_quickly(tmp_path: Path) -> None:
    path = tmp_path / "big.yaml"
    path.write_text(big_system())
    default_registry().component("demo.battery")  # class import (rclpy) is a fixed cost
    schema_validator()
    best = float("inf")
    for _ in range(2):
        start = time.perf_counter()
        result = validate_file(path)
        best = min(best, time.perf_counter() - start)
    assert result.errors == []
    assert len(result.model.components) == 1000 and len(result.model.events) == 3000
    # ~0.3 s on this 2-core machine (the `sugar validate` process: ~0.9 s with start-up).
    assert best < 1.0, f"validation took {best:.2f} s"
