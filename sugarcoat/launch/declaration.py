"""What a launcher is given before it starts: packages of components and their events.

:class:`PackageDeclaration` is the declaration half of :class:`~sugarcoat.launch.Launcher`
(``add_pkg``, ``on``, ``on_giveup``); nothing here runs ROS.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import TYPE_CHECKING, Any

from sugarcoat.errors import LaunchError
from sugarcoat.launch.description import ComponentSpec

if TYPE_CHECKING:
    from sugarcoat.launch.backend import LauncherBackend
from sugarcoat.launch.upstream_api import check_package_args

__all__ = ["PackageDeclaration"]


def _name_of(component: Any) -> str:
    if isinstance(component, ComponentSpec):
        return component.name
    return str(component.get_name())


def _set_log_level(components: Sequence[Any], level: str) -> None:
    """Set ``log_level`` of every component of a package (validated, all or nothing)."""
    levels = ("debug", "info", "warn", "error")
    if level not in levels:
        raise LaunchError("unknown ros_log_level", path="add_pkg.ros_log_level",
                          expected="|".join(levels), got=level)
    for comp in components:
        if isinstance(comp, ComponentSpec):
            comp.config = {**comp.config, "log_level": level}
        elif getattr(comp, "config", None) is not None:
            comp.config.log_level = level
            apply = getattr(comp, "_apply_log_level", None)
            if callable(apply):
                apply()


class PackageDeclaration:
    """``add_pkg`` / ``on`` / ``on_giveup`` of the Launcher (its declaration state)."""

    # the Launcher's state this part fills
    _backend: LauncherBackend | None
    _components: list[Any]
    _depends_on: dict[str, list[str]]
    _events_actions: dict[Any, list[Any]]
    _giveup_hooks: list[Callable[[str], Any]]
    _multiprocessing: bool | None
    _rclpy_levels: Any
    _to_activate: list[str]

    def add_pkg(
        self,
        components: Sequence[Any],
        events_actions: Mapping[Any, Any] | None = None,
        multiprocessing: bool = False,
        activate_all_components_on_start: bool = True,
        components_to_activate_on_start: Sequence[Any] | None = None,
        depends_on: Mapping[str, Iterable[str]] | None = None,
        ros_log_level: str | None = None,
        rclpy_log_level: str | None = None,
        package_name: str | None = None,
        executable_entry_point: str | None = "executable",
    ) -> None:
        """Add components (live nodes or :class:`ComponentSpec`) and their events.

        Args:
            components: the components. In processes mode a live node is described,
                destroyed here and rebuilt in its own process.
            events_actions: ``{event: action or [actions]}`` for the Monitor.
            multiprocessing: one process per component (all packages must agree).
            activate_all_components_on_start: activate every component at start.
            components_to_activate_on_start: else, these (names or components; their
                ``depends_on`` are activated too); the others stay INACTIVE.
            depends_on: ``{component: [components that must be ACTIVE first]}``; merged
                with a ``depends_on`` attribute of the components, if they have one.
            ros_log_level: log level of this package's components (``debug|info|warn|
                error``; upstream's per-package level), set in their configs.
            rclpy_log_level: level of ROS's own loggers (rcl, rmw, rclpy) where this
                package's components run (``debug|info|warn|error|fatal``; see
                :mod:`sugarcoat.launch.log_levels`: per process in processes mode, one for
                the launcher's process in threads mode).
            package_name: upstream's ROS package of the component executable; accepted
                and not needed (a component process runs ``sugarcoat.launch.executable``).
            executable_entry_point: upstream's executable name in that package; likewise.
        """
        if self._backend is not None:
            raise LaunchError("add_pkg() after start()")
        if self._multiprocessing is not None and self._multiprocessing != multiprocessing:
            raise LaunchError(
                "all packages of a launcher run in one mode",
                expected="threads" if not self._multiprocessing else "processes",
                got="processes" if multiprocessing else "threads",
            )
        check_package_args(package_name, executable_entry_point)
        names = [_name_of(c) for c in components]
        if multiprocessing:  # refuse now what a component process could not run
            from sugarcoat.launch.fallback_description import describe_fallbacks
            from sugarcoat.launch.processor_description import describe_processors

            for comp, name in zip(components, names, strict=True):
                if not isinstance(comp, ComponentSpec):
                    describe_fallbacks(getattr(comp, "fallbacks", None), name)
                    describe_processors(comp, name)
        self._rclpy_levels.add(names, rclpy_log_level, bool(multiprocessing))
        if ros_log_level is not None:
            _set_log_level(components, ros_log_level)
        self._multiprocessing = bool(multiprocessing)
        self._components.extend(components)
        for comp, name in zip(components, names, strict=True):
            own = getattr(comp, "depends_on", None)
            if own and not callable(own):
                self._depends_on.setdefault(name, []).extend(own)
        for comp, deps in (depends_on or {}).items():
            self._depends_on.setdefault(comp, []).extend(deps)
        if activate_all_components_on_start:
            self._to_activate.extend(names)
        else:
            for c in components_to_activate_on_start or []:
                self._to_activate.append(c if isinstance(c, str) else _name_of(c))
        for event, actions in (events_actions or {}).items():
            self.on(event, actions)

    def on(self, event: Any, action: Any) -> None:
        """Run ``action`` (or a list of actions) when ``event`` fires."""
        acts = list(action) if isinstance(action, list | tuple) else [action]
        self._events_actions.setdefault(event, []).extend(acts)

    def on_giveup(self, hook: Callable[[str], Any]) -> None:
        """Call ``hook(component_name)`` when a component gives up (processes mode)."""
        self._giveup_hooks.append(hook)

    @property
    def mode(self) -> str:
        """``threads`` or ``processes``."""
        return "processes" if self._multiprocessing else "threads"

    @property
    def events_actions(self) -> dict[Any, list[Any]]:
        """The events and their actions, as given to the Monitor."""
        return self._events_actions
