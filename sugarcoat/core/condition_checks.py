"""The field-level vocabulary of conditions: operators, field paths and value checks.

Pure Python: importing this module never imports rclpy (message classes are looked at
through :func:`sugarcoat.io.supported_types.field_type`, imported lazily). It holds what
one field leaf of a condition needs, independent of the condition tree
(:mod:`sugarcoat.core.condition`):

* :class:`Operator` and its spellings (the system-file ones, names and aliases);
* field paths: :func:`parse_path`, :func:`format_path`, :func:`make_getter`,
  :func:`get_path_value`;
* checking a reference value against the field's type (:func:`check_value`) and the
  predicate a leaf applies to the field's value (:func:`make_test`);
* the JSON form of reference values (:func:`value_to_json`, :func:`value_from_json`).
"""

from __future__ import annotations

import enum
import operator
from collections.abc import Callable, Mapping, Sequence
from typing import Any

from sugarcoat.errors import ConditionError
from sugarcoat.protocol.field_path import PathT, format_path
from sugarcoat.protocol.field_path import parse_path as _parse_path

__all__ = [
    "UNARY_OPS",
    "Operator",
    "PathT",
    "check_value",
    "field_info",
    "format_path",
    "get_path_value",
    "is_sequence_field",
    "make_getter",
    "make_test",
    "parse_path",
    "topic_msg_class",
    "value_from_json",
    "value_to_json",
]



class Operator(enum.Enum):
    """The operators of a field condition (values are the system-file spellings)."""

    EQ = "=="
    NE = "!="
    LT = "<"
    LE = "<="
    GT = ">"
    GE = ">="
    IN = "in"
    NOT_IN = "not in"
    CONTAINS = "contains"
    NOT_CONTAINS = "not contains"
    CONTAINS_ANY = "contains_any"
    CONTAINS_ALL = "contains_all"
    NOT_CONTAINS_ANY = "not_contains_any"
    NOT_CONTAINS_ALL = "not_contains_all"
    IS_TRUE = "is_true"
    IS_FALSE = "is_false"

    @classmethod
    def parse(cls, op: Operator | str) -> Operator:
        """Return the operator for ``op`` (an Operator, its spelling, name or an alias)."""
        if isinstance(op, Operator):
            return op
        key = str(op).strip()
        found = _OP_ALIASES.get(key) or _OP_ALIASES.get(key.lower())
        if found is None:
            raise ConditionError(
                f"unknown condition operator {op!r}",
                expected=sorted(o.value for o in cls),
                got=op,
            )
        return found


_OP_ALIASES: dict[str, Operator] = {o.value: o for o in Operator}
_OP_ALIASES.update({o.name.lower(): o for o in Operator})
_OP_ALIASES.update(
    {
        "is_in": Operator.IN,
        "not_in": Operator.NOT_IN,
        "not_contains": Operator.NOT_CONTAINS,
        "not contains_any": Operator.NOT_CONTAINS_ANY,
        "not contains_all": Operator.NOT_CONTAINS_ALL,
        "true": Operator.IS_TRUE,
        "false": Operator.IS_FALSE,
    }
)

_ORDERING = {Operator.LT, Operator.LE, Operator.GT, Operator.GE}
_SET_OPS = {Operator.IN, Operator.NOT_IN}
_CONTAINS_ONE = {Operator.CONTAINS, Operator.NOT_CONTAINS}
_CONTAINS_MANY = {
    Operator.CONTAINS_ANY,
    Operator.CONTAINS_ALL,
    Operator.NOT_CONTAINS_ANY,
    Operator.NOT_CONTAINS_ALL,
}
UNARY_OPS = frozenset({Operator.IS_TRUE, Operator.IS_FALSE})
"""The operators that take no reference value."""

# ---------------------------------------------------------------------------------- paths

def parse_path(path: str | Sequence[str | int]) -> PathT:
    """Turn ``"pose.pose.position.x"`` / ``"data[0]"`` (or a sequence) into a path tuple
    (the grammar of :mod:`sugarcoat.protocol.field_path`; a condition's path is not empty).

    Raises:
        ConditionError: the text is not a field path, or it is empty.
    """
    if isinstance(path, tuple | list):
        out: list[str | int] = []
        for step in path:
            if isinstance(step, bool) or not isinstance(step, str | int):
                raise ConditionError("bad field path step", path=str(path), got=step)
            out.append(step)
        return tuple(out)
    steps = _parse_path(str(path))
    if not steps:
        raise ConditionError("empty field path", path=str(path))
    return steps


def make_getter(path: PathT) -> Callable[[Any], Any]:
    """A fast accessor for ``path`` (attrgetter when the path has no index).

    The accessor raises (AttributeError, IndexError, TypeError) where the path is missing.
    """
    if not path:
        return lambda msg: msg
    if all(isinstance(s, str) for s in path):
        return operator.attrgetter(".".join(path))  # type: ignore[arg-type]

    def getter(msg: Any) -> Any:
        value = msg
        for step in path:
            value = value[step] if isinstance(step, int) else getattr(value, step)
        return value

    return getter


def get_path_value(msg: Any, path: Sequence[str | int], default: Any = None) -> Any:
    """The value at ``path`` inside ``msg``, or ``default`` where it is missing."""
    try:
        return make_getter(tuple(path))(msg)
    except (AttributeError, IndexError, KeyError, TypeError):
        return default


# ---------------------------------------------------------------------------- type check

_PY_KIND = {bool: "bool", int: "int", float: "float", str: "str", bytes: "bytes"}


def field_info(msg_class: type, path: PathT) -> Any:
    """The ``FieldInfo`` of ``path`` in ``msg_class`` (see ``io.supported_types.field_type``).

    Raises:
        ConditionError: the path does not name a field of the message.
    """
    from sugarcoat.io.supported_types import field_type

    return field_type(msg_class, path)


def topic_msg_class(topic: Any) -> type | None:
    """The ROS message class of ``topic`` (``ros_msg_type``, else its ``msg_type``), or None."""
    cls = getattr(topic, "ros_msg_type", None)
    if cls is None:
        msg_type = getattr(topic, "msg_type", None)
        get = getattr(msg_type, "get_ros_type", None)
        cls = get() if callable(get) else None
    return cls


def _element_kind(info: Any) -> str:
    """The kind of one element of a sequence field."""
    element = getattr(info, "element", None)
    if element is not None and getattr(element, "kind", None):
        return "any" if element.kind == "sequence" else element.kind
    py = getattr(info, "py_type", None)
    return _PY_KIND.get(py, "msg") if py is not None else "any"


def is_sequence_field(info: Any) -> bool:
    """True when the field described by ``info`` is a sequence or an array."""
    return bool(getattr(info, "is_sequence", False)) or getattr(info, "kind", "") == "sequence"


def _fits(kind: str, value: Any) -> bool:
    """Whether ``value`` may be compared with a field of ``kind`` (int fits float)."""
    if kind == "any":
        return True
    if kind == "bool":
        return isinstance(value, bool)
    if kind == "int":
        return isinstance(value, int) and not isinstance(value, bool)
    if kind == "float":
        return isinstance(value, int | float) and not isinstance(value, bool)
    if kind == "str":
        return isinstance(value, str)
    if kind == "bytes":
        return isinstance(value, bytes) or (
            isinstance(value, int) and not isinstance(value, bool) and 0 <= value <= 255
        )
    return False


def _norm(kind: str, value: Any) -> Any:
    """Bring a reference value to the Python form the message holds (octets are bytes)."""
    if kind == "bytes" and isinstance(value, int):
        return bytes([value])
    return value


def check_value(where: str, info: Any, op: Operator, value: Any) -> Any:
    """Check a reference value against the field it is compared with.

    Args:
        where: ``"<topic name>.<field path>"``, for error messages.
        info: the field's ``FieldInfo`` (:func:`field_info`).
        op: the operator.
        value: the reference value (``None`` for the unary operators).

    Returns:
        The reference value in the form the message holds (tuples for lists, octets as
        bytes); ``None`` for the unary operators.

    Raises:
        ConditionError: the value (or the field) does not fit the operator.
    """
    kind = getattr(info, "kind", "any")
    seq = is_sequence_field(info)
    elem = _element_kind(info) if seq else kind

    def bad(expected: str) -> ConditionError:
        return ConditionError(
            f"the value does not fit the field for operator '{op.value}'",
            path=where,
            expected=expected,
            got=value,
        )

    if op in UNARY_OPS:
        if seq or kind not in ("bool", "any"):
            raise ConditionError(
                f"'{op.value}' needs a boolean field", path=where, expected="bool", got=kind
            )
        return None
    if op in (Operator.EQ, Operator.NE):
        if seq:
            if not isinstance(value, list | tuple) or not all(_fits(elem, v) for v in value):
                raise bad(f"a list of {elem}")
            return tuple(_norm(elem, v) for v in value)
        if kind == "msg" or not _fits(kind, value):
            raise bad(kind)
        return _norm(kind, value)
    if op in _ORDERING:
        if seq or kind not in ("int", "float", "str", "any") or not _fits(kind, value):
            raise bad("a number" if kind in ("int", "float") else f"an ordered {kind} field")
        return value
    if op in _SET_OPS:
        if seq or kind == "msg":
            raise bad("a scalar field")
        if not isinstance(value, list | tuple | set | frozenset) or not all(
            _fits(kind, v) for v in value
        ):
            raise bad(f"a list of {kind}")
        return tuple(_norm(kind, v) for v in value)
    if op in _CONTAINS_ONE:
        if seq:
            if not _fits(elem, value):
                raise bad(elem)
            return _norm(elem, value)
        if kind in ("str", "any") and isinstance(value, str):
            return value
        raise bad("a sequence or string field")
    # contains_any / contains_all and their negations
    if not isinstance(value, list | tuple | set | frozenset):
        raise bad("a list")
    if seq:
        if not all(_fits(elem, v) for v in value):
            raise bad(f"a list of {elem}")
        return tuple(_norm(elem, v) for v in value)
    if kind in ("str", "any") and all(isinstance(v, str) for v in value):
        return tuple(value)
    raise bad("a sequence or string field")


def _seq_eq(a: Any, b: tuple) -> bool:
    try:
        return len(a) == len(b) and all(x == y for x, y in zip(a, b, strict=True))
    except TypeError:
        return False


def _isnan(value: Any) -> bool:
    return isinstance(value, float) and value != value


def _has_nan(value: Any) -> bool:
    try:
        return any(isinstance(x, float) and x != x for x in value)
    except TypeError:
        return False


def make_test(op: Operator, ref: Any, seq: bool) -> Callable[[Any], bool]:
    """The predicate a field leaf applies to the field's value.

    NaN: every comparison with a NaN field value is false: ``==``, ``!=``, ``<``, ``<=``,
    ``>``, ``>=``, ``in`` and ``not in`` (for a sequence field, ``==`` and ``!=`` are false
    when an element is NaN). A NaN reading is no reading: an event never fires because a
    sensor sent NaN. ``not (x == 5)`` is the boolean negation of a false test, so true.

    Args:
        op: the operator.
        ref: the reference value returned by :func:`check_value`.
        seq: whether the field is a sequence (``==``/``!=`` compare element-wise).

    Returns:
        ``test(value) -> bool``.
    """
    if op is Operator.EQ:
        return (lambda v: _seq_eq(v, ref)) if seq else (lambda v: v == ref)
    if op is Operator.NE:
        if seq:
            return lambda v: not _has_nan(v) and not _seq_eq(v, ref)
        return lambda v: not _isnan(v) and v != ref
    if op is Operator.LT:
        return lambda v: v < ref
    if op is Operator.LE:
        return lambda v: v <= ref
    if op is Operator.GT:
        return lambda v: v > ref
    if op is Operator.GE:
        return lambda v: v >= ref
    if op is Operator.IN:
        return lambda v: v in ref
    if op is Operator.NOT_IN:
        return lambda v: not _isnan(v) and v not in ref
    if op is Operator.CONTAINS:
        return lambda v: ref in v
    if op is Operator.NOT_CONTAINS:
        return lambda v: ref not in v
    if op is Operator.CONTAINS_ANY:
        return lambda v: any(r in v for r in ref)
    if op is Operator.CONTAINS_ALL:
        return lambda v: all(r in v for r in ref)
    if op is Operator.NOT_CONTAINS_ANY:
        return lambda v: not any(r in v for r in ref)
    if op is Operator.NOT_CONTAINS_ALL:
        return lambda v: not all(r in v for r in ref)
    if op is Operator.IS_TRUE:
        return lambda v: bool(v)
    return lambda v: not bool(v)


# ----------------------------------------------------------------------------- json


def value_to_json(value: Any) -> Any:
    """A JSON-friendly reference value: bytes become ``{"$bytes": hex}``, sets lists."""
    if isinstance(value, bytes):
        return {"$bytes": value.hex()}
    if isinstance(value, tuple | list | set | frozenset):
        return [value_to_json(v) for v in value]
    return value


def value_from_json(value: Any) -> Any:
    """The inverse of :func:`value_to_json`."""
    if isinstance(value, Mapping) and set(value) == {"$bytes"}:
        return bytes.fromhex(value["$bytes"])
    if isinstance(value, list):
        return [value_from_json(v) for v in value]
    return value
