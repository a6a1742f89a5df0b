"""``MsgField``: a path inside a topic's message (what ``topic.msg`` returns).

Pure Python: importing this module never imports rclpy. A MsgField is the left side of a
field condition (``topic.msg.data < 20.0`` builds a
:class:`~sugarcoat.core.condition.FieldCondition`) and, as an action argument, a live
value (:mod:`sugarcoat.core.action`). :mod:`sugarcoat.core.condition` imports this module
and gives :class:`MsgField` the condition classes its operators build
(:meth:`MsgField.use_conditions`, when it is imported): this module never imports it, so
``condition`` and ``msg_field`` form no cycle.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from typing import Any, ClassVar

from sugarcoat.core.condition_checks import Operator, PathT, get_path_value
from sugarcoat.errors import ConditionError
from sugarcoat.protocol.field_path import join_ref

__all__ = ["MsgField"]


class MsgField:
    """A path inside a topic's message: the left side of a field condition.

    ``topic.msg`` is ``MsgField(topic, ())``; attribute access and indexing extend the
    path (``topic.msg.pose.position.x``, ``topic.msg.data[0]``). Comparison operators and
    the methods below build a :class:`Condition`. As an action argument, a MsgField is a
    live value: replaced by the field's value from the message that fired the event.
    """

    __slots__ = ("_topic", "_path")

    _field_condition: ClassVar[Callable[..., Any] | None] = None
    _coerce: ClassVar[Callable[[Any], Any] | None] = None

    @classmethod
    def use_conditions(cls, field_condition: Callable[..., Any],
                       coerce: Callable[[Any], Any]) -> None:
        """Install what the operators build: ``FieldCondition(topic, path, op, value)``
        and ``Condition.coerce(obj)`` (called by :mod:`sugarcoat.core.condition`)."""
        cls._field_condition = field_condition
        cls._coerce = coerce

    @classmethod
    def _conditions(cls) -> tuple[Callable[..., Any], Callable[[Any], Any]]:
        if cls._field_condition is None or cls._coerce is None:
            raise ConditionError("conditions on message fields need sugarcoat.core.condition",
                                 hint="import sugarcoat.core (Event, Condition) first")
        return cls._field_condition, cls._coerce

    def __init__(self, topic: Any, path: Sequence[str | int] = ()) -> None:
        object.__setattr__(self, "_topic", topic)
        object.__setattr__(self, "_path", tuple(path))

    @property
    def topic(self) -> Any:
        """The topic this field belongs to."""
        return self._topic

    @property
    def path(self) -> PathT:
        """The field path inside the message."""
        return self._path

    def __getattr__(self, name: str) -> MsgField:
        if name.startswith("_"):
            raise AttributeError(name)
        return MsgField(self._topic, (*self._path, name))

    def __getitem__(self, index: int) -> MsgField:
        if isinstance(index, bool) or not isinstance(index, int):
            raise ConditionError(
                "message fields are indexed by integers",
                path=self._where(),
                expected="int",
                got=index,
            )
        return MsgField(self._topic, (*self._path, index))

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError("MsgField is immutable")

    def __hash__(self) -> int:
        return hash((getattr(self._topic, "name", id(self._topic)), self._path))

    def __repr__(self) -> str:
        return f"MsgField({self._where()})"

    def _where(self) -> str:
        name = getattr(self._topic, "name", "?")
        return join_ref(str(name), self._path)

    def get_value(self, msg: Any, default: Any = None) -> Any:
        """This field's value inside ``msg`` (``default`` where it is missing)."""
        return get_path_value(msg, self._path, default)

    def _cond(self, op: Operator, value: Any = None) -> Any:
        return self._conditions()[0](self._topic, self._path, op, value)

    def __eq__(self, other: Any) -> Any:  # type: ignore[override]
        return self._cond(Operator.EQ, other)

    def __ne__(self, other: Any) -> Any:  # type: ignore[override]
        return self._cond(Operator.NE, other)

    def __lt__(self, other: Any) -> Any:
        return self._cond(Operator.LT, other)

    def __le__(self, other: Any) -> Any:
        return self._cond(Operator.LE, other)

    def __gt__(self, other: Any) -> Any:
        return self._cond(Operator.GT, other)

    def __ge__(self, other: Any) -> Any:
        return self._cond(Operator.GE, other)

    def is_in(self, values: Iterable[Any]) -> Any:
        """True when the field's value is one of ``values``."""
        return self._cond(Operator.IN, _as_list(values))

    def not_in(self, values: Iterable[Any]) -> Any:
        """True when the field's value is none of ``values``."""
        return self._cond(Operator.NOT_IN, _as_list(values))

    def contains(self, value: Any) -> Any:
        """True when the (sequence or string) field contains ``value``."""
        return self._cond(Operator.CONTAINS, value)

    def not_contains(self, value: Any) -> Any:
        """True when the field does not contain ``value``."""
        return self._cond(Operator.NOT_CONTAINS, value)

    def contains_any(self, values: Iterable[Any]) -> Any:
        """True when the field contains at least one of ``values``."""
        return self._cond(Operator.CONTAINS_ANY, _as_list(values))

    def contains_all(self, values: Iterable[Any]) -> Any:
        """True when the field contains every one of ``values``."""
        return self._cond(Operator.CONTAINS_ALL, _as_list(values))

    def not_contains_any(self, values: Iterable[Any]) -> Any:
        """True when the field contains none of ``values``."""
        return self._cond(Operator.NOT_CONTAINS_ANY, _as_list(values))

    def not_contains_all(self, values: Iterable[Any]) -> Any:
        """True when the field lacks at least one of ``values``."""
        return self._cond(Operator.NOT_CONTAINS_ALL, _as_list(values))

    def is_true(self) -> Any:
        """True when the boolean field is true."""
        return self._cond(Operator.IS_TRUE)

    def is_false(self) -> Any:
        """True when the boolean field is false."""
        return self._cond(Operator.IS_FALSE)

    def __invert__(self) -> Any:
        return self.is_false()

    def __and__(self, other: Any) -> Any:
        return self.is_true() & other

    def __rand__(self, other: Any) -> Any:
        return self._conditions()[1](other) & self.is_true()

    def __or__(self, other: Any) -> Any:
        return self.is_true() | other

    def __ror__(self, other: Any) -> Any:
        return self._conditions()[1](other) | self.is_true()

    def __bool__(self) -> bool:
        raise ConditionError(
            "a message field has no truth value outside an event",
            path=self._where(),
            hint="use .is_true(), & | ~ instead of and/or/not",
        )

    def __iter__(self) -> Any:
        raise TypeError("MsgField is not iterable")


def _as_list(values: Iterable[Any]) -> list[Any]:
    """The reference values of a set operator as a list (a lone string is refused)."""
    if isinstance(values, str | bytes):
        raise ConditionError("expected a list of values", expected="list", got=values)
    return list(values)
