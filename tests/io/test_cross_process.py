"""Publisher in a child process → GenericCallback here, through real DDS."""

from __future__ import annotations

import subprocess
import sys
import textwrap
import threading
from typing import Any

import numpy as np
import pytest

from sugarcoat.io import GenericCallback, Publisher, Topic
from tests.io._helpers import wait_for

pytestmark = [pytest.mark.ros]

CHILD = textwrap.dedent(
    """
    import sys, time
    import numpy as np
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from sugarcoat.io import GenericCallback, Publisher, Topic

    rclpy.init()
    node = rclpy.create_node("io_xproc_child")
    pub = Publisher(Topic("/io_xproc/image", "Image"))
    pub.attach(node)
    ack = GenericCallback(Topic("/io_xproc/ack", "Bool"))
    ack.subscribe(node)
    ex = SingleThreadedExecutor()
    ex.add_node(node)
    img = (np.arange(48 * 64 * 3) % 251).astype(np.uint8).reshape(48, 64, 3)
    deadline = time.monotonic() + 20.0
    while not ack.got_msg and time.monotonic() < deadline:
        pub.publish(img, frame_id="child_cam")
        ex.spin_once(timeout_sec=0.05)
    ex.shutdown()
    node.destroy_node()
    rclpy.try_shutdown()
    sys.exit(0 if ack.got_msg else 3)
    """
)


def test_image_from_child_process(ros_context: Any) -> None:
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    node = rclpy.create_node("io_xproc_parent", context=ros_context)
    executor = SingleThreadedExecutor(context=ros_context)
    executor.add_node(node)
    cb = GenericCallback(Topic("/io_xproc/image", "Image"))
    cb.subscribe(node)
    ack = Publisher(Topic("/io_xproc/ack", "Bool"))
    ack.attach(node)
    stop = threading.Event()

    def spin() -> None:
        while not stop.is_set() and ros_context.ok():
            executor.spin_once(timeout_sec=0.05)

    thread = threading.Thread(target=spin, daemon=True)
    thread.start()
    child = subprocess.Popen([sys.executable, "-c", CHILD], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
    try:
        assert wait_for(lambda: cb.got_msg, timeout=20.0), "no image from the child"
        expected = (np.arange(48 * 64 * 3) % 251).astype(np.uint8).reshape(48, 64, 3)
        np.testing.assert_array_equal(cb.get_output(), expected)
        assert cb.frame_id == "child_cam"
        assert cb.msg.header.stamp.sec > 0
        ack.publish(True)
        assert wait_for(lambda: child.poll() is not None, timeout=15.0,
                        on_retry=lambda: ack.publish(True))
        _, err = child.communicate(timeout=5)
        assert child.returncode == 0, err[-2000:]
    finally:
        if child.poll() is None:
            child.kill()
            child.communicate(timeout=5)
        stop.set()
        thread.join(timeout=5)
        executor.shutdown()
        node.destroy_node()
