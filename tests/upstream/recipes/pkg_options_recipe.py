"""An upstream-style recipe using per-package options, classes and processors in the script.

    python pkg_options_recipe.py [threads|processes] [levels|plain]

Two packages: the talker's with ``ros_log_level="debug"`` and ``rclpy_log_level="debug"``,
the listener's with neither. The talker's output goes through a publisher preprocessor
(``shout``) and the listener's input through a callback postprocessor (``bracket``), both
defined here, in ``__main__``: in processes mode the component processes find them in this
script. The listener republishes what it heard; once that is ``<HI!>`` the launcher shuts
down (``OPT done``).
"""

from __future__ import annotations

import sys
from typing import Any

from sugarcoat.config import BaseComponentConfig
from sugarcoat.core import Action, BaseComponent, Event
from sugarcoat.io import Topic
from sugarcoat.launch import Launcher


def shout(data: str) -> str:
    return data.upper() + "!"


def bracket(text: str) -> str:
    return f"<{text}>"


class Talker(BaseComponent):
    def _execution_step(self) -> None:
        self.get_logger().debug("OPT talker debug line")
        self.publishers_dict[self.outputs[0].name].publish("hi")


class Listener(BaseComponent):
    def __init__(self, component_name: str, **kwargs: Any) -> None:
        super().__init__(component_name, **kwargs)

    def _execution_step(self) -> None:
        self.get_logger().debug("OPT listener debug line")
        cb = self.callbacks.get(self.inputs[0].name)
        out = cb.get_output() if cb is not None else None
        if out is not None:
            self.publishers_dict[self.outputs[0].name].publish(out)


words = Topic(name="opt_words", msg_type="String")
heard = Topic(name="opt_heard", msg_type="String")
talker = Talker("opt_talker", outputs=[words], config=BaseComponentConfig(loop_rate=10.0))
listener = Listener("opt_listener", inputs=[words], outputs=[heard],
                    config=BaseComponentConfig(loop_rate=10.0))
talker.add_publisher_preprocessor(words.name, shout)
listener.add_callback_postprocessor(words.name, bracket)


def main(mode: str, levels: bool) -> int:
    processes = mode == "processes"
    launcher = Launcher(activation_timeout=30.0)

    def done() -> bool:
        print("OPT done", flush=True)
        launcher.request_shutdown()
        return True

    options = {"ros_log_level": "debug", "rclpy_log_level": "debug"} if levels else {}
    launcher.add_pkg(components=[talker], multiprocessing=processes, **options)
    launcher.add_pkg(components=[listener], multiprocessing=processes,
                     events_actions={Event(heard.msg.data == "<HI!>", handle_once=True):
                                     Action(method=done)})
    result = launcher.bringup(duration=60.0)
    print(f"OPT stopped ({result.reason}) exit={result.exit_code}", flush=True)
    return result.exit_code


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1] if len(sys.argv) > 1 else "threads",
                          (sys.argv[2] if len(sys.argv) > 2 else "levels") == "levels"))
