"""A system file's ``on_giveup`` runs in the launcher when a component process gives up.

The component crashes on purpose (``demo.flaky`` with ``crash_after``); after
``max_restarts`` restarts the launcher gives up and runs the file's ``on_giveup`` actions
itself: a ``log`` line (seen on /rosout) and a ``publish_message`` (seen on its topic),
while the other component keeps running.
"""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

from tests.examples.test_examples_run import _Observer

SUGAR = str(Path(sys.executable).with_name("sugar"))

SYSTEM = """\
version: 1
name: crashy
launch:
  mode: processes
  restart: {policy: on-failure, max_restarts: 1, window: 30.0, backoff: 0.1, max_backoff: 0.5}
topics:
  out: {name: /crash_out, type: Float32}
  alerts: {name: /crash_alerts, type: String}
components:
  crasher:
    type: demo.flaky
    outputs: [out]
    config: {fail_after: 0.0, crash_after: 0.5}
    fallbacks:
      on_giveup:
        do:
          - {action: log, level: error, msg: "crasher gave up"}
          - {action: publish_message, topic: alerts, msg: {data: "crasher is gone"}}
  steady:
    type: demo.battery
    outputs: [{name: /steady_level, type: Float32}]
"""


def test_on_giveup_of_a_system_file_runs_in_the_launcher(tmp_path: Path) -> None:
    path = tmp_path / "crashy.yaml"
    path.write_text(SYSTEM)
    observer = _Observer([
        ("/rosout", "rcl_interfaces/msg/Log", lambda m: m.msg == "crasher gave up",
         "on_giveup log"),
        ("/crash_alerts", "std_msgs/msg/String", lambda m: m.data == "crasher is gone",
         "on_giveup publish_message"),
        ("/steady_level", "std_msgs/msg/Float32", lambda m: True, "steady keeps running"),
    ])
    proc = subprocess.Popen([SUGAR, "run", str(path), "--no-live", "--duration", "40"],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        ok = False
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and proc.poll() is None and not ok:
            ok = observer.wait_all(0.5, proc)
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
        observer.close()
    assert ok, f"not observed: {[w for w, s in observer.seen.items() if not s]}\n{out[-3000:]}"
    assert proc.returncode == 0, out[-3000:]
    assert "gave up: crasher" in out
