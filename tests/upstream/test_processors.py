"""Topic pre/post-processors (upstream's add_publisher_preprocessor and co)."""

from __future__ import annotations

import threading
from pathlib import Path
from typing import Any

import pytest

from sugarcoat.core import Action, Event
from sugarcoat.errors import ComponentError, LaunchError
from sugarcoat.io import Topic
from sugarcoat.launch import Launcher
from sugarcoat.launch.description import describe_component
from tests.upstream.comps import MarkConfig, Talker, shout

REPO = Path(__file__).resolve().parents[2]


class Listener(Talker):
    def __init__(self, component_name: str, **kwargs: Any) -> None:
        super().__init__(component_name, **kwargs)
        self.outputs_seen: list[Any] = []
        self.got = threading.Event()

    def _execution_step(self) -> None:
        cb = self.callbacks.get(self.inputs[0].name)
        out = cb.get_output() if cb is not None else None
        if out is not None:
            self.outputs_seen.append(out)
            self.got.set()


def test_processors_refuse_unknown_topics_and_non_importable_callables() -> None:
    out = Topic(name="/p_out", msg_type="String")
    comp = Talker("proc_refuse", outputs=[out])
    with pytest.raises(ComponentError, match="no output"):
        comp.add_publisher_preprocessor("/nope", shout)
    comp.add_publisher_preprocessor("/p_out", shout)
    assert describe_component(comp).processors == {
        "pre": {"/p_out": ["tests.upstream.comps:shout"]}}
    comp.add_publisher_preprocessor("/p_out", lambda d: d)
    with pytest.raises(LaunchError, match="cannot run in a component process") as ei:
        describe_component(comp)
    assert ei.value.path == "components.proc_refuse.processors.pre./p_out[1]"


@pytest.mark.ros
@pytest.mark.parametrize("mode", ["threads", "processes"])
def test_pre_and_post_processors_transform_the_data(mode: str, monkeypatch) -> None:
    monkeypatch.setenv("PYTHONPATH", str(REPO))
    topic = Topic(name=f"/p_data_{mode}", msg_type="String")
    talker = Talker(f"proc_talker_{mode}", outputs=[topic],
                    config=MarkConfig(loop_rate=10.0, mark="hi"))
    talker.add_publisher_preprocessor(topic.name, shout)
    heard = threading.Event()
    la = Launcher(activation_timeout=30.0)
    if mode == "threads":
        listener = Listener(f"proc_listener_{mode}", inputs=[topic],
                            config=MarkConfig(loop_rate=10.0))
        listener.add_callback_postprocessor(topic.name, lambda s: f"<{s}>")
        la.add_pkg(components=[talker, listener])
        check = lambda: listener.got.wait(15.0) and listener.outputs_seen[0] == "<HI!>"  # noqa: E731
    else:
        la.add_pkg(components=[talker], multiprocessing=True,
                   events_actions={Event(topic.msg.data == "HI!", handle_once=True):
                                   Action(method=lambda: heard.set())})
        check = lambda: heard.wait(20.0)  # noqa: E731
    try:
        la.start()
        assert check()
    finally:
        la.stop()


def test_unknown_processor_in_a_description_is_a_launch_error() -> None:
    from sugarcoat.launch.description import ComponentSpec

    spec = ComponentSpec(name="proc_bad", component_type="tests.upstream.comps:Talker",
                         outputs=[Topic(name="/p_bad", msg_type="String").to_dict()],
                         processors={"pre": {"/p_bad": ["tests.upstream.comps:nope"]}})
    with pytest.raises(LaunchError, match="cannot import processor"):
        spec.build()
