"""two_batteries.yaml (one file included twice, arguments from the command line) runs.

``sugar run`` brings the system up on real ROS; an outside node sees both copies of the
included pack publish on their own namespaced topics with the levels the arguments gave,
reads the argument's value back as the ROS parameter of the qualified component node, and
sees the root event (on qualified names) fire. The expanded view (``sugar config``) of the
same command line runs too and publishes the same.
"""

from __future__ import annotations

import signal
import subprocess
from pathlib import Path
from typing import Any

import pytest

from sugarcoat.testing import wait_until
from tests.examples.observe import SUGAR, Observer

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "systems" / "two_batteries.yaml"
ARGS = ["front_start:=70", "rear_start:=30.5", "threshold:=26"]


def _checks() -> list[tuple[str, str, Any, str]]:
    return [
        ("/front/battery_level", "std_msgs/msg/Float32", lambda m: 60.0 < m.data <= 70.0,
         "front pack publishes its own level (started at front_start:=70)"),
        ("/rear/battery_level", "std_msgs/msg/Float32", lambda m: 20.0 < m.data <= 30.5,
         "rear pack publishes its own level (started at rear_start:=30.5)"),
        ("/rosout", "rcl_interfaces/msg/Log", lambda m: m.msg.startswith("rear pack at "),
         "rear_low (on front_level and rear_level, threshold:=26) fired"),
    ]


def _parameter(observer: Observer, node: str, name: str, timeout: float = 20.0) -> Any:
    """The value of parameter ``name`` of ``node`` (GetParameters from the observer)."""
    from rcl_interfaces.srv import GetParameters

    client = observer.node.create_client(GetParameters, f"/{node}/get_parameters")
    try:
        assert client.wait_for_service(timeout_sec=timeout), f"no /{node}/get_parameters"
        future = client.call_async(GetParameters.Request(names=[name]))
        assert wait_until(future.done, timeout), "get_parameters did not answer"
        value = future.result().values[0]
        return value.double_value if value.type == 3 else value
    finally:
        observer.node.destroy_client(client)


def _run(argv: list[str]) -> tuple[Observer, subprocess.Popen[str]]:
    observer = Observer(_checks())
    proc = subprocess.Popen([SUGAR, "run", *argv, "--no-live", "--duration", "60"],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    return observer, proc


def _stop(observer: Observer, proc: subprocess.Popen[str]) -> str:
    try:
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
        observer.close()
    return out


@pytest.mark.timeout(120)
def test_one_file_included_twice_runs_with_command_line_args() -> None:
    observer, proc = _run([str(EXAMPLE), *ARGS])
    try:
        seen = observer.wait_all(45.0, proc)
        front = _parameter(observer, "front/battery", "initial_level")
        rear = _parameter(observer, "rear/battery", "initial_level")
        threshold = _parameter(observer, "watcher", "threshold")
    finally:
        out = _stop(observer, proc)
    assert seen, f"not observed: {[w for w, s in observer.seen.items() if not s]}\n{out[-3000:]}"
    assert (front, rear, threshold) == (70.0, 30.5, 26.0), out[-2000:]
    assert proc.returncode == 0, out[-3000:]
    assert "Traceback" not in out


@pytest.mark.timeout(120)
def test_the_expanded_view_runs_the_same(tmp_path: Path) -> None:
    expanded = tmp_path / "expanded.yaml"
    done = subprocess.run([SUGAR, "config", str(EXAMPLE), *ARGS, "-o", str(expanded)],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    text = expanded.read_text()
    assert "include" not in text and "$(" not in text
    observer, proc = _run([str(expanded)])
    try:
        seen = observer.wait_all(45.0, proc)
        front = _parameter(observer, "front/battery", "initial_level")
    finally:
        out = _stop(observer, proc)
    assert seen, f"not observed: {[w for w, s in observer.seen.items() if not s]}\n{out[-3000:]}"
    assert front == 70.0
    assert proc.returncode == 0, out[-3000:]
