"""Helpers for tests and benchmarks of Sugarcoat systems (no rclpy at import).

:func:`isolate_ros` gives the calling process a ROS domain that no other process on this
machine using the same helper holds, and limits discovery to localhost, so that parallel
test sessions, pytest workers and benchmarks never see each other's nodes.
"""

from __future__ import annotations

import fcntl
import os
import random
import tempfile
from typing import IO

__all__ = ["isolate_ros", "claim_ros_domain"]

_HELD: list[IO[str]] = []  # open lock files: the claims, held for the process' life


def claim_ros_domain(first: int = 1, last: int = 200) -> int:
    """Claim a free ROS domain id in ``first..last`` with an exclusive ``flock``.

    Children inherit the claim through ROS_DOMAIN_ID; the lock is held until this process
    exits.

    Raises:
        RuntimeError: every domain in the range is held.
    """
    span = last - first + 1
    start = random.SystemRandom().randrange(span)
    for i in range(span):
        domain = first + (start + i) % span
        fh = open(os.path.join(tempfile.gettempdir(), f"sugarcoat-domain-{domain}.lock"), "w")
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            fh.close()
            continue
        _HELD.append(fh)
        return domain
    raise RuntimeError(f"no free ROS_DOMAIN_ID in {first}..{last}")


def isolate_ros(log_dir: str | None = None) -> int:
    """Set ROS_DOMAIN_ID (a claimed one), localhost-only discovery and a log directory.

    Returns:
        The domain id.
    """
    domain = claim_ros_domain()
    os.environ["ROS_DOMAIN_ID"] = str(domain)
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    os.environ.setdefault(
        "ROS_LOG_DIR", log_dir or os.path.join(tempfile.gettempdir(), "sugarcoat-ros-logs"))
    os.environ.setdefault("HOME", tempfile.gettempdir())
    return domain
