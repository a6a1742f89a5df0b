"""Conditions on topic data: the trees that events evaluate.

Pure Python: importing this module never imports rclpy. A condition is built from a field
root (``topic.msg`` is ``MsgField(topic, ())``) with comparison operators and the set
methods, or through the explicit constructors the system-file parser uses::

    low = topic.msg.data < 20.0                       # operator form
    low = Condition.field(topic, "data", "<", 20.0)   # constructor form
    both = Condition.all([low, Condition.topic(alerts)])
    either = low | alerts                             # a Topic alone: "a fresh message arrived"
    not_low = ~low

Field paths and reference values are checked against the message type when the condition
is built (``sugarcoat.io.supported_types.field_type``); a wrong path or value raises
:class:`~sugarcoat.errors.ConditionError` naming the path.

Evaluation (:meth:`Condition.evaluate`) takes a blackboard ``{topic_name: entry}`` whose
entries have ``.msg``, ``.id`` and ``.timestamp`` (see :mod:`sugarcoat.core.blackboard`).
A condition is False while any topic read by one of its field leaves has no message or
only a stale one (older than the topic's ``data_timeout``); a missing element (index out
of range) makes its leaf False.

This module holds the condition tree. The field-level pieces (operators, field paths,
value checks) live in :mod:`sugarcoat.core.condition_checks` and the field root in
:mod:`sugarcoat.core.msg_field`; the public names are re-exported here.
"""

from __future__ import annotations

import enum
from collections.abc import Container, Iterable, Mapping, Sequence
from typing import Any

from sugarcoat.core.condition_checks import (
    UNARY_OPS,
    Operator,
    PathT,
    check_value,
    field_info,
    format_path,
    get_path_value,
    is_sequence_field,
    make_getter,
    make_test,
    parse_path,
    topic_msg_class,
    value_from_json,
    value_to_json,
)
from sugarcoat.core.msg_field import MsgField
from sugarcoat.errors import ConditionError
from sugarcoat.io.topic import Topic, register_condition_builders
from sugarcoat.protocol.field_path import join_ref

__all__ = [
    "Condition",
    "ConditionLogicOp",
    "FieldCondition",
    "LogicCondition",
    "MsgField",
    "Operator",
    "TopicCondition",
    "format_path",
    "get_path_value",
    "parse_path",
]


class ConditionLogicOp(enum.Enum):
    """How a composite condition combines its children."""

    AND = "all"
    OR = "any"
    NOT = "not"


def _as_condition(obj: Any) -> Condition:
    """Coerce an operand of & | ~ into a Condition (a Topic becomes a topic leaf)."""
    if isinstance(obj, Condition):
        return obj
    if isinstance(obj, MsgField):
        return obj.is_true()
    if hasattr(obj, "name") and (hasattr(obj, "ros_msg_type") or hasattr(obj, "msg_type")):
        return TopicCondition(obj)
    raise ConditionError(
        "cannot combine this with a condition",
        expected="a Condition, a Topic or a boolean field",
        got=obj,
    )


# ------------------------------------------------------------------------------ conditions


def _fresh_entry(entry: Any, topic: Any, now: float | None) -> bool:
    if entry is None:
        return False
    if now is None:
        return True
    timeout = getattr(topic, "data_timeout", 0.0) or 0.0
    return not (timeout > 0 and now - entry.timestamp > timeout)


class Condition:
    """Base of every condition tree node; also the home of the constructors.

    Use the classmethods :meth:`field`, :meth:`topic`, :meth:`all`, :meth:`any` and
    :meth:`negate`, or the operators ``&``, ``|`` and ``~``.
    """

    __slots__ = ("_topics", "_data_topics")

    # ----------------------------------------------------------------- constructors
    @staticmethod
    def field(topic: Any, path: str | Sequence[str | int], op: Operator | str, value: Any = None
              ) -> FieldCondition:
        """A test on one field: ``Condition.field(battery, "data", "<", 20.0)``."""
        return FieldCondition(topic, parse_path(path), Operator.parse(op), value)

    @staticmethod
    def topic(topic: Any) -> TopicCondition:
        """True while a fresh message (not yet used by a firing) is on ``topic``."""
        return TopicCondition(topic)

    @staticmethod
    def all(conditions: Iterable[Any]) -> Condition:
        """True when every condition is (AND)."""
        return LogicCondition(ConditionLogicOp.AND, [_as_condition(c) for c in conditions])

    @staticmethod
    def any(conditions: Iterable[Any]) -> Condition:
        """True when at least one condition is (OR)."""
        return LogicCondition(ConditionLogicOp.OR, [_as_condition(c) for c in conditions])

    @staticmethod
    def negate(condition: Any) -> Condition:
        """True when ``condition`` is not (NOT)."""
        return LogicCondition(ConditionLogicOp.NOT, [_as_condition(condition)])

    @staticmethod
    def coerce(obj: Any) -> Condition:
        """A Condition from a Condition, a Topic (topic leaf) or a boolean MsgField."""
        return _as_condition(obj)

    # -------------------------------------------------------------------- operators
    def __and__(self, other: Any) -> Condition:
        return Condition.all([self, other])

    def __rand__(self, other: Any) -> Condition:
        return Condition.all([other, self])

    def __or__(self, other: Any) -> Condition:
        return Condition.any([self, other])

    def __ror__(self, other: Any) -> Condition:
        return Condition.any([other, self])

    def __invert__(self) -> Condition:
        return Condition.negate(self)

    def __bool__(self) -> bool:
        raise ConditionError(
            "a condition has no truth value outside an event",
            got=str(self),
            hint="combine conditions with & | ~, not with and/or/not",
        )

    def __repr__(self) -> str:
        return f"Condition({self})"

    # ------------------------------------------------------------------- inspection
    def topics(self) -> list[Any]:
        """Every topic the condition reads, once each, in order of appearance."""
        return list(self._topics)

    def topic_names(self) -> list[str]:
        """The names of :meth:`topics`."""
        return [t.name for t in self._topics]

    def data_topics(self) -> list[Any]:
        """The topics read by field leaves: each needs a message before this can be true."""
        return list(self._data_topics)

    def leaves(self) -> list[Condition]:
        """The field and topic leaves, depth first."""
        raise NotImplementedError

    # ------------------------------------------------------------------- evaluation
    def evaluate(
        self,
        blackboard: Mapping[str, Any],
        now: float | None = None,
        fresh: Container[str] | None = None,
    ) -> bool:
        """Evaluate against a blackboard ``{topic_name: entry}``.

        Args:
            blackboard: entries with ``.msg``, ``.id``, ``.timestamp`` (monotonic s).
            now: the current monotonic time; entries older than their topic's
                ``data_timeout`` count as absent. ``None`` skips the staleness check.
            fresh: names of topics whose message has not been used by a firing yet; a
                topic leaf is true only for those. ``None``: every present message.

        Returns:
            False while a field leaf's topic lacks a (non-stale) message; else the tree.
        """
        for t in self._data_topics:
            if not _fresh_entry(blackboard.get(t.name), t, now):
                return False
        try:
            return self._eval(blackboard, now, fresh)
        except Exception:  # a surprising message shape never breaks the caller
            return False

    def _eval(self, bb: Mapping[str, Any], now: float | None, fresh: Container[str] | None
              ) -> bool:
        raise NotImplementedError

    def values(self, blackboard: Mapping[str, Any]) -> dict[str, Any]:
        """``{"topic.path": value}`` of every field leaf (for traces)."""
        out: dict[str, Any] = {}
        for leaf in self.leaves():
            if isinstance(leaf, FieldCondition):
                entry = blackboard.get(leaf.topic_obj.name)
                if entry is not None:
                    out[leaf.where] = get_path_value(entry.msg, leaf.path)
        return out

    # ---------------------------------------------------------------- serialisation
    def to_dict(self) -> dict[str, Any]:
        """A JSON-friendly form; :meth:`from_dict` reads it back."""
        raise NotImplementedError

    @staticmethod
    def from_dict(data: Mapping[str, Any], topics: Mapping[str, Any] | None = None) -> Condition:
        """Rebuild a condition from :meth:`to_dict` output.

        Args:
            data: the dict.
            topics: optional ``{name: Topic}`` used where a topic is given by name.
        """
        kind = data.get("kind")
        if kind in ("all", "any", "not"):
            children = [Condition.from_dict(c, topics) for c in data.get("children", [])]
            if kind == "not":
                if len(children) != 1:
                    raise ConditionError("'not' takes exactly one condition", got=len(children))
                return Condition.negate(children[0])
            return Condition.all(children) if kind == "all" else Condition.any(children)
        topic = _topic_from(data.get("topic"), topics)
        if kind == "topic":
            return TopicCondition(topic)
        if kind == "field":
            value = value_from_json(data.get("value"))
            return Condition.field(topic, data.get("path", ()), data["op"], value)
        raise ConditionError("unknown condition kind", expected="field|topic|all|any|not",
                             got=kind)


def _topic_from(spec: Any, topics: Mapping[str, Any] | None) -> Any:
    if isinstance(spec, str):
        if topics is not None and spec in topics:
            return topics[spec]
        raise ConditionError(f"unknown topic {spec!r}", got=spec)
    if isinstance(spec, Mapping):
        name = spec.get("name")
        if topics is not None and name in topics:
            return topics[name]
        return Topic.from_dict(dict(spec))
    raise ConditionError("a condition needs a topic", got=spec)



def _topic_to_dict(topic: Any) -> Any:
    to_dict = getattr(topic, "to_dict", None)
    return to_dict() if callable(to_dict) else {"name": topic.name}


class FieldCondition(Condition):
    """A test on one field of one topic's message."""

    __slots__ = ("topic_obj", "path", "op", "value", "ref", "where", "_get", "_test", "_seq")

    def __init__(self, topic: Any, path: Sequence[str | int], op: Operator | str,
                 value: Any = None) -> None:
        self.topic_obj = topic
        self.path: PathT = parse_path(path)
        self.op = Operator.parse(op)
        self.value = value
        name = getattr(topic, "name", None)
        if not isinstance(name, str):
            raise ConditionError("a field condition needs a Topic", got=topic)
        self.where = join_ref(name, self.path)
        if not self.path:
            raise ConditionError("a field condition needs a field path", path=self.where,
                                 hint="write topic.msg.<field>")
        msg_class = topic_msg_class(topic)
        if msg_class is None:
            raise ConditionError("the topic has no message type", path=self.where)
        try:
            info = field_info(msg_class, self.path)
        except ConditionError as err:
            raise ConditionError(err.message, path=self.where, expected=err.expected,
                                 got=err.got, hint=err.hint) from None
        self._seq = is_sequence_field(info)
        self.ref = check_value(self.where, info, self.op, value)
        self._get = make_getter(self.path)
        self._test = make_test(self.op, self.ref, self._seq)
        self._topics = (topic,)
        self._data_topics = (topic,)

    def leaves(self) -> list[Condition]:
        return [self]

    def _eval(self, bb: Mapping[str, Any], now: float | None, fresh: Container[str] | None
              ) -> bool:
        entry = bb.get(self.topic_obj.name)
        if entry is None:
            return False
        try:
            value = self._get(entry.msg)
        except (AttributeError, IndexError, TypeError):
            return False
        return bool(self._test(value))

    def __str__(self) -> str:
        if self.op in UNARY_OPS:
            return f"{self.where} {self.op.value}"
        return f"{self.where} {self.op.value} {self.value!r}"

    def to_dict(self) -> dict[str, Any]:
        return {
            "kind": "field",
            "topic": _topic_to_dict(self.topic_obj),
            "path": list(self.path),
            "op": self.op.value,
            "value": value_to_json(self.value),
        }


class TopicCondition(Condition):
    """True while the topic holds a fresh message not yet used by a firing of the event."""

    __slots__ = ("topic_obj",)

    def __init__(self, topic: Any) -> None:
        if not isinstance(getattr(topic, "name", None), str):
            raise ConditionError("a topic condition needs a Topic", got=topic)
        self.topic_obj = topic
        self._topics = (topic,)
        self._data_topics = ()

    def leaves(self) -> list[Condition]:
        return [self]

    def _eval(self, bb: Mapping[str, Any], now: float | None, fresh: Container[str] | None
              ) -> bool:
        name = self.topic_obj.name
        if fresh is not None and name not in fresh:
            return False
        return _fresh_entry(bb.get(name), self.topic_obj, now)

    def __str__(self) -> str:
        return self.topic_obj.name

    def to_dict(self) -> dict[str, Any]:
        return {"kind": "topic", "topic": _topic_to_dict(self.topic_obj)}


class LogicCondition(Condition):
    """AND / OR over children, or NOT of one child."""

    __slots__ = ("logic_op", "children")

    def __init__(self, logic_op: ConditionLogicOp, children: Sequence[Condition]) -> None:
        if not children:
            raise ConditionError(f"'{logic_op.value}' needs at least one condition")
        if logic_op is ConditionLogicOp.NOT and len(children) != 1:
            raise ConditionError("'not' takes exactly one condition", got=len(children))
        flat: list[Condition] = []
        for c in children:  # (a & b) & c -> all(a, b, c)
            if isinstance(c, LogicCondition) and c.logic_op is logic_op is not ConditionLogicOp.NOT:
                flat.extend(c.children)
            else:
                flat.append(c)
        self.logic_op = logic_op
        self.children: tuple[Condition, ...] = tuple(flat)
        seen: dict[str, Any] = {}
        data: dict[str, Any] = {}
        for c in flat:
            for t in c._topics:
                seen.setdefault(t.name, t)
            for t in c._data_topics:
                data.setdefault(t.name, t)
        self._topics = tuple(seen.values())
        self._data_topics = tuple(data.values())

    def leaves(self) -> list[Condition]:
        return [leaf for c in self.children for leaf in c.leaves()]

    def _eval(self, bb: Mapping[str, Any], now: float | None, fresh: Container[str] | None
              ) -> bool:
        if self.logic_op is ConditionLogicOp.AND:
            return all(c._eval(bb, now, fresh) for c in self.children)
        if self.logic_op is ConditionLogicOp.OR:
            return any(c._eval(bb, now, fresh) for c in self.children)
        return not self.children[0]._eval(bb, now, fresh)

    def __str__(self) -> str:
        if self.logic_op is ConditionLogicOp.NOT:
            return f"not {_paren(self.children[0])}"
        word = " and " if self.logic_op is ConditionLogicOp.AND else " or "
        return word.join(_paren(c) for c in self.children)

    def to_dict(self) -> dict[str, Any]:
        return {"kind": self.logic_op.value, "children": [c.to_dict() for c in self.children]}


def _paren(c: Condition) -> str:
    return f"({c})" if isinstance(c, LogicCondition) and c.logic_op is not ConditionLogicOp.NOT \
        else str(c)


# ``topic.msg.data < 20`` and ``topic | cond`` (io.Topic's operator sugar) build these
register_condition_builders(msg_root=lambda topic: MsgField(topic, ()), leaf=Condition.topic)
# and a MsgField's operators build these (msg_field does not import this module)
MsgField.use_conditions(FieldCondition, Condition.coerce)
