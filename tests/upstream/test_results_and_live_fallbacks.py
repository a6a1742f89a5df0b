"""Component actions return results; fallbacks read the latest message of their inputs."""

from __future__ import annotations

import json
import time
from typing import Any

import pytest

from sugarcoat.core import Action, ComponentFallbacks, Fallback
from sugarcoat.core.fallback_runner import FallbackRunner
from sugarcoat.core.services import execute_action
from sugarcoat.core.status import Status
from sugarcoat.io import Topic
from sugarcoat.launch import Launcher
from sugarcoat.utils import component_action
from tests.upstream.comps import BrokenUntilFixed, MarkConfig, Talker


class Reporter(BrokenUntilFixed):
    @component_action
    def report(self, level: float) -> dict[str, Any]:
        return {"level": level, "fixed": self.fixed}

    @component_action
    def refuse(self) -> bool:
        return False


def test_action_results_are_json_and_false_is_a_failure() -> None:
    comp = Reporter("results_comp")  # built before ROS: actions usable already
    reply = execute_action(comp, "report", json.dumps({"level": 3.5}))
    assert reply.success and json.loads(reply.response_json) == {"level": 3.5, "fixed": False}
    reply = execute_action(comp, "refuse", "")
    assert not reply.success and reply.response_json == "false"
    status = Status()
    status.set_fail_component(["results_comp"])
    runner = FallbackRunner(ComponentFallbacks(on_component_fail=Fallback(
        [comp.refuse, Action(method=comp.report, args=(1.0,))], max_retries=1)), status)
    assert runner.tick().outcome == "failed"       # False: a failed attempt
    assert runner.tick().outcome == "recovered"    # a dict result is a success
    assert status.is_healthy


@pytest.mark.ros
@pytest.mark.parametrize("form", ["python", "data"])
def test_fallback_reads_the_latest_input_message(form: str, tmp_path) -> None:
    topic = Topic(name=f"/live_in_{form}", msg_type="String")
    mark = tmp_path / "mark.txt"
    talker = Talker(f"live_talker_{form}", outputs=[topic],
                    config=MarkConfig(loop_rate=10.0, mark=f"hello-{form}"))
    comp = BrokenUntilFixed(f"live_fixed_{form}", inputs=[topic],
                            config=MarkConfig(loop_rate=10.0, mark=str(mark)))
    if form == "python":
        comp.fallbacks = ComponentFallbacks(on_component_fail=Fallback(
            Action(method=comp.fix, args=(topic.msg.data,))))
    else:  # the system-file form (MethodRef with a live kwarg)
        comp.fallbacks = {"on_component_fail": {"do": {
            "method": "fix", "kwargs": {"note": "${" + topic.name + ".data}", "times": 2}}}}
    la = Launcher(activation_timeout=20.0)
    la.add_pkg(components=[talker, comp])
    try:
        la.start()
        deadline = time.monotonic() + 15.0
        while not mark.exists() and time.monotonic() < deadline:
            time.sleep(0.05)
        assert mark.exists()
        note, times, _pid = mark.read_text().split(" ")
        assert note == f"hello-{form}" and times == ("1" if form == "python" else "2")
    finally:
        la.stop()
