"""Bringing systems up: the Launcher, its modes, ordering, supervision and restarts.

Names are resolved lazily (PEP 562): ``import sugarcoat.launch`` does not import rclpy;
``sugarcoat.launch.ordering``, ``policy``, ``description`` and ``results`` never do.
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS: dict[str, str] = {
    "Launcher": "sugarcoat.launch.launcher",
    "LaunchResult": "sugarcoat.launch.results",
    "ComponentInfo": "sugarcoat.launch.results",
    "RestartPolicy": "sugarcoat.launch.policy",
    "ComponentSpec": "sugarcoat.launch.description",
    "DependencyGraph": "sugarcoat.launch.ordering",
    "InternalEvent": "sugarcoat.launch.internal_events",
    "InternalEventQueue": "sugarcoat.launch.internal_events",
    "OnInternalEvent": "sugarcoat.launch.internal_events",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'sugarcoat.launch' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return __all__
