"""Upstream-style recipes: components built before ROS, the Launcher brings ROS up."""

from __future__ import annotations

import re
import subprocess
import sys
import threading
from pathlib import Path
from typing import Any

import pytest

from sugarcoat.core import Action, BaseComponent, Event
from sugarcoat.io import Topic
from sugarcoat.launch import Launcher
from sugarcoat.utils import component_action

RECIPE = Path(__file__).parent / "recipes" / "battery_recipe.py"
pytestmark = pytest.mark.ros


def run_recipe(mode: str, seconds: float, timeout: float = 120.0) -> str:
    proc = subprocess.run([sys.executable, str(RECIPE), mode, str(seconds)],
                          capture_output=True, text=True, timeout=timeout)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out[-3000:]
    return out


def check_recipe_events(out: str) -> None:
    """Every event fired once, in upstream's documented way."""
    assert out.count("RECIPE driver halted") == 1, out[-3000:]  # simple event, on_change
    composed = re.findall(r"RECIPE composed fired at ([0-9.]+)", out)
    assert len(composed) == 1 and float(composed[0]) < 15.0, out[-3000:]
    reports = re.findall(r"RECIPE report level=([0-9.]+)", out)  # live value, handle_once
    assert len(reports) == 1 and float(reports[0]) < 10.0, out[-3000:]
    assert "RECIPE stopped (stopped) exit=0" in out
    assert "Traceback" not in out


def test_recipe_without_rclpy_init_threads() -> None:
    check_recipe_events(run_recipe("threads", 5.0))


class Talker(BaseComponent):
    def _execution_step(self) -> None:
        self.publishers_dict[self.outputs[0].name].publish(1.0)


class Listener(BaseComponent):
    def __init__(self, component_name: str, **kwargs: Any) -> None:
        super().__init__(component_name, **kwargs)
        self.heard = threading.Event()

    @component_action
    def mark(self) -> bool:
        self.heard.set()
        return True


@pytest.mark.parametrize("order", ["before_ros", "mixed"])
def test_launcher_brings_up_components_built_before_ros(order: str, ros_context) -> None:
    """Both orders: every component built before ROS (the launcher owns a context), or one
    built in the user's initialised context and one before (it joins that context)."""
    topic = Topic(name=f"up_level_{order}", msg_type="Float32")
    extra = {"context": ros_context} if order == "mixed" else {}
    talker = Talker(f"up_talker_{order}", outputs=[topic], **extra)
    listener = Listener(f"up_listener_{order}", inputs=[topic])
    assert not listener.has_ros_node
    assert talker.has_ros_node is (order == "mixed")
    la = Launcher(activation_timeout=20.0)
    la.add_pkg(components=[talker, listener],
               events_actions={Event(topic.msg.data > 0.5, handle_once=True):
                               Action(method=listener.mark)},
               multiprocessing=False)
    try:
        la.start()
        assert listener.has_ros_node and talker.has_ros_node
        assert listener.lifecycle_state == "active"
        if order == "mixed":
            assert listener.context is ros_context
        else:
            assert listener.context is la.backend.context and listener.context.ok()
        assert listener.heard.wait(15.0)
    finally:
        result = la.stop()
    assert result.exit_code == 0


def test_recipe_without_rclpy_init_processes_class_in_script() -> None:
    """The same recipe, multiprocessing=True: each child imports the script's classes
    (without running its __main__ block) and the bound-method actions run in the
    component's process (ExecuteMethod)."""
    check_recipe_events(run_recipe("processes", 8.0))
