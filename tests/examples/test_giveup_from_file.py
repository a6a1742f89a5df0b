"""A system file's ``on_giveup`` runs in the launcher when a component process gives up.

The component crashes on purpose (``demo.flaky`` with ``crash_after``); after
``max_restarts`` restarts the launcher gives up and runs the file's ``on_giveup`` actions
itself: a ``log`` line (seen on /rosout) and a ``publish_message`` (seen on its topic),
while the other component keeps running; ``sugar run`` then exits 1 naming it.
"""

from __future__ import annotations

from pathlib import Path

from tests.examples.observe import run_and_observe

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
    run = run_and_observe([str(path), "--no-live", "--duration", "40"], [
        ("/rosout", "rcl_interfaces/msg/Log", lambda m: m.msg == "crasher gave up",
         "on_giveup log"),
        ("/crash_alerts", "std_msgs/msg/String", lambda m: m.data == "crasher is gone",
         "on_giveup publish_message"),
        ("/steady_level", "std_msgs/msg/Float32", lambda m: True, "steady keeps running"),
    ])
    assert run.observed, run.why()
    # a component given up is not a clean end: exit 1, the last line says which
    assert run.returncode == 1, run.output[-3000:]
    assert "gave up: crasher" in run.output
    last = run.output.strip().splitlines()[-1]
    assert "gave up: crasher" in last and "steady" not in last, last
