"""The runtime core: components, status, fallbacks, conditions, events, actions, Monitor.

Names are resolved lazily (PEP 562) so that ``sugarcoat.core.condition`` and the other
pure modules can be imported without importing rclpy.
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS: dict[str, str] = {
    "BaseComponent": "sugarcoat.core.component",
    "ComponentRunType": "sugarcoat.core.run_types",
    "Status": "sugarcoat.core.status",
    "Fallback": "sugarcoat.core.fallbacks",
    "ComponentFallbacks": "sugarcoat.core.fallbacks",
    "Condition": "sugarcoat.core.condition",
    "ConditionLogicOp": "sugarcoat.core.condition",
    "Event": "sugarcoat.core.event",
    "EventBlackboardEntry": "sugarcoat.core.blackboard",
    "Action": "sugarcoat.core.action",
    "Monitor": "sugarcoat.core.monitor",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'sugarcoat.core' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return __all__
