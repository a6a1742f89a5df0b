"""Test-session isolation: every pytest worker gets its own ROS domain, localhost only.

ROS_DOMAIN_ID is derived from the worker id and the process id so that parallel runs
(xdist workers, two developers on one machine) never see each other's nodes.
"""

from __future__ import annotations

import fcntl
import os
import random
import tempfile

import pytest

_DOMAIN_LOCK = None  # held open for the whole session: the claim on our domain id


def _claim_domain() -> int:
    """Claim a ROS domain id no other test process on this machine holds (flock)."""
    global _DOMAIN_LOCK
    start = random.SystemRandom().randrange(1, 200)
    for i in range(200):
        domain = 1 + (start + i) % 200
        fh = open(os.path.join(tempfile.gettempdir(), f"sugarcoat-domain-{domain}.lock"), "w")
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            fh.close()
            continue
        _DOMAIN_LOCK = fh
        return domain
    raise RuntimeError("no free ROS_DOMAIN_ID in 1..200")


os.environ["ROS_DOMAIN_ID"] = str(_claim_domain())
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.setdefault("ROS_LOG_DIR", os.path.join(tempfile.gettempdir(), "sugarcoat-test-ros-logs"))
os.environ.setdefault("HOME", tempfile.gettempdir())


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
