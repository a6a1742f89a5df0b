"""One launcher per system part: an exclusive lock per (user, ROS domain, system, host).

A second launch of the same system part on the same machine and ROS domain finds the lock
held and is refused before it creates a node or a process. The lock is a ``flock`` on a
file in ``$XDG_RUNTIME_DIR/sugarcoat`` (or ``/tmp/sugarcoat-<uid>``): the kernel drops it
when the holder's process ends, however it ends, so a killed launcher leaves no stale
lock. The file holds the holder's pid (for the error message only). Launchers of other
users or machines are found by the control plane's state topic instead (see
:meth:`sugarcoat.control.server.ControlServer.find_clash`).
"""

from __future__ import annotations

import fcntl
import logging
import os
import tempfile
from pathlib import Path

from sugarcoat.errors import ControlError

__all__ = ["RunLock", "lock_dir", "claim"]


def lock_dir() -> Path:
    """The folder of the lock files (created, mode 0700)."""
    runtime = os.environ.get("XDG_RUNTIME_DIR")
    base = Path(runtime) / "sugarcoat" if runtime and os.path.isdir(runtime) else Path(
        tempfile.gettempdir()) / f"sugarcoat-{os.getuid()}"
    base.mkdir(mode=0o700, parents=True, exist_ok=True)
    return base


class RunLock:
    """The exclusive lock of one system part.

    Args:
        system: the system's name (a ROS name token).
        host: the host part (a ROS name token).
        domain: the ROS domain id (default: ``ROS_DOMAIN_ID`` or 0).
    """

    def __init__(self, system: str, host: str, domain: str | None = None) -> None:
        dom = domain if domain is not None else (os.environ.get("ROS_DOMAIN_ID") or "0")
        self.system = system
        self.host = host
        self.path = lock_dir() / f"domain{dom.strip() or '0'}.{system}.{host}.lock"
        self._fd: int | None = None

    def acquire(self) -> None:
        """Take the lock.

        Raises:
            ControlError: another launcher of this system part holds it.
        """
        if self._fd is not None:
            return
        fd = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o600)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            try:
                holder = os.pread(fd, 32, 0).decode("ascii", "replace").strip() or "?"
            finally:
                os.close(fd)
            raise ControlError(
                f"system {self.system!r} (host {self.host}) is already running on this ROS "
                f"domain (launcher pid {holder}); nothing started",
                path="name",
                hint=f"stop it first (sugar shutdown {self.system}), or use another "
                "ROS_DOMAIN_ID",
            ) from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        self._fd = fd

    def release(self) -> None:
        """Drop the lock (idempotent)."""
        if self._fd is not None:
            try:
                fcntl.flock(self._fd, fcntl.LOCK_UN)
            finally:
                os.close(self._fd)
                self._fd = None

    @property
    def held(self) -> bool:
        """True while this object holds the lock."""
        return self._fd is not None


def claim(system: str, host: str, exclusive: bool) -> RunLock | None:
    """The held lock of ``system``/``host``; when another launcher holds it, raise
    (``exclusive``) or warn and return None (the control plane is then not served).

    Raises:
        ControlError: held elsewhere and ``exclusive``.
    """
    from sugarcoat.control.names import ros_token

    lock = RunLock(ros_token(system), host)
    try:
        lock.acquire()
    except ControlError as exc:
        if exclusive:
            raise
        logging.getLogger("sugarcoat.control").warning(
            "%s: the control plane is not served", exc.message)
        return None
    return lock

