"""The vocabularies every layer speaks, pure and at the bottom of the import order.

Nothing here imports rclpy or any other ``sugarcoat`` subpackage (``sugarcoat.errors``
and ``sugarcoat.limits`` excepted). Import from the submodules: each owns one vocabulary
(lifecycle states and transitions, health levels, internal event kinds, the action-spec
grammar, component addresses, field paths, component-type resolution).
"""

from __future__ import annotations

__all__: list[str] = []
