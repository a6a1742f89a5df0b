"""std_msgs types: scalars, multi-arrays and Audio (ByteMultiArray)."""

from __future__ import annotations

import base64
import binascii
from typing import Any

import numpy as np
from std_msgs import msg as std

from sugarcoat.io.introspection import INT_RANGES
from sugarcoat.io.msg_dict import FLOAT32_MAX, MessageConversionError
from sugarcoat.io.supported_types import SupportedType, register_type
from sugarcoat.io.types._util import as_array

__all__ = [
    "Audio",
    "Bool",
    "Float32",
    "Float32MultiArray",
    "Float64",
    "Float64MultiArray",
    "Int32",
    "Int64",
    "String",
]


@register_type
class String(SupportedType):
    """std_msgs/String ⇄ ``str``."""

    _ros_type = std.String
    _python_form = 'str'

    @classmethod
    def _convert(cls, output: Any, **_: Any) -> Any:
        if not isinstance(output, str):
            raise MessageConversionError("String needs a str", expected="str", got=output)
        if "\x00" in output:
            raise MessageConversionError("a ROS string cannot contain NUL characters (it "
                                         "would be cut there)", got=output)
        return std.String(data=output)

    @classmethod
    def decode(cls, msg: Any, **_: Any) -> str:
        return msg.data


@register_type
class Bool(SupportedType):
    """std_msgs/Bool ⇄ ``bool``."""

    _ros_type = std.Bool
    _python_form = 'bool'

    @classmethod
    def _convert(cls, output: Any, **_: Any) -> Any:
        if not isinstance(output, (bool, np.bool_)):
            raise MessageConversionError("Bool needs a bool", expected="bool", got=output)
        return std.Bool(data=bool(output))

    @classmethod
    def decode(cls, msg: Any, **_: Any) -> bool:
        return bool(msg.data)


class _IntType(SupportedType):
    _rosidl_int = "int32"

    @classmethod
    def _convert(cls, output: Any, **_: Any) -> Any:
        if isinstance(output, (bool, np.bool_)) or not isinstance(output, (int, np.integer)):
            raise MessageConversionError(f"{cls.__name__} needs an int", expected="int",
                                         got=output)
        lo, hi = INT_RANGES[cls._rosidl_int]
        if not lo <= int(output) <= hi:
            raise MessageConversionError(f"{cls.__name__} out of range",
                                         expected=f"{lo}..{hi}", got=output)
        return cls.get_ros_type()(data=int(output))

    @classmethod
    def decode(cls, msg: Any, **_: Any) -> int:
        return int(msg.data)


@register_type
class Int32(_IntType):
    """std_msgs/Int32 ⇄ ``int``."""

    _ros_type = std.Int32
    _python_form = 'int'
    _rosidl_int = "int32"


@register_type
class Int64(_IntType):
    """std_msgs/Int64 ⇄ ``int``."""

    _ros_type = std.Int64
    _python_form = 'int'
    _rosidl_int = "int64"


class _FloatType(SupportedType):
    _max = float("inf")

    @classmethod
    def _convert(cls, output: Any, **_: Any) -> Any:
        if isinstance(output, (bool, np.bool_)) or not isinstance(
            output, (int, float, np.integer, np.floating)
        ):
            raise MessageConversionError(f"{cls.__name__} needs a number", expected="float",
                                         got=output)
        value = float(output)
        if np.isfinite(value) and abs(value) > cls._max:
            raise MessageConversionError(f"{cls.__name__} out of range",
                                         expected=f"|x| <= {cls._max:.4g}", got=output)
        return cls.get_ros_type()(data=value)

    @classmethod
    def decode(cls, msg: Any, **_: Any) -> float:
        return float(msg.data)


@register_type
class Float32(_FloatType):
    """std_msgs/Float32 ⇄ ``float``."""

    _ros_type = std.Float32
    _python_form = 'float'
    _max = FLOAT32_MAX


@register_type
class Float64(_FloatType):
    """std_msgs/Float64 ⇄ ``float``."""

    _ros_type = std.Float64
    _python_form = 'float'


class _MultiArrayType(SupportedType):
    _dtype: type = np.float64

    @classmethod
    def _convert(cls, output: Any, **_: Any) -> Any:
        try:
            arr = np.asarray(output)
        except ValueError as exc:
            raise MessageConversionError(f"{cls.__name__} needs an array", got=output) from exc
        if arr.dtype.kind not in "iuf" and arr.size:
            raise MessageConversionError(f"{cls.__name__} needs numbers",
                                         expected="numeric array", got=output)
        arr = np.ascontiguousarray(arr, dtype=cls._dtype)
        msg = cls.get_ros_type()()
        stride = int(arr.size)
        for i, size in enumerate(arr.shape):
            msg.layout.dim.append(std.MultiArrayDimension(label=f"dim{i}", size=int(size),
                                                          stride=stride))
            stride = stride // size if size else 0
        msg.data = as_array(arr, cls._dtype)
        return msg

    @classmethod
    def decode(cls, msg: Any, **_: Any) -> np.ndarray:
        """The data as an ndarray shaped by the layout (1-D without dimensions)."""
        data = np.asarray(msg.data, dtype=cls._dtype)
        shape = [int(d.size) for d in msg.layout.dim]
        offset = int(msg.layout.data_offset)
        if not shape:
            return data[offset:].copy()
        count = int(np.prod(shape))
        if data.size - offset < count:
            raise MessageConversionError(
                f"{cls.__name__} data has {data.size - offset} values, its layout needs "
                f"{count}", expected=count, got=data.size - offset,
            )
        return data[offset:offset + count].reshape(shape).copy()


@register_type
class Float32MultiArray(_MultiArrayType):
    """std_msgs/Float32MultiArray ⇄ float32 ndarray (any shape, kept in the layout)."""

    _ros_type = std.Float32MultiArray
    _python_form = 'float32 ndarray (any shape)'
    _dtype = np.float32


@register_type
class Float64MultiArray(_MultiArrayType):
    """std_msgs/Float64MultiArray ⇄ float64 ndarray (any shape, kept in the layout)."""

    _ros_type = std.Float64MultiArray
    _python_form = 'float64 ndarray (any shape)'
    _dtype = np.float64


@register_type
class Audio(SupportedType):
    """Raw audio in std_msgs/ByteMultiArray ⇄ ``bytes``.

    ``convert`` accepts ``bytes``/``bytearray``, a numpy array (its raw buffer, e.g.
    int16 PCM samples) or a base64 ``str``; ``decode`` returns ``bytes``.
    """

    _ros_type = std.ByteMultiArray
    _python_form = 'bytes (in: bytes, ndarray or base64 str)'

    @classmethod
    def _convert(cls, output: Any, **_: Any) -> Any:
        if isinstance(output, str):
            try:
                raw = base64.b64decode(output, validate=True)
            except (binascii.Error, ValueError) as exc:
                raise MessageConversionError("Audio str must be base64", expected="base64",
                                             got=output[:40]) from exc
        elif isinstance(output, (bytes, bytearray, memoryview)):
            raw = bytes(output)
        elif isinstance(output, np.ndarray):
            raw = np.ascontiguousarray(output).tobytes()
        else:
            raise MessageConversionError("Audio needs bytes, a numpy array or base64 str",
                                         expected="bytes", got=output)
        msg = std.ByteMultiArray()
        msg.data = [raw[i:i + 1] for i in range(len(raw))]  # octet[]: a list of 1-byte bytes
        return msg

    @classmethod
    def decode(cls, msg: Any, **_: Any) -> bytes:
        data = msg.data
        if isinstance(data, (bytes, bytearray)):
            return bytes(data)
        return b"".join(data)
