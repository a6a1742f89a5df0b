"""The condition grammar: parser, structured form, canonical text, runtime conversion."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sugarcoat.system.conditions import (
    And,
    Compare,
    ConditionSyntaxError,
    FieldTruth,
    Not,
    Or,
    SetTest,
    TopicFresh,
    parse_condition,
    parse_structured,
    to_condition,
    to_text,
    topics_of,
)


def test_precedence_not_and_or() -> None:
    node = parse_condition("a.x < 1 or not b and c.flag")
    assert node == Or((Compare("a", ("x",), "<", 1),
                       And((Not(TopicFresh("b")), FieldTruth("c", ("flag",))))))


def test_paths_literals_and_set_ops() -> None:
    node = parse_condition("odom.pose.pose.position.x >= -2.5e0 and s.data[3] != 'it''s'"
                           .replace("'it''s'", '"q\\"uote"'))
    assert node == And((Compare("odom", ("pose", "pose", "position", "x"), ">=", -2.5),
                        Compare("s", ("data", 3), "!=", 'q"uote')))
    assert parse_condition("a.b in [1, 2.0, 'x', true]") == SetTest(
        "a", ("b",), "in", [1, 2.0, "x", True])
    assert parse_condition("a.b not in [1]").op == "not in"
    assert parse_condition("a.b not contains 'z'").op == "not contains"
    assert parse_condition("a.b contains_all ['x']").op == "contains_all"
    assert parse_condition("(a.b == false)") == Compare("a", ("b",), "==", False)


@pytest.mark.parametrize(("text", "offset", "fragment"), [
    ("", 0, "empty condition"),
    ("a.b <", 5, "expected a value"),
    ("a.b = 1", 4, "unexpected '='"),
    ("a.b < 1 and", 11, "expected a topic"),
    ("a.b < 1 b.c > 2", 8, "unexpected 'b'"),
    ("(a.b < 1", 8, "expected ')'"),
    ("a < 1", 0, "is a topic"),
    ("a.b in 1", 7, "needs a list"),
    ("a.b < 'x", 6, "unterminated string"),
    ("a.b < 1 $", 8, "unexpected character"),
    ("a.[1]", 2, "field name"),
    ("a.b[x] < 1", 4, "index"),
    ("a.b < foo", 6, "expected a value"),
])
def test_syntax_errors_point_at_the_offending_character(text: str, offset: int,
                                                        fragment: str) -> None:
    with pytest.raises(ConditionSyntaxError) as info:
        parse_condition(text)
    assert info.value.offset == offset
    assert fragment in info.value.message


def test_deep_nesting_is_an_error_not_a_crash() -> None:
    with pytest.raises(ConditionSyntaxError, match="nested too deeply"):
        parse_condition("(" * 500 + "a" + ")" * 500)
    with pytest.raises(ConditionSyntaxError):
        parse_condition("not " * 500 + "a")


def test_structured_form_equals_string_form() -> None:
    structured = {"all": [{"field": "battery.data", "op": "<", "value": 20},
                          {"not": {"topic": "alerts"}},
                          {"any": [{"field": "s.ok"}, {"field": "s.v", "op": "in",
                                                        "value": [1, 2]}]}]}
    text = "battery.data < 20 and not alerts and (s.ok or s.v in [1, 2])"
    assert parse_structured(structured) == parse_condition(text)
    assert topics_of(parse_condition(text)) == ["battery", "alerts", "s"]


@pytest.mark.parametrize(("data", "where"), [
    ({}, ()),
    ({"all": []}, ("all",)),
    ({"all": [{"topic": "a"}], "any": []}, ()),
    ({"field": "a.b", "op": "<<", "value": 1}, ("op",)),
    ({"field": "a.b", "op": "<"}, ()),
    ({"field": "a.b", "value": 1}, ("value",)),
    ({"field": "a", "op": "<", "value": 1}, ("field",)),
    ({"field": "a.b", "op": "in", "value": 1}, ("value",)),
    ({"any": [{"topic": "a"}, {"bogus": 1}]}, ("any", 1)),
    ({"field": "a.b", "extra": 1}, ("extra",)),
    ({"not": {"topic": 3}}, ("not",)),
])
def test_structured_errors_carry_their_sub_path(data: object, where: tuple) -> None:
    with pytest.raises(ConditionSyntaxError) as info:
        parse_structured(data)
    assert info.value.where == where


_names = st.from_regex(r"[a-z][a-z0-9_]{0,5}", fullmatch=True).filter(
    lambda s: s not in {"and", "or", "not", "in", "contains", "contains_any",
                        "contains_all", "true", "false"})
_lits = st.one_of(st.integers(-1000, 1000), st.booleans(),
                  st.floats(allow_nan=False, allow_infinity=False, width=32),
                  st.text(st.characters(codec="ascii", exclude_characters="\\\r\n\t"),
                          max_size=5))
_leaf = st.one_of(
    st.builds(TopicFresh, _names),
    st.builds(lambda t, p: FieldTruth(t, tuple(p)), _names,
              st.lists(st.one_of(_names, st.integers(0, 9)), min_size=1, max_size=3)),
    st.builds(lambda t, p, op, v: Compare(t, (p,), op, v), _names, _names,
              st.sampled_from(["==", "!=", "<", "<=", ">", ">="]), _lits),
    st.builds(lambda t, p, op, v: SetTest(t, (p,), op, v), _names, _names,
              st.sampled_from(["in", "not in", "contains_any"]), st.lists(_lits, max_size=3)),
)
_trees = st.recursive(_leaf, lambda kids: st.one_of(
    st.builds(lambda xs: And(tuple(xs)), st.lists(kids, min_size=2, max_size=3)),
    st.builds(lambda xs: Or(tuple(xs)), st.lists(kids, min_size=2, max_size=3)),
    st.builds(Not, kids)), max_leaves=8)


def _flat(node: object) -> object:
    """Flatten nested And/Or of the same kind (the text form cannot tell them apart)."""
    if isinstance(node, (And, Or)):
        items: list[object] = []
        for i in node.items:
            i = _flat(i)
            items.extend(i.items if type(i) is type(node) else [i])
        return type(node)(tuple(items))
    if isinstance(node, Not):
        return Not(_flat(node.item))
    return node


@settings(max_examples=150, deadline=None)
@given(_trees)
def test_to_text_round_trips(tree: object) -> None:
    text = to_text(tree)
    assert _flat(parse_condition(text)) == _flat(tree)


def test_to_condition_builds_the_runtime_tree() -> None:
    from sugarcoat.core.condition import Condition
    from sugarcoat.io.topic import Topic

    topics = {"battery": Topic("/battery_level", "Float32"), "alerts": Topic("/alerts", "String"),
              "flag": Topic("/flag", "Bool")}
    cond = to_condition(parse_condition(
        "battery.data < 20 and not alerts or flag.data or alerts.data in ['a']"), topics)
    assert isinstance(cond, Condition)
    assert sorted(t.name for t in cond.topics()) == ["/alerts", "/battery_level", "/flag"]
