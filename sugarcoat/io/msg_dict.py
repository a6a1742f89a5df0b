"""Strict, typed conversion between ROS messages and plain dicts (no rclpy).

``msg_from_dict`` builds a message from a (nested) dict of its fields, checking every
value against the field's ROS type itself: the generated classes of ROS Jazzy do not
check assignments unless ``ROS_PYTHON_CHECK_FIELDS`` is set, so a wrong value would only
fail later, inside serialisation, with no field name. ``msg_to_dict`` is its inverse and
returns JSON-friendly data (dicts, lists, ``bool``, ``int``, ``float``, ``str``).
"""

from __future__ import annotations

import array
import difflib
import math
from collections.abc import Mapping
from typing import Any

import numpy as np
from rosidl_parser import definition as rdef

from sugarcoat.errors import TopicError
from sugarcoat.io.introspection import (
    FLOAT_TYPES,
    INT_RANGES,
    INT_TYPES,
    format_path,
    is_msg_class,
    ros_name_of,
    slot_class,
    slots_of,
)

__all__ = ["FLOAT32_MAX", "MessageConversionError", "msg_from_dict", "msg_to_dict"]

#: the bound rosidl's generated setters assert for float32 fields (with
#: ROS_PYTHON_CHECK_FIELDS=1): a hair under ``np.finfo(np.float32).max``, which they refuse
FLOAT32_MAX = 3.402823466e38

_NP_DTYPES: dict[str, type] = {
    "int8": np.int8,
    "int16": np.int16,
    "int32": np.int32,
    "int64": np.int64,
    "uint8": np.uint8,
    "char": np.uint8,
    "uint16": np.uint16,
    "uint32": np.uint32,
    "uint64": np.uint64,
    "short": np.int16,
    "unsigned short": np.uint16,
    "long": np.int32,
    "unsigned long": np.uint32,
    "long long": np.int64,
    "unsigned long long": np.uint64,
    "float": np.float32,
    "double": np.float64,
    "long double": np.longdouble,
}


class MessageConversionError(TopicError):
    """Python data could not be turned into (or read from) a ROS message."""


def _fail(message: str, path: tuple[str | int, ...], **kw: Any) -> MessageConversionError:
    return MessageConversionError(message, path=format_path(path) or None, **kw)


# ---------------------------------------------------------------------------------------
# dict -> message
# ---------------------------------------------------------------------------------------


def msg_from_dict(msg_class: type, data: Mapping[str, Any] | Any, *, path: str = "") -> Any:
    """Build a ``msg_class`` instance from a (nested) dict of its fields.

    Nested messages are given as dicts (or ready instances); sequences as lists, tuples
    or numpy arrays; ``uint8[]``/``octet[]`` also as ``bytes``. Fields left out keep their
    defaults. A ready ``msg_class`` instance is returned as is.

    Args:
        msg_class: the generated ROS message class.
        data: the field values.
        path: a prefix for error paths (e.g. ``events.alarm.do[0].msg``).

    Returns:
        The message.

    Raises:
        MessageConversionError: an unknown field (named, with the valid ones listed), a
            value of the wrong type, out of range, too long, or of the wrong length.
    """
    if not is_msg_class(msg_class):
        raise MessageConversionError(
            "msg_from_dict needs a ROS message class", expected="message class", got=msg_class
        )
    root: tuple[str | int, ...] = (path,) if path else ()
    return _build(msg_class, data, root)


def _build(msg_class: type, data: Any, path: tuple[str | int, ...]) -> Any:
    if isinstance(data, msg_class):
        return data
    if not isinstance(data, Mapping):
        raise _fail(
            f"expected a dict of {ros_name_of(msg_class)} fields",
            path,
            expected="dict",
            got=data,
        )
    slots = slots_of(msg_class)
    msg = msg_class()
    for key, value in data.items():
        if key not in slots:
            close = difflib.get_close_matches(str(key), list(slots), n=1)
            hint = f"did you mean {close[0]!r}? " if close else ""
            raise _fail(
                f"unknown field {key!r} for {ros_name_of(msg_class)}",
                path + (str(key),),
                expected=f"one of {', '.join(slots)}",
                got=key,
                hint=f"{hint}valid fields: {', '.join(slots)}",
            )
        setattr(msg, key, _value(slots[key], value, path + (key,)))
    return msg


def _value(slot: Any, value: Any, path: tuple[str | int, ...]) -> Any:
    if isinstance(slot, rdef.AbstractNestedType):
        return _sequence(slot, value, path)
    if isinstance(slot, rdef.NamespacedType):
        return _build(slot_class(slot), value, path)
    if isinstance(slot, rdef.AbstractGenericString):
        if not isinstance(value, str):
            raise _fail("expected a string", path, expected="str", got=value)
        if "\x00" in value:
            raise _fail("a ROS string cannot contain NUL characters (it would be cut there)",
                        path, got=value)
        try:
            value.encode("utf-8")
        except UnicodeEncodeError as err:  # a lone surrogate: not serialisable
            raise _fail(f"not encodable as UTF-8 ({err.reason} at {err.start})", path,
                        got=value) from None
        limit = getattr(slot, "maximum_size", None)
        if limit is not None and len(value) > limit:
            raise _fail(f"string longer than {limit}", path, expected=f"<= {limit} chars",
                        got=len(value))
        return value
    return _scalar(slot.typename, value, path)


def _scalar(typename: str, value: Any, path: tuple[str | int, ...]) -> Any:
    if typename == rdef.BOOLEAN_TYPE:
        if isinstance(value, (bool, np.bool_)):
            return bool(value)
        raise _fail("expected a boolean", path, expected="bool", got=value)
    if typename == rdef.OCTET_TYPE:
        if isinstance(value, (bytes, bytearray)) and len(value) == 1:
            return bytes(value)
        if isinstance(value, (int, np.integer)) and not isinstance(value, bool):
            if 0 <= int(value) <= 255:
                return bytes([int(value)])
        raise _fail("expected one byte", path, expected="bytes of length 1 or int 0..255",
                    got=value)
    if typename in INT_TYPES:
        if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
            raise _fail(f"expected an integer ({typename})", path, expected="int", got=value)
        lo, hi = INT_RANGES[typename]
        if not lo <= int(value) <= hi:
            raise _fail(f"integer out of range for {typename}", path,
                        expected=f"{lo}..{hi}", got=value)
        return int(value)
    if typename in FLOAT_TYPES:
        if isinstance(value, (bool, np.bool_)) or not isinstance(
            value, (int, float, np.integer, np.floating)
        ):
            raise _fail(f"expected a number ({typename})", path, expected="float", got=value)
        try:
            out = float(value)
        except OverflowError as exc:
            raise _fail(f"number out of range for {typename}", path, got=value) from exc
        if typename == "float" and math.isfinite(out) and abs(out) > FLOAT32_MAX:
            raise _fail("number out of range for float32", path,
                        expected=f"|x| <= {FLOAT32_MAX:.4g}", got=value)
        return out
    if typename == "wchar":
        if isinstance(value, str) and len(value) == 1:
            return value
        raise _fail("expected one character", path, expected="str of length 1", got=value)
    raise _fail(f"unsupported field type {typename!r}", path)  # pragma: no cover


def _sequence(slot: Any, value: Any, path: tuple[str | int, ...]) -> Any:
    elem = slot.value_type
    typename = elem.typename if isinstance(elem, rdef.BasicType) else None
    is_bytes_like = isinstance(value, (bytes, bytearray, memoryview))
    if is_bytes_like and typename not in ("uint8", "char", rdef.OCTET_TYPE):
        raise _fail("bytes are only accepted for uint8[]/octet[] fields", path,
                    expected="list", got=type(value).__name__)
    if isinstance(value, (str, Mapping)) or not (
        is_bytes_like or isinstance(value, (list, tuple, np.ndarray, array.array))
    ):
        raise _fail("expected a sequence", path, expected="list, tuple or numpy array",
                    got=value)
    n = len(value) if not isinstance(value, np.ndarray) else value.size
    if isinstance(slot, rdef.Array) and n != slot.size:
        raise _fail(f"expected exactly {slot.size} elements", path, expected=slot.size, got=n)
    if isinstance(slot, rdef.BoundedSequence) and n > slot.maximum_size:
        raise _fail(f"at most {slot.maximum_size} elements allowed", path,
                    expected=f"<= {slot.maximum_size}", got=n)
    fixed = isinstance(slot, rdef.Array)
    if typename == rdef.OCTET_TYPE:
        if is_bytes_like:
            items = [bytes([b]) for b in bytes(value)]
        else:
            items = [_scalar(typename, v, path + (i,)) for i, v in enumerate(_iter(value))]
        return items
    if typename is not None and typename in _NP_DTYPES:
        if is_bytes_like:
            raw = np.frombuffer(bytes(value), dtype=np.uint8)
            return raw.copy() if fixed else bytes(value)
        return _numeric(typename, value, path, fixed)
    return [_value(elem, v, path + (i,)) for i, v in enumerate(_iter(value))]


def _iter(value: Any) -> Any:
    return value.ravel().tolist() if isinstance(value, np.ndarray) else value


def _numeric(typename: str, value: Any, path: tuple[str | int, ...], fixed: bool) -> Any:
    dtype = np.dtype(_NP_DTYPES[typename])
    try:
        arr = np.asarray(value)
    except ValueError as exc:
        raise _fail("expected a flat sequence of numbers", path, got=value) from exc
    if arr.ndim > 1 and not isinstance(value, np.ndarray):
        raise _fail("expected a flat list of numbers (a numpy array of any shape is "
                    "flattened)", path, got=value)
    is_int_target = typename in INT_TYPES
    ok_kinds = "iu" if is_int_target else "iuf"
    if arr.size and arr.dtype.kind not in ok_kinds:
        # Element-wise for a precise error (names the first bad index).
        items = [_scalar(typename, v, path + (i,))
                 for i, v in enumerate(_iter(np.asarray(value, dtype=object)))]
        arr = np.array(items, dtype=dtype)
    arr = arr.ravel()
    if arr.size and is_int_target:
        lo, hi = INT_RANGES[typename]
        bad = np.nonzero((arr < lo) | (arr > hi))[0]
        if bad.size:
            i = int(bad[0])
            raise _fail(f"integer out of range for {typename}", path + (i,),
                        expected=f"{lo}..{hi}", got=arr[i].item())
    if arr.size and typename == "float":
        finite = np.isfinite(arr)
        bad = np.nonzero(finite & (np.abs(np.where(finite, arr, 0)) > FLOAT32_MAX))[0]
        if bad.size:
            i = int(bad[0])
            raise _fail("number out of range for float32", path + (i,), got=arr[i].item())
    out = arr.astype(dtype, copy=False)
    if typename in ("uint8", "char") and not fixed:
        return out.tobytes()
    if fixed:
        return out
    code = _TYPECODES.get(dtype.name)
    if code is None or array.array(code).itemsize != dtype.itemsize:
        return out.tolist()
    return array.array(code, out.tobytes())


# The array.array type codes rosidl uses for each element type (it checks them when
# ROS_PYTHON_CHECK_FIELDS is set).
_TYPECODES = {
    "int8": "b", "int16": "h", "int32": "i", "int64": "q",
    "uint8": "B", "uint16": "H", "uint32": "I", "uint64": "Q",
    "float32": "f", "float64": "d",
}


# ---------------------------------------------------------------------------------------
# message -> dict
# ---------------------------------------------------------------------------------------


def msg_to_dict(msg: Any) -> dict[str, Any]:
    """A message as a JSON-friendly nested dict; ``msg_from_dict`` reverses it.

    Nested messages become dicts, sequences lists, octets ints.

    Raises:
        MessageConversionError: ``msg`` is not a ROS message instance.
    """
    if not is_msg_class(type(msg)):
        raise MessageConversionError("msg_to_dict needs a ROS message", got=msg)
    return {name: _plain(slot, getattr(msg, name)) for name, slot in slots_of(type(msg)).items()}


def _plain(slot: Any, value: Any) -> Any:
    if isinstance(slot, rdef.AbstractNestedType):
        elem = slot.value_type
        if isinstance(value, (np.ndarray, array.array)):
            return value.tolist()
        if isinstance(value, (bytes, bytearray)):
            return list(value)
        return [_plain(elem, v) for v in value]
    if isinstance(slot, rdef.NamespacedType):
        return msg_to_dict(value)
    if isinstance(value, (bytes, bytearray)):
        return value[0] if len(value) == 1 else list(value)
    if isinstance(value, np.generic):
        return value.item()
    return value
