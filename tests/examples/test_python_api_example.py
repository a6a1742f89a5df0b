"""examples/python/battery_patrol.py (the Python API) behaves as the system file does."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_python_api_example_fires_low_battery_and_stops_cleanly() -> None:
    proc = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "python" / "battery_patrol.py"), "8"],
        capture_output=True, text=True, timeout=60)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out[-2000:]
    assert "battery at 19." in out  # low_battery fired once, at the rising edge
    assert out.count("battery at") == 1
    assert "battery_patrol: stopped (stopped)" in out
    assert "Traceback" not in out
