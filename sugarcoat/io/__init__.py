"""Typed topic communication: topics, QoS, the SupportedType registry, publishers, callbacks.

``Topic``, ``QoSConfig`` and the registry import without rclpy; ``Publisher`` and
``GenericCallback`` (and the other names below) are resolved lazily (PEP 562).
"""

from __future__ import annotations

import importlib
from typing import Any

from sugarcoat.io.qos import QoSConfig
from sugarcoat.io.supported_types import SupportedType, get_type, list_types, register_type
from sugarcoat.io.topic import Topic

_LAZY: dict[str, str] = {
    "Publisher": "sugarcoat.io.publisher",
    "GenericCallback": "sugarcoat.io.callbacks",
    "make_callback": "sugarcoat.io.callbacks",
    "FieldInfo": "sugarcoat.io.introspection",
    "field_type": "sugarcoat.io.introspection",
    "msg_class_from_name": "sugarcoat.io.introspection",
    "msg_from_dict": "sugarcoat.io.msg_dict",
    "msg_to_dict": "sugarcoat.io.msg_dict",
    "MessageConversionError": "sugarcoat.io.msg_dict",
    "unregister_type": "sugarcoat.io.supported_types",
}

__all__ = [
    "FieldInfo",
    "GenericCallback",
    "MessageConversionError",
    "Publisher",
    "QoSConfig",
    "SupportedType",
    "Topic",
    "field_type",
    "get_type",
    "list_types",
    "make_callback",
    "msg_class_from_name",
    "msg_from_dict",
    "msg_to_dict",
    "register_type",
    "unregister_type",
]


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'sugarcoat.io' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return __all__
