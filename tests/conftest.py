"""Test-session isolation: every pytest process gets its own ROS domain, localhost only.

``sugarcoat.testing.isolate_ros`` claims a ROS_DOMAIN_ID no other process on this machine
holds (flock), so parallel runs (xdist workers, two developers on one machine, a benchmark)
never see each other's nodes; child processes inherit it.
"""

from __future__ import annotations

import os

import pytest

from sugarcoat.testing import isolate_ros

isolate_ros()


@pytest.fixture(scope="session")
def ros_domain_id() -> int:
    """The ROS_DOMAIN_ID this test session runs in (children inherit it)."""
    return int(os.environ["ROS_DOMAIN_ID"])


@pytest.fixture
def ros_context():
    """A fresh rclpy context for one test; shut down afterwards."""
    import rclpy
    from rclpy.context import Context

    ctx = Context()
    rclpy.init(context=ctx)
    try:
        yield ctx
    finally:
        ctx.try_shutdown()
