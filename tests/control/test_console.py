"""``sugar run`` under a pseudo-terminal: every log line stays on the screen above the
live table, and firings of events hosted in component processes show (processes mode)."""

from __future__ import annotations

import json
import os
import sys
import threading

import pytest

from tests.control.harness import SUGAR, SYSTEMS, sugar, wait_until
from tests.control.terminal import run_in_terminal

pytestmark = [pytest.mark.timeout(180), pytest.mark.xdist_group("control_console")]


@pytest.mark.parametrize("mode", ["threads", "processes"])
def test_log_lines_survive_the_redraws_and_hosted_firings_show(mode: str) -> None:
    file = SYSTEMS / "control_demo.yaml"
    out: dict[str, object] = {}
    env = dict(os.environ)

    def run() -> None:
        out["code"], out["lines"] = run_in_terminal(
            [SUGAR, "run", str(file), "--mode", mode, "--live", "--duration", "60"],
            timeout=90, env=env)

    worker = threading.Thread(target=run)
    worker.start()
    try:
        def active() -> bool:
            res = sugar("status", "control_demo", "--format", "json", "--timeout", "2")
            if res.exit_code != 0:
                return False
            comps = [c for h in json.loads(res.stdout)["hosts"].values()
                     for c in h["components"]]
            return bool(comps) and all(c["lifecycle_state"] == "active" for c in comps)

        assert wait_until(active, 40), f"the system did not come up: {out}"
        # a Monitor event whose log action prints a line (rcutils, straight to fd 2), then
        # an event hosted by the driver (in its own process in processes mode)
        trig = sugar("trigger", "control_demo", "low_battery")
        assert trig.exit_code == 0, trig.stderr
        call = sugar("call", "control_demo", "battery.recharge", "--args", '{"level": 90.0}')
        assert call.exit_code == 0, call.stderr
        assert wait_until(lambda: [f for f in json.loads(sugar(
            "events", "control_demo", "--format", "json").stdout)
            if f["event"] == "recovered"], 20), "recovered never fired"
    finally:
        stopped = sugar("shutdown", "control_demo", "--timeout", "5").exit_code
        worker.join(timeout=60)
    assert stopped == 0
    assert out.get("code") == 0, out.get("lines")
    lines = list(out["lines"])  # type: ignore[arg-type]
    text = "\n".join(lines)
    log_lines = [x for x in lines if "battery at" in x]
    assert log_lines, f"the log line was erased by a redraw:\n{text}"
    assert any("recovered" in x and "driver.resume:ok" in x for x in lines), text
    assert any("low_battery" in x for x in lines), text
    assert lines[-1].startswith("control_demo: stopped"), text


if sys.platform != "linux":  # pragma: no cover
    pytest.skip("pseudo-terminals as on Linux", allow_module_level=True)
