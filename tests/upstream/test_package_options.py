"""Per-package options of add_pkg, observed in the output of a real run.

``ros_log_level`` (the package's component loggers) and ``rclpy_log_level`` (ROS's own
loggers where the package runs: its processes in processes mode, the launcher's process in
threads mode), plus topic processors defined in the script (``__main__``) in both modes.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from sugarcoat.core import BaseComponent
from sugarcoat.errors import LaunchError
from sugarcoat.io import Topic
from sugarcoat.launch import Launcher

RECIPE = Path(__file__).parent / "recipes" / "pkg_options_recipe.py"
REPO = Path(__file__).resolve().parents[2]


def _run(mode: str, options: str = "levels") -> str:
    env = dict(os.environ, PYTHONPATH=str(REPO), RCUTILS_COLORIZED_OUTPUT="0")
    proc = subprocess.run([sys.executable, str(RECIPE), mode, options], capture_output=True,
                          text=True, timeout=120, env=env, cwd=str(RECIPE.parent))
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out[-3000:]
    assert "OPT done" in out and "OPT stopped (stopped) exit=0" in out, out[-3000:]
    assert "Traceback" not in out, out[-3000:]
    return out


@pytest.mark.ros
@pytest.mark.parametrize("mode", ["threads", "processes"])
def test_log_levels_and_script_processors_in_a_real_run(mode: str) -> None:
    out = _run(mode)  # "OPT done": the listener heard "<HI!>" (shout, then bracket)
    tail = out[-3000:]
    # ros_log_level: the talker's package logs debug lines, the listener's does not
    assert "[opt_talker]: OPT talker debug line" in out, tail
    assert "OPT listener debug line" not in out, tail
    # rclpy_log_level: ROS's own debug lines where the talker's package runs
    assert "[rcl]: Initializing node 'opt_talker'" in out, tail
    if mode == "processes":  # the listener's process keeps ROS's default level
        assert "Initializing node 'opt_listener'" not in out, tail
        assert "Initializing node 'sugarcoat_launcher" not in out, tail


@pytest.mark.ros
def test_processors_from_the_script_run_in_component_processes() -> None:
    out = _run("processes", "plain")  # shout (talker's process), bracket (listener's)
    assert "[rcl]:" not in out and "debug line" not in out, out[-3000:]


def test_rclpy_log_level_is_checked_and_one_per_process_in_threads_mode() -> None:
    la = Launcher()
    with pytest.raises(LaunchError, match="rclpy_log_level"):
        la.add_pkg([BaseComponent("lvl_a")], rclpy_log_level="loud")
    la.add_pkg([BaseComponent("lvl_b")], rclpy_log_level="debug")
    with pytest.raises(LaunchError) as ei:
        la.add_pkg([BaseComponent("lvl_c")], rclpy_log_level="warn")
    assert "one rclpy_log_level" in str(ei.value) and "lvl_b" in str(ei.value)
    la.add_pkg([BaseComponent("lvl_d")], rclpy_log_level="debug")  # the same level: fine
    mp = Launcher()  # processes mode: one process per component, packages may differ
    mp.add_pkg([BaseComponent("lvl_e")], multiprocessing=True, rclpy_log_level="debug")
    mp.add_pkg([BaseComponent("lvl_f")], multiprocessing=True, rclpy_log_level="warn")


def test_a_processor_no_process_can_import_is_refused_at_add_pkg_by_name() -> None:
    out = Topic(name="/lvl_out", msg_type="String")
    comp = BaseComponent("proc_lambda", outputs=[out])
    comp.add_publisher_preprocessor(out.name, lambda d: d)
    with pytest.raises(LaunchError) as ei:
        Launcher().add_pkg([comp], multiprocessing=True)
    text = str(ei.value)
    assert "publisher preprocessor of proc_lambda./lvl_out" in text and "lambda" in text
    assert "threads mode" in text  # what to do
    Launcher().add_pkg([comp])  # threads mode runs it in-process
