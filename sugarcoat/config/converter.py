"""The cattrs converter behind every config, and the translation of its errors.

The converter is strict where YAML/TOML users get bitten: ``int`` is accepted for a
``float`` field, but a ``bool`` is never an ``int``/``float`` and strings are never coerced to
numbers (or numbers to strings). Unknown keys are refused (``forbid_extra_keys``) and every
problem is collected (``detailed_validation``); the resulting cattrs exception tree is
translated into one :class:`~sugarcoat.errors.ConfigError` listing every
:class:`~sugarcoat.errors.ConfigIssue` with its full key path and expected type.

attrs classes are structured by :func:`_structure_attrs`, which structures each field through
the converter, then runs the field's validators on the structured value, so validator
failures become issues too (all of them, not only the first).
"""

from __future__ import annotations

import enum
import types
import typing
from collections.abc import Mapping
from typing import Any, TypeVar

import attrs
import cattrs
from cattrs.errors import (
    AttributeValidationNote,
    BaseValidationError,
    ClassValidationError,
    ForbiddenExtraKeysError,
    IterableValidationNote,
)

from sugarcoat.errors import ConfigError, ConfigIssue, short_repr

from .validators import ValidatorFailure

__all__ = ["converter", "structure", "unstructure", "type_repr", "issues_from_exception"]

T = TypeVar("T")

converter = cattrs.Converter(forbid_extra_keys=True, detailed_validation=True)


class _TypeMismatch(TypeError):
    """A leaf value has the wrong type."""

    def __init__(self, expected: str, got: Any) -> None:
        super().__init__(f"expected {expected}, got {type(got).__name__} {got!r}")
        self.expected = expected
        self.got = got


class _MissingField(ValueError):
    def __init__(self, expected: str) -> None:
        super().__init__("required field is missing")
        self.expected = expected


def type_repr(tp: Any) -> str:
    """A short human name for a type annotation (``float``, ``list[int]``, ``str | None``)."""
    if tp is None or tp is type(None):
        return "None"
    if isinstance(tp, str):
        return tp
    origin = typing.get_origin(tp)
    if origin is typing.Literal:
        return " | ".join(repr(a) for a in typing.get_args(tp))
    if origin in (typing.Union, types.UnionType):
        return " | ".join(type_repr(a) for a in typing.get_args(tp))
    if origin is not None:
        args = ", ".join(type_repr(a) for a in typing.get_args(tp))
        name = getattr(origin, "__name__", str(origin))
        return f"{name}[{args}]" if args else name
    if isinstance(tp, type) and issubclass(tp, enum.Enum):
        return " | ".join(repr(m.value) for m in tp)
    return getattr(tp, "__name__", str(tp))


def _strict_float(value: Any, _: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise _TypeMismatch("float", value)
    return float(value)


def _strict_int(value: Any, _: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        if isinstance(value, float) and value.is_integer():
            raise _TypeMismatch("int (write it without a decimal point)", value)
        raise _TypeMismatch("int", value)
    return int(value)


def _strict_bool(value: Any, _: Any) -> bool:
    if not isinstance(value, bool):
        raise _TypeMismatch("bool", value)
    return value


def _strict_str(value: Any, _: Any) -> str:
    if not isinstance(value, str):
        raise _TypeMismatch("str", value)
    return value


def _structure_enum(value: Any, cls: type[enum.Enum]) -> enum.Enum:
    if isinstance(value, cls):
        return value
    for member in cls:
        if value == member.value and type(value) is type(member.value):
            return member
        if isinstance(value, str) and value == member.name:
            return member
    raise _TypeMismatch(type_repr(cls), value)


def _structure_literal(value: Any, tp: Any) -> Any:
    for arg in typing.get_args(tp):
        if value == arg and type(value) is type(arg):
            return arg
    raise _TypeMismatch(type_repr(tp), value)


def _structure_ndarray(value: Any, _: Any) -> Any:
    import numpy as np

    if isinstance(value, str | bytes | Mapping):
        raise _TypeMismatch("array-like", value)
    try:
        return np.asarray(value)
    except (ValueError, TypeError) as exc:
        raise _TypeMismatch("array-like", value) from exc


def _run_validators(inst: Any, field: attrs.Attribute, value: Any) -> None:
    if field.validator is not None:
        field.validator(inst, field, value)


def _structure_attrs(data: Any, cls: type) -> Any:
    """Structure an attrs class field by field, collecting every problem cattrs-style."""
    if isinstance(data, cls):
        return data
    if not isinstance(data, Mapping):
        raise _TypeMismatch(f"table/mapping for {cls.__name__}", data)
    attrs.resolve_types(cls)
    errors: list[Exception] = []
    values: dict[str, Any] = {}
    init_fields = [f for f in attrs.fields(cls) if f.init]
    for f in init_fields:
        key = f.alias or f.name
        if key not in data:
            if f.default is attrs.NOTHING:
                exc: Exception = _MissingField(type_repr(f.type))
                exc.__notes__ = [AttributeValidationNote(f"missing {key}", key, f.type)]
                errors.append(exc)
            continue
        try:
            values[key] = converter.structure(data[key], f.type) if f.type else data[key]
        except Exception as exc:  # noqa: BLE001 - cattrs collects them all the same way
            exc.__notes__ = [
                *getattr(exc, "__notes__", []),
                AttributeValidationNote(f"Structuring field {key}", key, f.type),
            ]
            errors.append(exc)
    # validators: run on every well-typed value, with the values so far as the instance view
    view = types.SimpleNamespace(**values)
    for f in init_fields:
        key = f.alias or f.name
        if key in values:
            try:
                _run_validators(view, f, values[key])
            except (ValueError, TypeError) as exc:
                exc.__notes__ = [
                    *getattr(exc, "__notes__", []),
                    AttributeValidationNote(f"Validating field {key}", key, f.type),
                ]
                errors.append(exc)
    allowed = {f.alias or f.name for f in init_fields}
    extra = {k for k in data if k not in allowed}
    if extra:
        errors.append(ForbiddenExtraKeysError("", cls, extra))
    if errors:
        raise ClassValidationError(f"While structuring {cls.__name__}", errors, cls)
    try:
        return cls(**values)
    except (ValueError, TypeError) as exc:
        raise ClassValidationError(f"While structuring {cls.__name__}", [exc], cls) from None


converter.register_structure_hook(float, _strict_float)
converter.register_structure_hook(int, _strict_int)
converter.register_structure_hook(bool, _strict_bool)
converter.register_structure_hook(str, _strict_str)
converter.register_structure_hook_func(
    lambda t: isinstance(t, type) and issubclass(t, enum.Enum), _structure_enum
)
converter.register_structure_hook_func(
    lambda t: typing.get_origin(t) is typing.Literal, _structure_literal
)
converter.register_structure_hook_func(attrs.has, _structure_attrs)
try:  # numpy is a dependency, but keep the converter importable without it
    import numpy as _np

    converter.register_structure_hook(_np.ndarray, _structure_ndarray)
    converter.register_unstructure_hook(_np.ndarray, lambda a: a.tolist())
except ImportError:  # pragma: no cover
    pass
converter.register_unstructure_hook_func(
    lambda t: isinstance(t, type) and issubclass(t, enum.Enum), lambda e: e.value
)


def _join(path: str, part: str | int) -> str:
    if isinstance(part, int):
        return f"{path}[{part}]"
    return f"{path}.{part}" if path else str(part)


def issues_from_exception(exc: BaseException, path: str, expected: Any = None) -> list[ConfigIssue]:
    """Flatten a cattrs exception tree into issues with full key paths.

    Args:
        exc: what cattrs raised (a ``BaseValidationError`` tree or a leaf exception).
        path: the path of the value that raised (``config``).
        expected: the type expected at ``path`` (from the enclosing note), if known.
    """
    if isinstance(exc, ForbiddenExtraKeysError):
        known = sorted(f.alias or f.name for f in attrs.fields(exc.cl)) if attrs.has(exc.cl) else []
        return [
            ConfigIssue(
                f"unknown key {short_repr(key, 60)}",
                path=_join(path, key),
                expected="one of " + ", ".join(known) if known else None,
                got=key,
                hint=_did_you_mean(key, known),
            )
            for key in sorted(exc.extra_fields)
        ]
    if isinstance(exc, BaseValidationError):
        out: list[ConfigIssue] = []
        for sub in exc.exceptions:
            sub_path, sub_expected = path, None
            for note in getattr(sub, "__notes__", []):
                if isinstance(note, AttributeValidationNote):
                    sub_path, sub_expected = _join(path, note.name), note.type
                elif isinstance(note, IterableValidationNote):
                    sub_path, sub_expected = _join(path, note.index), note.type
            out.extend(issues_from_exception(sub, sub_path, sub_expected))
        return out
    if isinstance(exc, _MissingField):
        return [ConfigIssue("required key is missing", path=path, expected=exc.expected)]
    if isinstance(exc, ValidatorFailure):
        return [ConfigIssue(str(exc), path=path, expected=exc.expected, got=exc.got)]
    if isinstance(exc, _TypeMismatch):
        return [ConfigIssue("wrong type", path=path, expected=exc.expected, got=exc.got)]
    exp = type_repr(expected) if expected is not None else None
    return [ConfigIssue(str(exc) or type(exc).__name__, path=path, expected=exp)]


def _did_you_mean(key: str, known: list[str]) -> str | None:
    import difflib

    close = difflib.get_close_matches(key, known, n=1)
    return f"did you mean {close[0]!r}?" if close else None


def structure(cls: type[T], data: Any, path: str = "config") -> T:
    """Build ``cls`` from plain data, or raise a ConfigError listing every issue.

    Args:
        cls: an attrs class (usually a ``BaseAttrs`` subclass).
        data: a mapping (from a dict, YAML, TOML or JSON).
        path: the key path of ``data`` used as prefix in every issue.

    Raises:
        ConfigError: with ``issues``, each a ConfigIssue with its full path.
    """
    try:
        return converter.structure(data, cls)
    except Exception as exc:  # noqa: BLE001 - everything becomes ConfigIssues
        issues = issues_from_exception(exc, path, cls)
        name = getattr(cls, "__name__", str(cls))
        raise ConfigError(
            f"invalid {name}: {len(issues)} problem(s)", path=path, issues=issues
        ) from None


def unstructure(obj: Any) -> Any:
    """Plain data (dicts, lists, scalars) from a config instance."""
    return converter.unstructure(obj)
