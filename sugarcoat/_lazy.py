"""Lazy package exports (PEP 562), shared by the packages that must import without rclpy."""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from typing import Any

__all__ = ["lazy_exports"]


def lazy_exports(
    package: str, exports: Mapping[str, str], namespace: dict[str, Any]
) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """Module ``__getattr__`` and ``__dir__`` resolving ``exports`` (name → module) on use.

    Args:
        package: the package's name, for the AttributeError message.
        exports: exported name → the module that defines it.
        namespace: the package's ``globals()``: a resolved name is cached there.

    Example:
        >>> __getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, globals())  # doctest: +SKIP
    """
    names = sorted(exports)

    def __getattr__(name: str) -> Any:
        module = exports.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(module), name)
        namespace[name] = value
        return value

    def __dir__() -> list[str]:
        return names

    return __getattr__, __dir__
