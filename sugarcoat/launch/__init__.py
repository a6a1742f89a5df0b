"""Bringing systems up: the Launcher, its modes, ordering, supervision and restarts.

Names are resolved lazily (PEP 562): ``import sugarcoat.launch`` does not import rclpy;
``sugarcoat.launch.ordering``, ``policy``, ``description`` and ``results`` never do.
"""

from __future__ import annotations

from sugarcoat._lazy import lazy_exports

_EXPORTS: dict[str, str] = {
    "Launcher": "sugarcoat.launch.launcher",
    "LaunchResult": "sugarcoat.launch.results",
    "ComponentInfo": "sugarcoat.launch.results",
    "RestartPolicy": "sugarcoat.launch.policy",
    "ComponentSpec": "sugarcoat.launch.description",
    "DependencyGraph": "sugarcoat.launch.ordering",
    "InternalEvent": "sugarcoat.protocol.events",
    "InternalEventQueue": "sugarcoat.protocol.events",
    "OnInternalEvent": "sugarcoat.protocol.events",
}

__all__ = sorted(_EXPORTS)


__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, globals())
