"""The upstream ``Launcher`` methods a ported recipe calls (mixed into :class:`Launcher`).

Upstream Sugarcoat's launcher (``ros_sugar.launch.launcher``) has, besides ``add_pkg`` and
``bringup``: ``on_process_fail(max_retries)``, the ``fallback_rate`` property (get: per
component; set: every component), and ``configure(config_file, component_name=None)``.
Here they act on what the Launcher already has (its restart policy, the components'
configs and config files), so a recipe calling them runs unchanged. ``add_pkg``'s
``package_name`` / ``executable_entry_point`` name the ROS package whose executable runs
a component process upstream; here a component process is ``python -m
sugarcoat.launch.executable`` (no colcon package), so they are checked and not needed
(:func:`check_package_args`).
"""

from __future__ import annotations

import dataclasses
from typing import Any

from sugarcoat.errors import LaunchError
from sugarcoat.launch.description import ComponentSpec
from sugarcoat.limits import MAX_FALLBACK_RATE_HZ, check_rate

__all__ = ["UpstreamLauncherAPI", "check_package_args"]


def check_package_args(package_name: Any, executable_entry_point: Any) -> None:
    """``add_pkg``'s upstream ``package_name`` / ``executable_entry_point``: text or None.

    Raises:
        LaunchError: another type (naming the argument).
    """
    for what, value in (("package_name", package_name),
                        ("executable_entry_point", executable_entry_point)):
        if value is not None and not isinstance(value, str):
            raise LaunchError(f"add_pkg {what} must be a string", path=f"add_pkg.{what}",
                              expected="str or None", got=value)


def _name(component: Any) -> str:
    return component.name if isinstance(component, ComponentSpec) else str(component.get_name())


class UpstreamLauncherAPI:
    """Upstream's launcher methods, over the Launcher's ``_components`` and policy."""

    _components: list[Any]
    restart_policy: Any
    _backend: Any

    def on_process_fail(self, max_retries: int = 3) -> None:
        """Respawn a component process that fails, up to ``max_retries`` times (upstream).

        Sets the restart policy to ``on-failure`` with that budget, counted over the whole
        run (upstream never forgets a retry). Threads mode has no process to respawn.

        Raises:
            LaunchError: ``max_retries`` is not a positive int, or the launcher started.
        """
        if isinstance(max_retries, bool) or not isinstance(max_retries, int) \
                or max_retries < 1:
            raise LaunchError("max_retries must be a positive integer",
                              path="on_process_fail.max_retries", expected="int >= 1",
                              got=max_retries)
        if self._backend is not None:
            raise LaunchError("on_process_fail() after start()")
        self.restart_policy = dataclasses.replace(
            self.restart_policy, policy="on-failure", max_restarts=max_retries,
            window=float("inf"))

    @property
    def fallback_rate(self) -> dict[str, float]:
        """``{component: fallback_rate (Hz)}``."""
        out: dict[str, float] = {}
        for comp in self._components:
            config = comp.config if isinstance(comp, ComponentSpec) else getattr(
                comp, "config", None)
            if isinstance(config, dict):
                if "fallback_rate" in config:
                    out[_name(comp)] = float(config["fallback_rate"])
            elif config is not None and hasattr(config, "fallback_rate"):
                out[_name(comp)] = float(config.fallback_rate)
        return out

    @fallback_rate.setter
    def fallback_rate(self, value: float) -> None:
        """Set every component's ``fallback_rate`` (checked against :mod:`sugarcoat.limits`)."""
        rate = check_rate(value, what="fallback_rate", maximum=MAX_FALLBACK_RATE_HZ,
                          path="launcher.fallback_rate")
        if self._backend is not None:
            raise LaunchError("fallback_rate set after start()",
                              hint="set it before bringup(), as upstream does")
        for comp in self._components:
            if isinstance(comp, ComponentSpec):
                comp.config = {**comp.config, "fallback_rate": rate}
            elif getattr(comp, "config", None) is not None:
                comp.config.fallback_rate = rate

    def configure(self, config_file: str, component_name: str | None = None) -> None:
        """Give one component (or all) ``config_file`` (its ``/**`` and own section),
        loaded when the component configures.

        Raises:
            LaunchError: no component named ``component_name``, or the launcher started.
        """
        if self._backend is not None:
            raise LaunchError("configure() after start()")
        chosen = [c for c in self._components
                  if component_name is None or _name(c) == component_name]
        if component_name is not None and not chosen:
            raise LaunchError(f"no component named {component_name!r}",
                              path="configure.component_name",
                              expected=sorted(_name(c) for c in self._components),
                              got=component_name)
        for comp in chosen:
            comp.config_file = str(config_file)
