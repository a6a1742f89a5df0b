"""Test-session isolation: every pytest process gets its own ROS domain, localhost only.

``sugarcoat.testing.isolate_ros`` claims a ROS_DOMAIN_ID no other process on this machine
holds (flock), so parallel runs (xdist workers, two developers on one machine, a benchmark)
never see each other's nodes; child processes inherit it.

It also loads the suite's hypothesis profile, ``sugarcoat`` (``sugarcoat-ci`` when the
``CI`` environment variable is set): no wall-clock deadline and no health check that
depends on the machine's load (the suite runs on a loaded 2-core machine), and in CI a
fixed, derandomised seed and no example database, so a CI failure replays identically.
"""

from __future__ import annotations

import os

import pytest
from hypothesis import HealthCheck, settings

from sugarcoat.testing import isolate_ros

isolate_ros()

_LOAD_DEPENDENT = [HealthCheck.too_slow]  # the one health check that measures wall-clock time
settings.register_profile("sugarcoat", deadline=None, suppress_health_check=_LOAD_DEPENDENT)
settings.register_profile("sugarcoat-ci", parent=settings.get_profile("sugarcoat"),
                          derandomize=True, database=None, print_blob=True)
settings.load_profile("sugarcoat-ci" if os.environ.get("CI") else "sugarcoat")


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
