"""The dashboard tests' parts: ``sugar run --ui`` in a subprocess, and a ROS node that
publishes what the tests send to the system (alarm values, camera Images)."""

from __future__ import annotations

import re
import sys
import time
from pathlib import Path
from typing import Any

from sugarcoat.testing import wait_until
from tests.sugar_process import SugarProcess

__all__ = ["SUGAR", "FILE", "UiRun", "Peer"]

SUGAR = str(Path(sys.executable).with_name("sugar"))
FILE = Path(__file__).parent / "systems" / "ui_demo.yaml"
_URL = re.compile(r"dashboard: (http://\S+)")


class UiRun(SugarProcess):
    """``sugar run FILE --no-live --ui --ui-bind 127.0.0.1:0`` in a subprocess; ``url`` is
    the address it printed."""

    def __init__(self, log: Path, *extra: str) -> None:
        super().__init__([SUGAR, "run", str(FILE), "--no-live", "--ui", "--ui-bind",
                          "127.0.0.1:0", *extra], log)
        found = wait_until(lambda: self.proc.poll() is not None or _URL.search(self.output()),
                           30.0, 0.05)
        assert found and self.proc.poll() is None, f"no dashboard address: {self.output()}"
        self.url = found.group(1).split("#")[0]
        from sugarcoat.testing import children_of

        #: the dashboard's process (sugar run --ui runs it as a child)
        self.children = set(children_of(self.proc.pid))



class Peer:
    """A ROS node of the test (own context, spun in a thread): publishes alarms and Images,
    reads a component's parameters."""

    def __init__(self) -> None:
        import threading

        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.node import Node
        from sensor_msgs.msg import Image
        from std_msgs.msg import Float32

        self.ctx = Context()
        rclpy.init(context=self.ctx)
        self.node = Node("ui_test_peer", context=self.ctx)
        self.alarm = self.node.create_publisher(Float32, "/ui_demo/alarm", 10)
        self.camera = self.node.create_publisher(Image, "/ui_demo/camera", 10)
        self._ex = SingleThreadedExecutor(context=self.ctx)
        self._ex.add_node(self.node)
        self._running = True
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        while self._running:
            try:
                self._ex.spin_once(timeout_sec=0.05)
            except Exception:  # noqa: BLE001 - shutting down
                return

    def wait_monitor_matched(self, timeout: float = 20.0) -> None:
        """Until the system's monitor reads the alarm topic and this publisher matched it."""
        def matched() -> bool:
            infos = self.node.get_subscriptions_info_by_topic("/ui_demo/alarm")
            return (any("monitor" in i.node_name for i in infos)
                    and self.alarm.get_subscription_count() >= len(infos))

        assert wait_until(matched, timeout, 0.05), "the monitor never subscribed to the alarm"

    def send_alarm(self, value: float) -> float:
        """Publish ``value`` on the alarm topic; returns the time it was sent."""
        from std_msgs.msg import Float32

        sent = time.monotonic()
        self.alarm.publish(Float32(data=float(value)))
        return sent

    def send_image(self, width: int = 8, height: int = 6) -> None:
        """Publish an rgb8 Image: red left half, blue right half."""
        from sensor_msgs.msg import Image

        row = bytes([255, 0, 0] * (width // 2) + [0, 0, 255] * (width - width // 2))
        msg = Image(height=height, width=width, encoding="rgb8", step=3 * width,
                    data=row * height)
        self.camera.publish(msg)

    def parameter(self, node: str, name: str, timeout: float = 10.0) -> Any:
        """The value of ROS parameter ``name`` of ``node`` (through its get_parameters)."""
        from rcl_interfaces.srv import GetParameters
        from rclpy.parameter import parameter_value_to_python

        cli = self.node.create_client(GetParameters, f"/{node}/get_parameters")
        try:
            assert cli.wait_for_service(timeout_sec=timeout), f"/{node} has no parameters"
            fut = cli.call_async(GetParameters.Request(names=[name]))
            assert wait_until(fut.done, timeout, 0.02), "get_parameters did not answer"
            return parameter_value_to_python(fut.result().values[0])
        finally:
            self.node.destroy_client(cli)

    def set_parameter(self, node: str, name: str, value: Any, timeout: float = 10.0) -> None:
        """Set ROS parameter ``name`` of ``node`` through its set_parameters, as ``ros2 param
        set`` would (not through Sugarcoat)."""
        from rcl_interfaces.srv import SetParameters
        from rclpy.parameter import Parameter

        cli = self.node.create_client(SetParameters, f"/{node}/set_parameters")
        try:
            assert cli.wait_for_service(timeout_sec=timeout), f"/{node} has no parameters"
            req = SetParameters.Request(parameters=[Parameter(name, value=value)
                                                    .to_parameter_msg()])
            fut = cli.call_async(req)
            assert wait_until(fut.done, timeout, 0.02), "set_parameters did not answer"
            result = fut.result().results[0]
            assert result.successful, result.reason
        finally:
            self.node.destroy_client(cli)

    def close(self) -> None:
        """Stop spinning; shut the context down."""
        self._running = False
        self._thread.join(timeout=2.0)
        self.node.destroy_node()
        self.ctx.try_shutdown()
