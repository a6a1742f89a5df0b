"""Message types, field paths and literals, checked offline (no rclpy).

Thin, cached helpers over :mod:`sugarcoat.io.supported_types`: resolving a type name to
its ROS name and message class, a field path to its :class:`FieldInfo`, and whether a
literal fits a field (an int literal is fine for a float field; a bool is never a number).
"""

from __future__ import annotations

import functools
import re
from collections.abc import Iterator, Mapping
from typing import Any

from sugarcoat.errors import ConditionError, SugarcoatError, TypeRegistryError

__all__ = [
    "LIVE_VALUE",
    "resolve_type",
    "field_info",
    "fits",
    "describe",
    "check_literal",
    "check_msg_fields",
    "live_refs",
]

LIVE_VALUE = re.compile(r"\$\{([^}]*)\}")
_ORDERING = ("<", "<=", ">", ">=")
PathT = tuple[str | int, ...]


@functools.cache
def resolve_type(name: str) -> tuple[str, type]:
    """``(ros_name, msg_class)`` of a type name (``Float32``, ``std_msgs/msg/Float32``).

    Raises:
        TypeRegistryError: unknown type, with a did-you-mean hint.
    """
    from sugarcoat.io.supported_types import get_type

    try:
        st = get_type(name)
        return st.ros_name(), st.get_ros_type()
    except TypeRegistryError:
        raise
    except SugarcoatError as exc:
        raise TypeRegistryError(exc.message, got=name, hint=exc.hint) from exc
    except Exception as exc:  # noqa: BLE001 - an odd name must never crash validation
        raise TypeRegistryError(f"unknown message type {name!r}", got=name,
                                hint=f"{type(exc).__name__}: {exc}") from exc


@functools.cache
def _field_info(msg_class: type, path: PathT) -> Any:
    from sugarcoat.io.supported_types import field_type

    return field_type(msg_class, path)


def field_info(msg_class: type, path: PathT) -> Any:
    """The FieldInfo of ``path`` in ``msg_class`` (cached).

    Raises:
        ConditionError: unknown field, bad index...
    """
    try:
        return _field_info(msg_class, tuple(path))
    except ConditionError:
        raise
    except Exception as exc:  # noqa: BLE001
        raise ConditionError(f"bad field path: {exc}") from exc


def describe(value: Any) -> str:
    """``a string 'x'``, ``an integer 3``... for messages."""
    if isinstance(value, bool):
        return f"a boolean {str(value).lower()}"
    if isinstance(value, int):
        return f"an integer {value}"
    if isinstance(value, float):
        return f"a number {value}"
    if isinstance(value, str):
        return f"a string {value!r}"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, Mapping):
        return "a map"
    return f"{type(value).__name__}"


def fits(kind: str, value: Any) -> bool:
    """Whether a literal fits a scalar field kind."""
    if kind == "float":
        return isinstance(value, (int, float)) and not isinstance(value, bool)
    if kind in ("int", "bytes"):
        return isinstance(value, int) and not isinstance(value, bool)
    if kind == "str":
        return isinstance(value, str)
    if kind == "bool":
        return isinstance(value, bool)
    return False


def check_literal(info: Any, op: str, value: Any, field_text: str) -> str | None:
    """Why ``field OP value`` is ill-typed, or ``None`` when it fits.

    Args:
        info: the field's FieldInfo.
        op: a comparison or set operator.
        value: the literal.
        field_text: the field as written, for the message.
    """
    kind = info.kind
    if kind == "msg":
        return (f"'{field_text}' is a message ({info.ros_type}), not a value: test one of "
                f"its fields")
    if kind == "sequence":
        elem = info.element
        if op in ("contains", "not contains"):
            if elem is not None and elem.kind != "msg" and not fits(elem.kind, value):
                return (f"'{field_text}' holds {elem.ros_type} values; "
                        f"{describe(value)} does not fit")
            return None
        if op in ("contains_any", "contains_all"):
            bad = [v for v in value if elem is not None and not fits(elem.kind, v)]
            if bad:
                return f"'{field_text}' holds {elem.ros_type} values; {describe(bad[0])} " \
                       f"does not fit"
            return None
        if op in ("==", "!=") and isinstance(value, list):
            bad = [v for v in value if elem is not None and not fits(elem.kind, v)]
            return None if not bad else (f"'{field_text}' holds {elem.ros_type} values; "
                                         f"{describe(bad[0])} does not fit")
        return (f"'{field_text}' is a sequence ({info.ros_type}); '{op}' needs a single "
                f"value (index it, e.g. {field_text}[0])")
    if op in ("contains", "not contains", "contains_any", "contains_all"):
        if kind == "str" and op in ("contains", "not contains") and isinstance(value, str):
            return None
        if kind == "str" and isinstance(value, list) and all(isinstance(v, str) for v in value):
            return None
        return f"'{op}' needs a sequence or string field; '{field_text}' is {info.ros_type}"
    values = value if op in ("in", "not in") else [value]
    if op in _ORDERING and kind == "bool":
        return f"'{field_text}' is a boolean; '{op}' does not apply"
    for v in values:
        if not fits(kind, v):
            return f"'{field_text}' is {info.ros_type}; {describe(v)} does not fit"
    return None


def check_msg_fields(msg_class: type, data: Any, path: PathT = ()
                     ) -> Iterator[tuple[PathT, str, str | None]]:
    """Problems of a message given as a map of fields: ``(sub_path, message, hint)``.

    Strings of the form ``${topic.field}`` (live values) are not checked here.
    """
    if not isinstance(data, Mapping):
        return
    from difflib import get_close_matches

    fields = list(getattr(msg_class, "get_fields_and_field_types", dict)())
    for key, value in data.items():
        sub = path + (key,)
        try:
            info = field_info(msg_class, sub)
        except ConditionError:
            close = get_close_matches(str(key), fields, n=1)
            hint = f"did you mean '{close[0]}'?" if close else (
                f"fields of {msg_class.__name__}: {', '.join(fields) or '(none)'}")
            yield sub, f"{msg_class.__name__} has no field '{key}'", hint
            continue
        if isinstance(value, str) and LIVE_VALUE.fullmatch(value):
            continue
        if info.kind == "msg":
            if isinstance(value, Mapping):
                yield from check_msg_fields(msg_class, value, sub)
            else:
                yield sub, f"'{key}' is a message ({info.ros_type}); give it as a map", None
        elif info.kind == "sequence":
            if not isinstance(value, list):
                yield sub, f"'{key}' is a sequence ({info.ros_type}); give a list", None
            elif info.element is not None and info.element.kind not in ("msg", "sequence"):
                for i, v in enumerate(value):
                    if not fits(info.element.kind, v) and not (
                            isinstance(v, str) and LIVE_VALUE.fullmatch(v)):
                        yield sub + (i,), f"'{key}' holds {info.element.ros_type}; " \
                                          f"{describe(v)} does not fit", None
        elif not fits(info.kind, value):
            yield sub, f"'{key}' is {info.ros_type}; {describe(value)} does not fit", None


def live_refs(value: Any, path: PathT = ()) -> Iterator[tuple[PathT, str]]:
    """Every ``${...}`` reference inside an action's parameters: ``(path, inner text)``."""
    if isinstance(value, str):
        for m in LIVE_VALUE.finditer(value):
            yield path, m.group(1)
    elif isinstance(value, Mapping):
        for k, v in value.items():
            yield from live_refs(v, path + (k,))
    elif isinstance(value, list):
        for i, v in enumerate(value):
            yield from live_refs(v, path + (i,))
