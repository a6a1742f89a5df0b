"""Upstream's import path of the component decorators (``from sugarcoat.utils import ...``).

They live in :mod:`sugarcoat.core.decorators`; this module only re-exports them.
"""

from __future__ import annotations

from sugarcoat.core.decorators import (
    ACTION_ATTR,
    ActionSpec,
    component_action,
    component_fallback,
    get_action_spec,
)

__all__ = ["ACTION_ATTR", "ActionSpec", "component_action", "component_fallback",
           "get_action_spec"]
