"""NaN semantics of the field tests (pure: no ROS): every comparison with NaN is false."""

from __future__ import annotations

import math

import pytest

from sugarcoat.core.condition_checks import Operator, make_test

NAN = math.nan


@pytest.mark.parametrize("op", ["==", "!=", "<", "<=", ">", ">="])
def test_every_comparison_with_nan_is_false(op: str) -> None:
    assert make_test(Operator.parse(op), 5.0, seq=False)(NAN) is False


def test_not_equal_still_fires_on_a_real_difference() -> None:
    ne = make_test(Operator.NE, 5.0, seq=False)
    assert ne(4.0) is True
    assert ne(5.0) is False
    assert ne(math.inf) is True


def test_membership_with_nan_is_false() -> None:
    assert make_test(Operator.IN, (1.0, 2.0), seq=False)(NAN) is False
    assert make_test(Operator.NOT_IN, (1.0, 2.0), seq=False)(NAN) is False
    assert make_test(Operator.NOT_IN, (1.0, 2.0), seq=False)(3.0) is True


def test_sequence_with_a_nan_element_is_neither_equal_nor_different() -> None:
    assert make_test(Operator.EQ, (1.0, 2.0), seq=True)([1.0, NAN]) is False
    assert make_test(Operator.NE, (1.0, 2.0), seq=True)([1.0, NAN]) is False
    assert make_test(Operator.NE, (1.0, 2.0), seq=True)([1.0, 3.0]) is True
