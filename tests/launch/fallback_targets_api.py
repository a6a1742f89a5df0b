"""systems/fallback_targets.yaml written with the Python API (test_fallback_targets.py).

``python tests/launch/fallback_targets_api.py MODE SECONDS``: the same three components
and fallbacks. Threads mode builds the system actions with the :mod:`sugarcoat.actions`
factories; processes mode with ``actions.build_action`` (a component process gets its
fallbacks as data: a factory-built action has no data form).
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))


def main(mode: str, seconds: float) -> int:
    import rclpy
    from rclpy.context import Context
    from rclpy.signals import SignalHandlerOptions

    from sugarcoat import actions
    from sugarcoat.core import Action
    from sugarcoat.core.fallbacks import ComponentFallbacks, Fallback
    from sugarcoat.demo.battery import BatterySimulator
    from sugarcoat.demo.flaky import FlakyComponent
    from sugarcoat.io import Topic
    from sugarcoat.launch import Launcher

    data = mode == "processes"

    def act(action: str, **params: Any) -> Any:
        if data:
            return actions.build_action(action, params)
        factories = {"set_param": lambda p: actions.update_parameter(
                         p["component"], p["name"], p["value"]),
                     "call_component_action": lambda p: actions.call_component_action(
                         p["component"], p["method"], p["kwargs"]),
                     "stop": lambda p: actions.stop(p["component"]),
                     "start": lambda p: actions.start(p["component"]),
                     "restart": lambda p: actions.restart(p["component"]),
                     "set_params": lambda p: actions.set_params(p["component"], p["params"]),
                     "log": lambda p: actions.log(p["msg"])}
        return factories[action](params)

    ctx = Context()
    rclpy.init(context=ctx, signal_handler_options=SignalHandlerOptions.NO)
    level = Topic("/fbt_level", "Float32")
    battery = BatterySimulator("battery", outputs=[level], context=ctx,
                               config={"drain_per_second": 1.5})
    driver = FlakyComponent(
        "driver", context=ctx,
        config={"fail_after": 0.3, "fix_works": False, "fallback_rate": 10.0})
    driver.fallbacks = ComponentFallbacks(
        on_component_fail=Fallback(Action(driver.fix), max_retries=0),
        on_giveup=Fallback([
            act("set_param", component="battery", name="drain_per_second", value=0.0),
            act("call_component_action", component="battery", method="recharge",
                kwargs={"level": 42.0}),
            act("stop", component="battery"),
            act("start", component="battery"),
            act("restart", component="battery"),
            act("set_params", component="battery", params={"min_level": 5.0}),
            act("log", msg="driver: every targeted fallback action ran"),
        ], max_retries=3))  # a reply lost under load fails one attempt, not the chain
    selfheal = FlakyComponent("selfheal", context=ctx,
                              config={"fail_after": 1.0, "fallback_rate": 10.0})
    selfheal.fallbacks = ComponentFallbacks(
        on_component_fail=Fallback(act("restart", component="selfheal"), max_retries=3))
    launcher = Launcher(activation_timeout=15.0, name="fbtargets_api")
    launcher.add_pkg([battery, driver, selfheal], multiprocessing=data,
                     depends_on={"driver": ["battery"]})
    result = launcher.bringup(duration=seconds)
    return result.exit_code


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1], float(sys.argv[2])))
