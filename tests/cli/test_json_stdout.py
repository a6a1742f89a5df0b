"""``--format json`` verbs keep stdout for their JSON document alone.

Regression: a Fast DDS shared-memory error, written by the middleware to file descriptor 1
of the ``sugar`` process, once came out in front of ``sugar status --format json``
(tests/hosts/test_netns). Now a verb that runs ROS points descriptor 1 at stderr and
writes its own output to the saved real stdout (cli._output.keep_stdout_clean).

Real processes: ``sugar`` runs as a subprocess, against a real running system. Two real
writers to descriptor 1: Fast DDS itself (a profile file it cannot parse: it logs
``[XMLPARSER Error]`` to stdout when the verb's participant is made), and C-level writes
(libc ``write(1, ...)``, as the middleware does) made from inside the verb — while the
client asks the system and again after the JSON was printed.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from tests.control.harness import SUGAR, RunningSystem

pytestmark = [pytest.mark.timeout(240)]

SYSTEM = """\
version: 1
name: json_stdout
topics:
  level: {name: /json_stdout/level, type: Float32}
components:
  battery:
    type: demo.battery
    outputs: [level]
    config: {initial_level: 50.0, drain_per_second: 0.01}
events:
  low:
    when: level.data < 20.0
    do: {action: log, msg: low}
"""

NOISE = b"[RTPS_TRANSPORT_SHM Error] Failed init_port fastrtps_port7413 (from fd 1)\n"

#: ``sugar ARGS`` with every ControlClient request preceded by a C-level write to fd 1, and
#: one more at exit (after the verb printed its JSON)
WRAPPER = f"""\
import atexit, ctypes, sys
libc = ctypes.CDLL(None)
noise = {NOISE!r}
def write():
    libc.write(1, noise, len(noise))
from sugarcoat.control import client
for name in ("systems", "state", "command", "history"):
    original = getattr(client.ControlClient, name, None)
    if original is None:
        continue
    def noisy(self, *a, __o=original, **k):
        write()
        return __o(self, *a, **k)
    setattr(client.ControlClient, name, noisy)
atexit.register(write)
sys.argv = ["sugar", *sys.argv[1:]]
from sugarcoat.cli.app import main
main()
"""


@pytest.fixture(scope="module")
def system(tmp_path_factory: pytest.TempPathFactory) -> Any:
    tmp = Path(tmp_path_factory.mktemp("json_stdout"))
    file = tmp / "json_stdout.yaml"
    file.write_text(SYSTEM)
    run = RunningSystem(file, "threads", tmp / "sugar-run.log", name="json_stdout")
    try:
        run.wait_active()
        yield run
    finally:
        run.stop()


@pytest.fixture(scope="module")
def bad_profile(tmp_path_factory: pytest.TempPathFactory) -> dict[str, str]:
    path = Path(tmp_path_factory.mktemp("profile")) / "broken.xml"
    path.write_text('<?xml version="1.0"?>\n<dds><profiles><participant profile_name="p">'
                    "<rtps></participant></dds>\n")
    return {**os.environ, "FASTRTPS_DEFAULT_PROFILES_FILE": str(path)}


def _run(argv: list[str], env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    return subprocess.run(argv, capture_output=True, timeout=60, env=env)


def _parsed(proc: subprocess.CompletedProcess) -> Any:
    assert proc.returncode == 0, (proc.returncode, proc.stdout, proc.stderr)
    try:
        return json.loads(proc.stdout)
    except ValueError as exc:
        raise AssertionError(f"stdout is not one JSON document: {proc.stdout!r}") from exc


VERBS = [
    ["ls", "--format", "json"],
    ["status", "json_stdout", "--format", "json"],
    ["events", "json_stdout", "--format", "json"],
    ["call", "json_stdout", "battery.recharge", "--args", '{"level": 60.0}', "--format",
     "json"],
]


@pytest.mark.parametrize("verb", VERBS, ids=lambda v: v[0])
def test_a_fast_dds_error_on_stdout_goes_to_stderr(system: RunningSystem, bad_profile: Any,
                                                   verb: list[str]) -> None:
    proc = _run([SUGAR, *verb], env=bad_profile)
    doc = _parsed(proc)
    assert b"XMLPARSER" in proc.stderr  # the middleware did write: to stderr now
    if verb[0] == "ls":
        assert [r["system"] for r in doc if r["system"] == "json_stdout"] == ["json_stdout"]
    if verb[0] == "status":
        assert doc["system"] == "json_stdout"


@pytest.mark.parametrize("verb", VERBS, ids=lambda v: v[0])
def test_c_level_writes_to_fd_1_during_the_verb_go_to_stderr(system: RunningSystem,
                                                             verb: list[str]) -> None:
    proc = _run([sys.executable, "-c", WRAPPER, *verb])
    doc = _parsed(proc)
    assert NOISE in proc.stderr and NOISE not in proc.stdout
    assert proc.stderr.count(NOISE) >= 2  # during the verb and at exit, after the JSON
    if verb[0] == "call":
        assert doc == {"ok": True, "result": True}


def test_the_text_output_still_goes_to_stdout(system: RunningSystem) -> None:
    proc = _run([sys.executable, "-c", WRAPPER, "status", "json_stdout"])
    assert proc.returncode == 0, proc.stderr
    assert b"battery" in proc.stdout and NOISE not in proc.stdout


#: ``sugar components --format json`` with a C-level write to fd 1 while the component
#: types load (their modules are imported then)
COMPONENTS_WRAPPER = f"""\
import ctypes, sys
libc = ctypes.CDLL(None)
noise = {NOISE!r}
from sugarcoat.system import registry
original = registry.default_registry
def noisy(*a, **k):
    libc.write(1, noise, len(noise))
    return original(*a, **k)
registry.default_registry = noisy
sys.argv = ["sugar", "components", "demo.battery", "--format", "json"]
from sugarcoat.cli.app import main
main()
"""


def test_components_json_while_modules_write_to_fd_1() -> None:
    proc = _run([sys.executable, "-c", COMPONENTS_WRAPPER])
    doc = _parsed(proc)
    assert NOISE in proc.stderr and [c["type"] for c in doc] == ["demo.battery"]
