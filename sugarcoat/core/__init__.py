"""The runtime core: components, status, fallbacks, conditions, events, actions, Monitor.

Names are resolved lazily (PEP 562) so that ``sugarcoat.core.condition`` and the other
pure modules can be imported without importing rclpy.
"""

from __future__ import annotations

from sugarcoat._lazy import lazy_exports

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


__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, globals())
