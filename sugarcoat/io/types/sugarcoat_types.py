"""Sugarcoat's own interface types (sugarcoat_interfaces)."""

from __future__ import annotations

from typing import Any

import numpy as np
from sugarcoat_interfaces import msg as sc

from sugarcoat.io.msg_dict import MessageConversionError, msg_to_dict
from sugarcoat.io.supported_types import SupportedType, register_type

__all__ = ["ComponentStatus"]


@register_type
class ComponentStatus(SupportedType):
    """sugarcoat_interfaces/ComponentStatus ⇄ dict of its fields.

    ``convert`` also takes a status level (int 0..4) or an object with ``to_msg()``
    (the core ``Status``).
    """

    _ros_type = sc.ComponentStatus
    _python_form = 'dict of its fields'

    @classmethod
    def _convert(cls, output: Any, **_: Any) -> Any:
        to_msg = getattr(output, "to_msg", None)
        if callable(to_msg):
            msg = to_msg()
            if not isinstance(msg, sc.ComponentStatus):
                raise MessageConversionError("to_msg() did not return a ComponentStatus",
                                             got=msg)
            return msg
        if isinstance(output, (int, np.integer)) and not isinstance(output, bool):
            if not 0 <= int(output) <= sc.ComponentStatus.GENERAL_FAILURE:
                raise MessageConversionError("status level out of range", expected="0..4",
                                             got=output)
            return sc.ComponentStatus(status=int(output))
        return super()._convert(output)

    @classmethod
    def decode(cls, msg: Any, **_: Any) -> dict[str, Any]:
        return msg_to_dict(msg)
