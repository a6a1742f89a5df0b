"""Per-package ROS-internal log levels (upstream's ``add_pkg(..., rclpy_log_level=...)``).

``ros_log_level`` sets the level of a package's component loggers (their config's
``log_level``). ``rclpy_log_level`` sets the level of ROS's own loggers — ``rcl``,
``rmw_*``, ``rclpy`` and every logger without a level of its own — in the process that
runs the package's components:

- processes mode: each of the package's component processes starts rclpy with
  ``--ros-args --log-level LEVEL`` (the ``rclpy_log_level`` of its description), as
  upstream passes it to the component's process; packages may differ;
- threads mode: every component shares the launcher's process, where those loggers exist
  once: the level is set there (rcutils' default level) before the nodes are made, and
  two packages asking for different levels are refused at ``add_pkg``.

A component's own logger keeps its ``log_level`` (set explicitly, so the default does not
reach it).
"""

from __future__ import annotations

from collections.abc import Sequence

from sugarcoat.errors import LaunchError

__all__ = ["RCLPY_LEVELS", "check_rclpy_level", "ros_log_args", "RclpyLogLevels"]

RCLPY_LEVELS = ("debug", "info", "warn", "error", "fatal")


def check_rclpy_level(level: object, path: str = "add_pkg.rclpy_log_level") -> str:
    """``level`` if it is one of :data:`RCLPY_LEVELS`, else a LaunchError."""
    if not isinstance(level, str) or level not in RCLPY_LEVELS:
        raise LaunchError("unknown rclpy_log_level", path=path,
                          expected="|".join(RCLPY_LEVELS), got=level)
    return level


def ros_log_args(program: str, level: str | None) -> list[str] | None:
    """``rclpy.init(args=...)`` for a component process (None: no level given)."""
    if level is None:
        return None
    return [program, "--ros-args", "--log-level", check_rclpy_level(level)]


class RclpyLogLevels:
    """The ``rclpy_log_level`` of each package's components, gathered by ``add_pkg``."""

    def __init__(self) -> None:
        self._by_component: dict[str, str] = {}
        self._threads: tuple[str, list[str]] | None = None  # (level, components)
        self._previous: int | None = None  # the process's default level before apply_here

    def add(self, names: Sequence[str], level: str | None, multiprocessing: bool) -> None:
        """Record ``level`` for ``names`` (checked; all or nothing).

        Raises:
            LaunchError: an unknown level, or (threads mode) a level other than the one a
                previous package asked for.
        """
        if level is None:
            return
        check_rclpy_level(level)
        if not multiprocessing:
            if self._threads is not None and self._threads[0] != level:
                raise LaunchError(
                    "in threads mode every package shares one process, so one rclpy_log_level",
                    path="add_pkg.rclpy_log_level", expected=self._threads[0], got=level,
                    hint=f"components {', '.join(self._threads[1])} asked for "
                    f"{self._threads[0]!r}: give every package the same level, or run them "
                    "with multiprocessing=True (one process each)")
            self._threads = (level, [*(self._threads or ("", []))[1], *names])
        for name in names:
            self._by_component[name] = level

    def of(self, name: str) -> str | None:
        """The level of component ``name`` (None: ROS's default)."""
        return self._by_component.get(name)

    def apply_here(self) -> None:
        """Threads mode: set the level in this process (before the nodes are made)."""
        if self._threads is None or self._previous is not None:
            return
        import rclpy.logging

        severity = rclpy.logging.get_logging_severity_from_string(self._threads[0])
        self._previous = int(rclpy.logging.get_logger_effective_level(""))
        rclpy.logging.set_logger_level("", severity)  # "": rcutils' default level

    def restore(self) -> None:
        """Threads mode: put back the level :meth:`apply_here` replaced (at shutdown)."""
        if self._previous is None:
            return
        import rclpy.logging

        previous, self._previous = self._previous, None
        rclpy.logging.set_logger_level("", previous)
