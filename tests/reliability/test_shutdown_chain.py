"""Shutdown along a depends_on chain: 8 components, each depending on the previous one,
stop in reverse dependency order, and the whole of ``sugar run`` ends within 2.5 s of
SIGINT or SIGTERM in both modes (it took 5.8 s in processes mode when every level waited
for the process of the level above to exit).

The bound is wall time from the signal to the exit of ``sugar run`` (every component
process reaped), measured from outside. On this project's loaded 2-core CI machine the
chain stopped in 1.0-1.8 s (processes; 1.35 s unloaded, 2.5-3 s once under load) and
0.5-1.1 s (threads); each level costs the three lifecycle transitions (~10 ms), not a
process teardown (~0.7 s), and component processes skip the interpreter's teardown
(``executable.exit_now``): 0.8 s unloaded.
"""

from __future__ import annotations

import json
import os
import signal
import time
from pathlib import Path

import pytest

from tests.reliability.harness import SystemRun
from tests.reliability.procs import pid_alive, wait_until

pytestmark = [pytest.mark.ros, pytest.mark.slow, pytest.mark.timeout(180)]

DEPTH = 8
BOUND_S = 2.5
NAMES = [f"link{i}" for i in range(DEPTH)]


def _system(tmp: Path, record: Path) -> Path:
    lines = ["version: 1", "name: chain", "launch: {activation_timeout: 60.0}",
             "components:"]
    for i, name in enumerate(NAMES):
        lines += [f"  {name}:", "    type: tests.reliability.chained:Link",
                  f"    config: {{loop_rate: 2.0, record: {json.dumps(str(record))}}}"]
        if i:
            lines.append(f"    depends_on: [{NAMES[i - 1]}]")
    path = tmp / "chain.yaml"
    path.write_text("\n".join(lines) + "\n")
    return path


def _records(path: Path) -> list[dict]:
    return [json.loads(x) for x in path.read_text().splitlines() if x.strip()]


@pytest.mark.parametrize("mode", [
    pytest.param("threads", marks=pytest.mark.xdist_group("rel-chain-threads")),
    pytest.param("processes", marks=pytest.mark.xdist_group("rel-chain-processes")),
])
@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_dependency_chain_stops_fast_in_reverse_order(mode: str, signum: int,
                                                        tmp_path: Path) -> None:
    record = tmp_path / "hooks.jsonl"
    run = SystemRun(_system(tmp_path, record), mode, NAMES)
    try:
        tree = run.alive_tree()
        t0 = time.monotonic()
        os.kill(run.proc.pid, signum)
        rc = run.proc.wait(timeout=30)
        took = time.monotonic() - t0
        out = run.final_output()
        assert rc == 0, (rc, out[-3000:])
        assert "chain: stopped (signal)" in out, out[-3000:]
        assert "Traceback" not in out, out[-3000:]
        assert took < BOUND_S, f"{mode}: an {DEPTH}-deep chain took {took:.2f} s to stop"
        assert wait_until(lambda: not [p for p in tree if pid_alive(p)], 5.0)
        # reverse dependency order: each link is down before the one it depends on
        # begins to deactivate
        recs = _records(record)
        deact = {r["name"]: r["t"] for r in recs if r["hook"] == "deactivate"}
        down = {r["name"]: r["t"] for r in recs if r["hook"] == "shutdown"}
        assert set(deact) == set(NAMES) and set(down) == set(NAMES), recs
        for upper, lower in zip(NAMES[1:], NAMES[:-1], strict=True):
            assert down[upper] <= deact[lower], (upper, lower, recs)
    finally:
        run.close()
