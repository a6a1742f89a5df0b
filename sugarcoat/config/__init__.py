"""Typed component configuration: attrs classes structured through cattrs.

No rclpy at import. See :mod:`sugarcoat.config.base` for the classes,
:mod:`sugarcoat.config.validators` for field validators and
:mod:`sugarcoat.config.loader` for files.
"""

from __future__ import annotations

from . import base_validators, validators
from .base import BaseAttrs, BaseComponentConfig, FieldInfo, deep_merge
from .converter import converter, structure, type_repr, unstructure
from .loader import load_config_file, read_data_file

__all__ = [
    "BaseAttrs",
    "BaseComponentConfig",
    "FieldInfo",
    "base_validators",
    "converter",
    "deep_merge",
    "fields_info",
    "load_config_file",
    "read_data_file",
    "structure",
    "type_repr",
    "unstructure",
    "validators",
]


def fields_info(cls: type[BaseAttrs]) -> list[FieldInfo]:
    """The fields of a config class, for ``sugar components`` (see BaseAttrs.fields_info)."""
    return cls.fields_info()
