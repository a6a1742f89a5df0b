"""ROS message introspection without rclpy: class lookup by name and field-path typing.

Everything here works on the generated Python message classes alone
(``get_fields_and_field_types()`` and ``SLOT_TYPES``), so the offline validator and the
condition layer can use it without starting ROS.
"""

from __future__ import annotations

import difflib
import importlib
import importlib.util
import os
import re
import sys
from typing import Any

import attrs
from rosidl_parser import definition as rdef

from sugarcoat.errors import ConditionError, TypeRegistryError
from sugarcoat.protocol.field_path import format_path, parse_path

__all__ = [
    "FieldInfo",
    "field_type",
    "format_path",
    "is_msg_class",
    "msg_class_from_name",
    "parse_path",
    "ros_name_of",
    "slot_class",
    "slots_of",
]

_IDENT = r"[A-Za-z][A-Za-z0-9_]*"
_NAME_RE = re.compile(
    rf"^(?P<pkg>{_IDENT})(?:[/.](?P<kind>msg|srv|action))?[/.](?P<name>{_IDENT})$"
)

INT_TYPES = frozenset(rdef.INTEGER_TYPES) | {"char"}
FLOAT_TYPES = frozenset(rdef.FLOATING_POINT_TYPES)

#: Inclusive integer ranges of the ROS integer types (``char`` is a uint8 in ROS 2).
INT_RANGES: dict[str, tuple[int, int]] = {
    "int8": (-(2**7), 2**7 - 1),
    "int16": (-(2**15), 2**15 - 1),
    "int32": (-(2**31), 2**31 - 1),
    "int64": (-(2**63), 2**63 - 1),
    "uint8": (0, 2**8 - 1),
    "char": (0, 2**8 - 1),
    "uint16": (0, 2**16 - 1),
    "uint32": (0, 2**32 - 1),
    "uint64": (0, 2**64 - 1),
    "short": (-(2**15), 2**15 - 1),
    "unsigned short": (0, 2**16 - 1),
    "long": (-(2**31), 2**31 - 1),
    "unsigned long": (0, 2**32 - 1),
    "long long": (-(2**63), 2**63 - 1),
    "unsigned long long": (0, 2**64 - 1),
}


def is_msg_class(obj: Any) -> bool:
    """Whether ``obj`` is a generated ROS message class (not an instance)."""
    return (
        isinstance(obj, type)
        and hasattr(obj, "get_fields_and_field_types")
        and hasattr(obj, "SLOT_TYPES")
    )


def ros_name_of(msg_class: type) -> str:
    """The full ROS name of a message class, e.g. ``std_msgs/msg/Float32``."""
    parts = msg_class.__module__.split(".")
    kind = parts[1] if len(parts) > 1 and parts[1] in ("msg", "srv", "action") else "msg"
    return f"{parts[0]}/{kind}/{msg_class.__name__}"


def msg_class_from_name(ros_name: str) -> type:
    """Import a ROS interface class from its name.

    Accepts ``pkg/msg/Name``, ``pkg/Name`` and ``pkg.msg.Name`` (also ``srv`` and
    ``action`` kinds, e.g. ``std_srvs/srv/Trigger``).

    Args:
        ros_name: the interface name.

    Returns:
        The generated Python class.

    Raises:
        TypeRegistryError: malformed name, package not installed or no such interface.
    """
    if not isinstance(ros_name, str):
        raise TypeRegistryError(
            "a ROS interface name must be a string",
            expected="'pkg/msg/Name'",
            got=ros_name,
        )
    match = _NAME_RE.match(ros_name.strip())
    if match is None:
        raise TypeRegistryError(
            f"malformed ROS interface name {ros_name!r}",
            expected="'pkg/msg/Name', 'pkg/Name' or 'pkg.msg.Name'",
            got=ros_name,
            hint="e.g. 'std_msgs/msg/Float32'",
        )
    pkg, kind, name = match["pkg"], match["kind"] or "msg", match["name"]
    module_name = f"{pkg}.{kind}"
    if not _is_interface_package(pkg, kind):
        raise TypeRegistryError(
            f"ROS interface package {pkg!r} is not installed (no module {module_name!r})",
            got=ros_name,
            hint=f"install it, e.g. `pip install ros-jazzy-{pkg.replace('_', '-')}`",
        )
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:
        raise TypeRegistryError(
            f"cannot import {module_name!r}: {exc}", got=ros_name,
        ) from exc
    cls = getattr(module, name, None)
    if not isinstance(cls, type):
        candidates = [n for n in dir(module) if n[:1].isupper() and not n.startswith("Metaclass")]
        close = difflib.get_close_matches(name, candidates, n=3)
        hint = f"did you mean {', '.join(f'{pkg}/{kind}/{c}' for c in close)}?" if close else (
            f"{module_name} defines: {', '.join(sorted(candidates)[:20])}"
        )
        raise TypeRegistryError(
            f"no interface {name!r} in {module_name}", got=ros_name, hint=hint
        )
    return cls


def _is_interface_package(pkg: str, kind: str) -> bool:
    """Whether ``pkg`` is an installed package with a ``kind`` (msg/srv/action) subpackage,
    found without importing anything (so a name from a file never runs a random module)."""
    if pkg in sys.modules:
        locations = getattr(sys.modules[pkg], "__path__", None)
    else:
        try:
            spec = importlib.util.find_spec(pkg)
        except (ImportError, ValueError):
            return False
        locations = spec.submodule_search_locations if spec is not None else None
    if not locations:
        return False
    return any(os.path.isfile(os.path.join(loc, kind, "__init__.py")) for loc in locations)


# ---------------------------------------------------------------------------------------
# Slots
# ---------------------------------------------------------------------------------------


def slots_of(msg_class: type) -> dict[str, Any]:
    """Map of field name → rosidl type definition, in declaration order."""
    names = list(msg_class.get_fields_and_field_types())
    return dict(zip(names, msg_class.SLOT_TYPES, strict=True))


def slot_class(slot: rdef.NamespacedType) -> type:
    """Import the message class a NamespacedType slot refers to."""
    module = importlib.import_module(".".join(slot.namespaces))
    return getattr(module, slot.name)


def _ros_type_str(slot: Any) -> str:
    """A ROS-style type string for a slot, as ``get_fields_and_field_types`` spells it."""
    if isinstance(slot, rdef.BasicType):
        return "uint8" if slot.typename == "char" else slot.typename
    if isinstance(slot, rdef.NamespacedType):
        return f"{slot.namespaces[0]}/{slot.name}"
    if isinstance(slot, rdef.BoundedString):
        return f"string<={slot.maximum_size}"
    if isinstance(slot, rdef.UnboundedString):
        return "string"
    if isinstance(slot, rdef.BoundedWString):
        return f"wstring<={slot.maximum_size}"
    if isinstance(slot, rdef.UnboundedWString):
        return "wstring"
    if isinstance(slot, rdef.Array):
        return f"{_ros_type_str(slot.value_type)}[{slot.size}]"
    if isinstance(slot, rdef.BoundedSequence):
        return f"sequence<{_ros_type_str(slot.value_type)}, {slot.maximum_size}>"
    if isinstance(slot, rdef.UnboundedSequence):
        return f"sequence<{_ros_type_str(slot.value_type)}>"
    return str(slot)


# ---------------------------------------------------------------------------------------
# Field paths
# ---------------------------------------------------------------------------------------


@attrs.frozen
class FieldInfo:
    """What a field path resolves to.

    Attributes:
        kind: ``bool|int|float|str|bytes|msg|sequence``.
        py_type: the Python type of the value; for a sequence, that of its elements.
        is_sequence: the value is a sequence or fixed array (``kind == "sequence"``).
        msg_class: the message class when the value (or, for a sequence, its elements) is
            a message, else ``None``.
        ros_type: the ROS type string, e.g. ``float``, ``string<=10``,
            ``geometry_msgs/Point``, ``sequence<int32>``, ``double[9]``.
        element: for a sequence, the :class:`FieldInfo` of one element.
        array_size: for a fixed array, its size.
        max_size: for a bounded sequence (or bounded string), its maximum size.
        path: the resolved path.
    """

    kind: str
    py_type: type
    is_sequence: bool
    msg_class: type | None
    ros_type: str
    element: FieldInfo | None = None
    array_size: int | None = None
    max_size: int | None = None
    path: tuple[str | int, ...] = ()


def _info_for(slot: Any, path: tuple[str | int, ...]) -> FieldInfo:
    ros_type = _ros_type_str(slot)
    if isinstance(slot, rdef.AbstractNestedType):
        element = _info_for(slot.value_type, path + (0,))
        return FieldInfo(
            kind="sequence",
            py_type=element.py_type,
            is_sequence=True,
            msg_class=element.msg_class,
            ros_type=ros_type,
            element=element,
            array_size=slot.size if isinstance(slot, rdef.Array) else None,
            max_size=slot.maximum_size if isinstance(slot, rdef.BoundedSequence) else None,
            path=path,
        )
    if isinstance(slot, rdef.NamespacedType):
        cls = slot_class(slot)
        return FieldInfo("msg", cls, False, cls, ros_type, path=path)
    if isinstance(slot, rdef.AbstractGenericString):
        max_size = getattr(slot, "maximum_size", None)
        return FieldInfo("str", str, False, None, ros_type, max_size=max_size, path=path)
    typename = slot.typename
    if typename == rdef.BOOLEAN_TYPE:
        return FieldInfo("bool", bool, False, None, ros_type, path=path)
    if typename == rdef.OCTET_TYPE:
        return FieldInfo("bytes", bytes, False, None, ros_type, path=path)
    if typename in FLOAT_TYPES:
        return FieldInfo("float", float, False, None, ros_type, path=path)
    if typename == "wchar":
        return FieldInfo("str", str, False, None, ros_type, path=path)
    return FieldInfo("int", int, False, None, ros_type, path=path)


def field_type(msg_class: type, path: tuple[str | int, ...] | list[str | int] | str) -> FieldInfo:
    """Resolve a field path against a message class.

    Args:
        msg_class: a generated ROS message class.
        path: field names and integer indices, e.g. ``("pose", "pose", "position", "x")``
            or ``("data", 0)``; a string ``"pose.position.x"`` / ``"data[0]"`` also works.
            The empty path is the message itself.

    Returns:
        The :class:`FieldInfo` of the value the path points at.

    Raises:
        ConditionError: unknown field (names the bad segment and lists the valid fields),
            an index into a non-sequence, an out-of-range index into a fixed array or a
            bounded sequence, or a field name on a sequence.
    """
    if not is_msg_class(msg_class):
        raise ConditionError(
            "field_type needs a ROS message class", expected="message class", got=msg_class
        )
    if isinstance(path, str):
        path = parse_path(path)
    path = tuple(path)
    info = FieldInfo("msg", msg_class, False, msg_class, ros_name_of(msg_class))
    done: list[str | int] = []
    for seg in path:
        where = format_path(done + [seg])
        if isinstance(seg, bool) or not isinstance(seg, (str, int)):
            raise ConditionError(
                "a field path segment must be a name or an integer index",
                path=where,
                got=seg,
            )
        if isinstance(seg, int):
            if not info.is_sequence:
                raise ConditionError(
                    f"cannot index {format_path(done) or 'the message'}: it is a "
                    f"{info.ros_type}, not a sequence",
                    path=where,
                    expected="a sequence or array field",
                    got=info.ros_type,
                )
            limit = info.array_size if info.array_size is not None else info.max_size
            if limit is not None and not -limit <= seg < limit:
                raise ConditionError(
                    f"index {seg} out of range for {info.ros_type}",
                    path=where,
                    expected=f"0..{limit - 1}",
                    got=seg,
                )
            assert info.element is not None
            info = attrs.evolve(info.element, path=tuple(done) + (seg,))
        else:
            if info.kind != "msg":
                hint = (
                    f"index it first, e.g. {format_path(done + [0, seg])}"
                    if info.is_sequence
                    else None
                )
                raise ConditionError(
                    f"{format_path(done)} is a {info.ros_type}: it has no field {seg!r}",
                    path=where,
                    got=seg,
                    hint=hint,
                )
            assert info.msg_class is not None
            fields = slots_of(info.msg_class)
            if seg not in fields:
                close = difflib.get_close_matches(seg, list(fields), n=1)
                hint = f"did you mean {close[0]!r}? " if close else ""
                raise ConditionError(
                    f"unknown field {seg!r} in {ros_name_of(info.msg_class)}",
                    path=where,
                    expected=f"one of {', '.join(fields)}",
                    got=seg,
                    hint=f"{hint}valid fields: {', '.join(fields)}",
                )
            info = _info_for(fields[seg], tuple(done) + (seg,))
        done.append(seg)
    return info
