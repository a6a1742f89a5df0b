"""Validators for config fields.

Each validator is an attrs-compatible callable ``(instance, attribute, value)`` that raises
:class:`ValidatorFailure` (a ``ValueError``) when the value does not fit. The failure carries
what was expected and what was got, so :func:`sugarcoat.config.structure` turns it into a
:class:`~sugarcoat.errors.ConfigIssue` with the field's full path. ``repr()`` of a validator is
its human text (``in_range(0, 100)``), used by ``fields_info()`` and ``sugar components``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any

from sugarcoat.limits import MIN_RATE_HZ

__all__ = [
    "ValidatorFailure",
    "Validator",
    "in_range",
    "in_range_discretized",
    "gt",
    "lt",
    "ge",
    "le",
    "in_",
    "list_contained_in",
    "array_shape",
    "rate_hz",
]


class ValidatorFailure(ValueError):
    """A value failed a validator.

    Args:
        message: what is wrong.
        expected: what the validator accepts (human text).
        got: the offending value.
    """

    def __init__(self, message: str, *, expected: str, got: Any) -> None:
        super().__init__(message)
        self.expected = expected
        self.got = got


class Validator:
    """Base of the validators: a description and a check."""

    text: str = "validator"

    def check(self, value: Any) -> bool:
        """Return True when ``value`` is acceptable."""
        raise NotImplementedError

    def __call__(self, instance: Any, attribute: Any, value: Any) -> None:
        ok = False
        try:
            ok = self.check(value)
        except TypeError:
            ok = False
        if not ok:
            name = getattr(attribute, "name", "value")
            raise ValidatorFailure(
                f"{name}={value!r} does not satisfy {self.text}", expected=self.text, got=value
            )

    def __repr__(self) -> str:
        return self.text


def _num(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


class _InRange(Validator):
    def __init__(self, min_value: float, max_value: float) -> None:
        if min_value > max_value:
            raise ValueError(f"in_range: min {min_value} > max {max_value}")
        self.min, self.max = min_value, max_value
        self.text = f"in_range({min_value}, {max_value})"

    def check(self, value: Any) -> bool:
        return _num(value) and self.min <= value <= self.max


class _InRangeDiscretized(Validator):
    def __init__(self, step: float, min_value: float, max_value: float) -> None:
        if step <= 0:
            raise ValueError("in_range_discretized: step must be > 0")
        self.step, self.min, self.max = step, min_value, max_value
        self.text = f"in_range_discretized(step={step}, {min_value}, {max_value})"

    def check(self, value: Any) -> bool:
        if not (_num(value) and self.min <= value <= self.max):
            return False
        k = (value - self.min) / self.step
        return math.isclose(k, round(k), abs_tol=1e-9)


class _Compare(Validator):
    _OPS = {
        ">": ("gt", lambda a, b: a > b),
        "<": ("lt", lambda a, b: a < b),
        ">=": ("ge", lambda a, b: a >= b),
        "<=": ("le", lambda a, b: a <= b),
    }

    def __init__(self, ref: float, op: str) -> None:
        self.ref, self.op = ref, op
        self.text = f"{self._OPS[op][0]}({ref})"

    def check(self, value: Any) -> bool:
        return _num(value) and bool(self._OPS[self.op][1](value, self.ref))


class _In(Validator):
    def __init__(self, values: Iterable[Any]) -> None:
        self.values = list(values)
        self.text = f"in_({self.values!r})"

    def check(self, value: Any) -> bool:
        return any(
            value == v and isinstance(value, bool) == isinstance(v, bool) for v in self.values
        )


class _ListContainedIn(Validator):
    def __init__(self, values: Iterable[Any]) -> None:
        self.values = list(values)
        self.text = f"list_contained_in({self.values!r})"

    def check(self, value: Any) -> bool:
        if isinstance(value, str | bytes) or not isinstance(value, Iterable):
            return False
        return all(v in self.values for v in value)


class _ArrayShape(Validator):
    def __init__(self, shape: Sequence[int | None], dtype: Any = None) -> None:
        self.shape = tuple(shape)
        self.dtype = dtype
        dt = "" if dtype is None else f", dtype={getattr(dtype, '__name__', dtype)}"
        self.text = f"array_shape({self.shape}{dt})"

    def check(self, value: Any) -> bool:
        import numpy as np

        try:
            arr = np.asarray(value)
        except (ValueError, TypeError):
            return False
        if arr.ndim != len(self.shape):
            return False
        if any(s is not None and s != a for s, a in zip(self.shape, arr.shape, strict=True)):
            return False
        if self.dtype is not None and not np.issubdtype(arr.dtype, np.dtype(self.dtype)):
            return False
        return True


class _Rate(Validator):
    def __init__(self, maximum: float) -> None:
        self.min, self.max = MIN_RATE_HZ, maximum
        self.text = f"rate_hz({MIN_RATE_HZ:g}, {maximum:g})"

    def check(self, value: Any) -> bool:
        return _num(value) and math.isfinite(value) and self.min <= value <= self.max


def rate_hz(maximum: float) -> Validator:
    """Accept a rate in Hz: finite, ``limits.MIN_RATE_HZ <= v <= maximum`` (no NaN/inf)."""
    return _Rate(maximum)


def in_range(min_value: float, max_value: float) -> Validator:
    """Accept numbers with ``min_value <= v <= max_value`` (inclusive)."""
    return _InRange(min_value, max_value)


def in_range_discretized(step: float, min_value: float, max_value: float) -> Validator:
    """Accept numbers in ``[min_value, max_value]`` that are ``min_value + k * step``."""
    return _InRangeDiscretized(step, min_value, max_value)


def gt(value: float) -> Validator:
    """Accept numbers strictly greater than ``value``."""
    return _Compare(value, ">")


def lt(value: float) -> Validator:
    """Accept numbers strictly less than ``value``."""
    return _Compare(value, "<")


def ge(value: float) -> Validator:
    """Accept numbers greater than or equal to ``value``."""
    return _Compare(value, ">=")


def le(value: float) -> Validator:
    """Accept numbers less than or equal to ``value``."""
    return _Compare(value, "<=")


def in_(values: Iterable[Any]) -> Validator:
    """Accept one of ``values``."""
    return _In(values)


def list_contained_in(values: Iterable[Any]) -> Validator:
    """Accept a list whose every element is one of ``values``."""
    return _ListContainedIn(values)


def array_shape(shape: Sequence[int | None], dtype: Any = None) -> Validator:
    """Accept an array-like of the given shape (``None`` = any size) and numpy dtype kind."""
    return _ArrayShape(shape, dtype)
