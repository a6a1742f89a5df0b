"""The condition grammar of system files: a tokenizer, a recursive-descent parser, an AST.

Two forms say the same thing: the string form ``battery.data < 20.0 and not alerts`` and
the structured form ``{all: [{field: battery.data, op: "<", value: 20}, {not: {topic:
alerts}}]}``. Both give the same neutral AST (:data:`ConditionNode`); nothing is ever
evaluated as Python. Errors are :class:`ConditionSyntaxError` carrying the character
``offset`` inside the string (or the sub-path ``where`` inside the structured form) so
diagnostics point at the exact column. :func:`to_condition` turns an AST into the runtime
:class:`sugarcoat.core.condition.Condition` (imported lazily).
"""

from __future__ import annotations

import functools
import re
from collections.abc import Iterator, Mapping
from typing import Any, NamedTuple

import attrs

from sugarcoat.errors import ConditionError
from sugarcoat.protocol.field_path import join_ref

__all__ = [
    "COMPARE_OPS",
    "SET_OPS",
    "And",
    "Or",
    "Not",
    "Compare",
    "SetTest",
    "FieldTruth",
    "TopicFresh",
    "ConditionNode",
    "ConditionSyntaxError",
    "parse_condition",
    "parse_structured",
    "parse_when",
    "leaves",
    "topics_of",
    "to_text",
    "to_condition",
]

COMPARE_OPS = ("==", "!=", "<", "<=", ">", ">=")
SET_OPS = ("in", "not in", "contains", "not contains", "contains_any", "contains_all")
_LIST_ONLY = ("in", "not in", "contains_any", "contains_all")
_KEYWORDS = {"and", "or", "not", "in", "contains", "contains_any", "contains_all", "true",
             "false"}

PathT = tuple[str | int, ...]


class ConditionSyntaxError(ConditionError):
    """A condition does not parse.

    Attributes:
        offset: 0-based character offset inside the condition string (-1: unknown).
        where: for the structured form, the key path inside it.
    """

    def __init__(self, message: str, *, offset: int = -1, where: PathT = (), **kw: Any):
        super().__init__(message, **kw)
        self.offset = offset
        self.where = tuple(where)


@attrs.define(frozen=True)
class And:
    """All of ``items`` hold."""

    items: tuple[ConditionNode, ...]


@attrs.define(frozen=True)
class Or:
    """Any of ``items`` holds."""

    items: tuple[ConditionNode, ...]


@attrs.define(frozen=True)
class Not:
    """``item`` does not hold."""

    item: ConditionNode


@attrs.define(frozen=True)
class Compare:
    """``topic.path OP value``; ``offset``/``where`` locate the field, ``value_*`` the literal."""

    topic: str
    path: PathT
    op: str
    value: Any
    offset: int = attrs.field(default=-1, eq=False)
    where: PathT = attrs.field(default=(), eq=False)
    value_offset: int = attrs.field(default=-1, eq=False)
    value_where: PathT = attrs.field(default=(), eq=False)


@attrs.define(frozen=True)
class SetTest:
    """``topic.path SETOP values`` (``in``, ``contains``...)."""

    topic: str
    path: PathT
    op: str
    value: Any
    offset: int = attrs.field(default=-1, eq=False)
    where: PathT = attrs.field(default=(), eq=False)
    value_offset: int = attrs.field(default=-1, eq=False)
    value_where: PathT = attrs.field(default=(), eq=False)


@attrs.define(frozen=True)
class FieldTruth:
    """A boolean field alone: true when the field is true."""

    topic: str
    path: PathT
    offset: int = attrs.field(default=-1, eq=False)
    where: PathT = attrs.field(default=(), eq=False)


@attrs.define(frozen=True)
class TopicFresh:
    """A topic key alone: true while a fresh message has arrived on it."""

    topic: str
    offset: int = attrs.field(default=-1, eq=False)
    where: PathT = attrs.field(default=(), eq=False)


ConditionNode = And | Or | Not | Compare | SetTest | FieldTruth | TopicFresh

# --------------------------------------------------------------------------- tokenizer

_TOKEN = re.compile(
    r"""(?P<ws>\s+)
      | (?P<num>[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?)
      | (?P<name>[A-Za-z_][A-Za-z0-9_]*)
      | (?P<str>"(?:[^"\\]|\\.)*"|'(?:[^'\\]|\\.)*')
      | (?P<op>==|!=|<=|>=|<|>)
      | (?P<punct>[.\[\](),])
    """,
    re.VERBOSE,
)
_ESCAPES = {"n": "\n", "t": "\t", "\\": "\\", '"': '"', "'": "'"}


class _Tok(NamedTuple):
    kind: str
    text: str
    pos: int


def _tokenize(text: str) -> list[_Tok]:
    out: list[_Tok] = []
    pos = 0
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if m is None:
            ch = text[pos]
            if ch in "\"'":
                raise ConditionSyntaxError("unterminated string", offset=pos)
            if ch == "=":
                raise ConditionSyntaxError("unexpected '='", offset=pos,
                                           hint="comparison is '=='")
            raise ConditionSyntaxError(f"unexpected character {ch!r}", offset=pos)
        kind = m.lastgroup or ""
        if kind != "ws":
            if kind == "name" and m.group() in _KEYWORDS:
                kind = "kw"
            out.append(_Tok(kind, m.group(), pos))
        pos = m.end()
    out.append(_Tok("end", "", len(text)))
    return out


def _unquote(raw: str) -> str:
    body = raw[1:-1]
    return re.sub(r"\\(.)", lambda m: _ESCAPES.get(m.group(1), m.group(1)), body)


# --------------------------------------------------------------------------- parser


class _Parser:
    def __init__(self, text: str) -> None:
        self.toks = _tokenize(text)
        self.k = 0
        self.depth = 0

    @property
    def tok(self) -> _Tok:
        return self.toks[self.k]

    def next(self) -> _Tok:
        tok = self.toks[self.k]
        self.k += 1
        return tok

    def at_kw(self, *words: str) -> bool:
        return self.tok.kind == "kw" and self.tok.text in words

    def fail(self, message: str, tok: _Tok | None = None, hint: str | None = None) -> None:
        tok = tok or self.tok
        raise ConditionSyntaxError(message, offset=tok.pos, hint=hint)

    def describe(self, tok: _Tok) -> str:
        return "the end of the condition" if tok.kind == "end" else f"'{tok.text}'"

    def parse(self) -> ConditionNode:
        if self.tok.kind == "end":
            self.fail("empty condition")
        node = self.or_()
        if self.tok.kind != "end":
            hint = "join tests with 'and' / 'or'" if self.tok.kind in ("name", "kw") else None
            self.fail(f"unexpected {self.describe(self.tok)}", hint=hint)
        return node

    def or_(self) -> ConditionNode:
        items = [self.and_()]
        while self.at_kw("or"):
            self.next()
            items.append(self.and_())
        return items[0] if len(items) == 1 else Or(tuple(items))

    def and_(self) -> ConditionNode:
        items = [self.unary()]
        while self.at_kw("and"):
            self.next()
            items.append(self.unary())
        return items[0] if len(items) == 1 else And(tuple(items))

    def unary(self) -> ConditionNode:
        self.depth += 1
        if self.depth > 100:
            self.fail("condition nested too deeply")
        try:
            if self.at_kw("not"):
                self.next()
                return Not(self.unary())
            if self.tok.text == "(" and self.tok.kind == "punct":
                self.next()
                node = self.or_()
                if self.tok.text != ")":
                    self.fail(f"expected ')', got {self.describe(self.tok)}")
                self.next()
                return node
            return self.test()
        finally:
            self.depth -= 1

    def test(self) -> ConditionNode:
        start = self.tok
        if start.kind != "name":
            self.fail(f"expected a topic or a field, got {self.describe(start)}")
        self.next()
        path: list[str | int] = []
        while self.tok.text in (".", "[") and self.tok.kind == "punct":
            if self.next().text == ".":
                if self.tok.kind not in ("name", "kw"):
                    self.fail(f"expected a field name after '.', got {self.describe(self.tok)}")
                path.append(self.next().text)
            else:
                idx = self.tok
                if idx.kind != "num" or not re.fullmatch(r"\d+", idx.text):
                    self.fail(f"expected an index, got {self.describe(idx)}",
                              hint="indices are non-negative integers, e.g. data[0]")
                self.next()
                path.append(int(idx.text))
                if self.tok.text != "]":
                    self.fail(f"expected ']', got {self.describe(self.tok)}")
                self.next()
        topic = start.text
        if self.tok.kind == "op":
            op = self.next().text
            if not path:
                self.fail(f"'{topic}' is a topic, compare one of its fields", start,
                          hint=f"e.g. {topic}.data {op} ...")
            vtok = self.tok
            return Compare(topic, tuple(path), op, self.literal(), offset=start.pos,
                           value_offset=vtok.pos)
        op = self.set_op()
        if op is not None:
            if not path:
                self.fail(f"'{topic}' is a topic, test one of its fields", start)
            vtok = self.tok
            value = self.literal()
            if op in _LIST_ONLY and not isinstance(value, list):
                self.fail(f"'{op}' needs a list, e.g. [1, 2]", vtok)
            return SetTest(topic, tuple(path), op, value, offset=start.pos,
                           value_offset=vtok.pos)
        if path:
            return FieldTruth(topic, tuple(path), offset=start.pos)
        return TopicFresh(topic, offset=start.pos)

    def set_op(self) -> str | None:
        if self.at_kw("in", "contains", "contains_any", "contains_all"):
            return self.next().text
        if self.at_kw("not"):
            following = self.toks[self.k + 1]
            if following.kind == "kw" and following.text in ("in", "contains"):
                self.next()
                return "not " + self.next().text
        return None

    def literal(self) -> Any:
        tok = self.tok
        if tok.kind == "num":
            self.next()
            text = tok.text
            return float(text) if any(c in text for c in ".eE") else int(text)
        if tok.kind == "str":
            self.next()
            return _unquote(tok.text)
        if tok.kind == "kw" and tok.text in ("true", "false"):
            self.next()
            return tok.text == "true"
        if tok.text == "[" and tok.kind == "punct":
            self.next()
            items: list[Any] = []
            while self.tok.text != "]":
                if isinstance(self.tok, _Tok) and self.tok.text == "[":
                    self.fail("nested lists are not supported")
                items.append(self.literal())
                if self.tok.text == ",":
                    self.next()
                elif self.tok.text != "]":
                    self.fail(f"expected ',' or ']', got {self.describe(self.tok)}")
            self.next()
            return items
        hint = "quote strings: 'text'" if tok.kind in ("name", "kw") else None
        self.fail(f"expected a value (number, 'string', true, false or a list), got "
                  f"{self.describe(tok)}", hint=hint)
        return None


@functools.lru_cache(maxsize=8192)
def parse_condition(text: str) -> ConditionNode:
    """Parse the string form of a condition.

    Args:
        text: e.g. ``"battery.data < 20.0 and not alerts"``.

    Returns:
        The AST.

    Raises:
        ConditionSyntaxError: with ``offset`` at the offending character.
    """
    return _Parser(text).parse()


def _split_field(text: Any, where: PathT) -> tuple[str, PathT]:
    if not isinstance(text, str):
        raise ConditionSyntaxError("a field is a string like battery.data", where=where)
    try:
        node = parse_condition(text)
    except ConditionSyntaxError as exc:
        raise ConditionSyntaxError(f"bad field {text!r}: {exc.message}", where=where) from exc
    if isinstance(node, FieldTruth):
        return node.topic, node.path
    raise ConditionSyntaxError(f"bad field {text!r}: expected topic.field.path", where=where)


def parse_structured(data: Any, where: PathT = ()) -> ConditionNode:
    """Parse the structured form (``{all: [...]}``, ``{field, op, value}``, ``{topic}``...).

    Args:
        data: the mapping as read from the file.
        where: its key path inside the ``when`` value (for error locations).

    Raises:
        ConditionSyntaxError: with ``where`` at the offending key.
    """
    if isinstance(data, str):
        return parse_condition(data)
    if not isinstance(data, Mapping) or not data:
        raise ConditionSyntaxError("a condition is a string or a map with one of all, any, "
                                   "not, field, topic", where=where)
    keys = set(data)
    if keys & {"all", "any"}:
        if len(keys) != 1:
            raise ConditionSyntaxError("'all'/'any' stand alone in their map", where=where)
        key = next(iter(keys))
        items = data[key]
        if not isinstance(items, list) or not items:
            raise ConditionSyntaxError(f"'{key}' needs a non-empty list", where=where + (key,))
        nodes = tuple(parse_structured(x, where + (key, i)) for i, x in enumerate(items))
        return And(nodes) if key == "all" else Or(nodes)
    if "not" in keys:
        if len(keys) != 1:
            raise ConditionSyntaxError("'not' stands alone in its map", where=where)
        return Not(parse_structured(data["not"], where + ("not",)))
    if "topic" in keys:
        if len(keys) != 1 or not isinstance(data["topic"], str):
            raise ConditionSyntaxError("{topic: KEY} takes a topic key alone", where=where)
        return TopicFresh(data["topic"], where=where + ("topic",))
    if "field" in keys:
        extra = keys - {"field", "op", "value"}
        if extra:
            raise ConditionSyntaxError(f"unknown key '{sorted(extra)[0]}' in a field test",
                                       where=where + (sorted(extra)[0],))
        topic, path = _split_field(data["field"], where + ("field",))
        fwhere = where + ("field",)
        if "op" not in keys:
            if "value" in keys:
                raise ConditionSyntaxError("'value' needs an 'op'", where=where + ("value",))
            return FieldTruth(topic, path, where=fwhere)
        op = data["op"]
        if op not in COMPARE_OPS + SET_OPS:
            raise ConditionSyntaxError(f"unknown operator {op!r}", where=where + ("op",),
                                       hint="one of " + ", ".join(COMPARE_OPS + SET_OPS))
        if "value" not in keys:
            raise ConditionSyntaxError(f"operator '{op}' needs a 'value'", where=where)
        value = data["value"]
        vwhere = where + ("value",)
        if op in COMPARE_OPS:
            return Compare(topic, path, op, value, where=fwhere, value_where=vwhere)
        if op in _LIST_ONLY and not isinstance(value, list):
            raise ConditionSyntaxError(f"'{op}' needs a list value", where=vwhere)
        return SetTest(topic, path, op, value, where=fwhere, value_where=vwhere)
    raise ConditionSyntaxError(f"unknown condition key '{sorted(map(str, keys))[0]}'",
                               where=where, hint="one of all, any, not, field, topic")


def parse_when(value: Any) -> ConditionNode:
    """Parse a ``when`` value in either form."""
    return parse_condition(value) if isinstance(value, str) else parse_structured(value)


def leaves(node: ConditionNode) -> Iterator[Compare | SetTest | FieldTruth | TopicFresh]:
    """Every test of a condition, left to right."""
    if isinstance(node, (And, Or)):
        for item in node.items:
            yield from leaves(item)
    elif isinstance(node, Not):
        yield from leaves(node.item)
    else:
        yield node


def topics_of(node: ConditionNode) -> list[str]:
    """The topic keys a condition reads, in order of first use."""
    return list(dict.fromkeys(leaf.topic for leaf in leaves(node)))


def _lit(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, list):
        return "[" + ", ".join(_lit(v) for v in value) + "]"
    return repr(value)


def to_text(node: ConditionNode) -> str:
    """The canonical string form of a condition (parses back to an equal AST)."""
    if isinstance(node, (And, Or)):
        joiner = " and " if isinstance(node, And) else " or "
        return joiner.join(
            f"({to_text(i)})" if isinstance(i, (And, Or)) else to_text(i) for i in node.items)
    if isinstance(node, Not):
        inner = to_text(node.item)
        return f"not ({inner})" if isinstance(node.item, (And, Or)) else f"not {inner}"
    if isinstance(node, (Compare, SetTest)):
        return f"{join_ref(node.topic, node.path)} {node.op} {_lit(node.value)}"
    if isinstance(node, FieldTruth):
        return join_ref(node.topic, node.path)
    return node.topic


def to_condition(node: ConditionNode, topics: Mapping[str, Any]) -> Any:
    """Build the runtime condition tree of :mod:`sugarcoat.core.condition`.

    Args:
        node: the AST.
        topics: topic key → :class:`sugarcoat.io.topic.Topic`.

    Returns:
        A :class:`sugarcoat.core.condition.Condition`.
    """
    from sugarcoat.core.condition import Condition

    if isinstance(node, And):
        return Condition.all([to_condition(i, topics) for i in node.items])
    if isinstance(node, Or):
        return Condition.any([to_condition(i, topics) for i in node.items])
    if isinstance(node, Not):
        return Condition.negate(to_condition(node.item, topics))
    if isinstance(node, (Compare, SetTest)):
        return Condition.field(topics[node.topic], node.path, node.op, node.value)
    if isinstance(node, FieldTruth):
        return Condition.field(topics[node.topic], node.path, "is_true")
    return Condition.topic(topics[node.topic])
