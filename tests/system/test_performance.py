"""Validation scales linearly: 1,000 components and 3,000 events cost about four times 250 and 750.

Absolute speed is a benchmark's business (``bench/p5_validate.py``, P5: 1,000 components in
well under a second); a wall-clock bound here fails on a loaded CI machine, a ratio of two
sizes measured side by side does not.
"""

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


def _best_time(path: Path, rounds: int = 3) -> tuple[float, object]:
    best, result = float("inf"), None
    for _ in range(rounds):
        start = time.perf_counter()
        result = validate_file(path)
        best = min(best, time.perf_counter() - start)
    return best, result


def test_big_system_validates_in_linear_time(tmp_path: Path) -> None:
    small, big = tmp_path / "small.yaml", tmp_path / "big.yaml"
    small.write_text(big_system(250, 750))
    big.write_text(big_system())
    default_registry().component("demo.battery")  # class import (rclpy) is a fixed cost
    schema_validator()
    validate_file(small)  # warm caches
    t_small, _ = _best_time(small)
    t_big, result = _best_time(big)
    assert result.errors == []
    assert len(result.model.components) == 1000 and len(result.model.events) == 3000
    # 4x the input: linear is ~4x, quadratic would be ~16x; 8x leaves room for noise
    assert t_big / t_small < 8.0, f"{t_small:.3f} s -> {t_big:.3f} s for 4x the input"
