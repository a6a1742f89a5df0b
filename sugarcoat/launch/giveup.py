"""What the launcher does when a component gives up: its on_giveup fallback and hooks."""

from __future__ import annotations

import logging
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from sugarcoat.launch.backend import LauncherBackend
    from sugarcoat.launch.ordering import DependencyGraph

from sugarcoat.launch.declaration import _name_of
from sugarcoat.launch.description import ComponentSpec

__all__ = ["GiveupActions"]

_log = logging.getLogger("sugarcoat.launch")


class GiveupActions:
    """Runs the ``on_giveup`` system actions and hooks of a component that gave up."""

    # the Launcher's state this part uses
    _backend: LauncherBackend | None
    _components: list[Any]
    _context_for_actions: Any
    _giveup_hooks: list[Callable[[str], Any]]
    _graph: DependencyGraph | None
    _queue: Any

    def _giveup_fallback(self, name: str) -> Any:
        comp = next((c for c in self._components if _name_of(c) == name), None)
        fallbacks = getattr(comp, "fallbacks_obj", None) if isinstance(comp, ComponentSpec) \
            else getattr(comp, "fallbacks", None)
        return getattr(fallbacks, "on_giveup", None)

    def _prepare_giveup_actions(self) -> None:
        """Bind the on_giveup system actions to the launcher's node now (processes mode).

        Binding early lets e.g. ``publish_message`` create its publisher and be discovered
        long before a component gives up.
        """
        for name in self._graph.names if self._graph else []:
            fb = self._giveup_fallback(name)
            for action in fb.actions if fb is not None else []:
                if getattr(action, "is_system_action", False) and action.context is None:
                    try:
                        action.bind(self._action_context())
                    except Exception:
                        _log.exception("cannot prepare on_giveup action %r of %s", action, name)

    def _action_context(self) -> Any:
        if self._context_for_actions is None:
            from sugarcoat.core.action_context import ActionContext

            self._context_for_actions = ActionContext(self._backend.node, self._queue)
        return self._context_for_actions

    def _run_giveup(self, name: str) -> None:
        fb = self._giveup_fallback(name)
        if fb is not None:
            for action in fb.actions:
                self._run_system_action(name, action)
        for hook in self._giveup_hooks:
            try:
                hook(name)
            except Exception:
                _log.exception("giveup hook failed for %s", name)

    def _run_system_action(self, name: str, action: Any) -> None:
        """Run one on_giveup action in the launcher (system actions; plain callables)."""
        try:
            if getattr(action, "component", None) is not None or (
                hasattr(getattr(action, "__self__", None), "get_name")
            ):
                _log.info("on_giveup of %s: %r needs the component; skipped", name, action)
                return
            if getattr(action, "is_system_action", False) and action.context is None:
                action.bind(self._action_context())
            action()
        except Exception:
            _log.exception("on_giveup action of %s failed", name)
