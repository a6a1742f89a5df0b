"""Arguments of a system file: the ``args:`` declarations and the values given to them.

A declaration is ``NAME: {type: str|int|float|bool, default: ..., description: ...,
choices: [...]}`` (type ``str`` unless given; no default = required). Values come from the
command line as text (``NAME:=VALUE``, converted by :func:`from_text`) or from an including
file's ``include[].args`` as typed data (checked by :func:`check_value`). Types are strict,
as in component configs: an int fits a float, nothing else is coerced.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Mapping
from typing import Any

import attrs

from sugarcoat.errors import SugarcoatError
from sugarcoat.system.diagnostics import PathT, did_you_mean
from sugarcoat.system.model import ARG_TYPES, ArgSpec

__all__ = [
    "ARG_TYPES",
    "MAX_ARG_CHARS",
    "MAX_ARGS",
    "ArgDecl",
    "ArgValueError",
    "ArgUsageError",
    "REQUIRED",
    "parse_decls",
    "from_text",
    "check_value",
    "parse_assignments",
    "describe",
]

MAX_ARGS = 256
MAX_ARG_CHARS = 4096
REQUIRED = None
_IDENT = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")
_DECL_KEYS = ("type", "default", "description", "choices")


class ArgValueError(SugarcoatError):
    """A value does not fit an argument's type or choices."""


class ArgUsageError(SugarcoatError):
    """A ``NAME:=VALUE`` on the command line is malformed or names no argument."""


@attrs.define(frozen=True)
class ArgDecl:
    """One declared argument.

    Attributes:
        name: the argument's name.
        type: ``str``, ``int``, ``float`` or ``bool``.
        default: the default as written (may hold substitutions), ``None`` = required.
        description: what it is for.
        choices: the allowed values, if restricted.
        path: its key path in the file (``("args", name)``).
    """

    name: str
    type: str = "str"
    default: Any = None
    description: str = ""
    choices: tuple[Any, ...] | None = None
    path: PathT = ()

    @property
    def required(self) -> bool:
        """No default: the argument must be given."""
        return self.default is None


def parse_decls(data: Any, error: Any) -> dict[str, ArgDecl]:
    """Read the ``args`` section.

    Args:
        data: the value of ``args`` (a map, or ``None`` when absent).
        error: ``error(path, message, hint=None, key=False)`` reports a problem.

    Returns:
        The well-formed declarations (malformed ones are reported and left out).
    """
    out: dict[str, ArgDecl] = {}
    if data is None:
        return out
    if not isinstance(data, dict):
        error(("args",), "expected a map of argument name to declaration",
              "e.g. args: {speed: {type: float, default: 0.5}}")
        return out
    if len(data) > MAX_ARGS:
        error(("args",), f"more than {MAX_ARGS} arguments")
        return out
    for name, decl in data.items():
        path: PathT = ("args", name)
        if not _IDENT.match(str(name)):
            error(path, f"{name!r} is not an identifier: an argument name starts with a "
                        "letter, then letters, digits or _", key=True)
            continue
        if not isinstance(decl, dict):
            error(path, "expected a map with type, default, description, choices",
                  f"e.g. {name}: {{type: str, default: ...}}")
            continue
        ok = True
        for key in decl:
            if key not in _DECL_KEYS:
                error(path + (key,), f"unknown key '{key}'",
                      did_you_mean(str(key), _DECL_KEYS) or "allowed keys: "
                      + ", ".join(_DECL_KEYS), key=True)
                ok = False
        typ = decl.get("type", "str")
        if typ not in ARG_TYPES:
            error(path + ("type",), f"unknown argument type {typ!r}",
                  (did_you_mean(str(typ), ARG_TYPES) if isinstance(typ, str) else None)
                  or "one of: " + ", ".join(ARG_TYPES))
            continue
        desc = decl.get("description", "")
        if not isinstance(desc, str):
            error(path + ("description",), "expected a string")
            ok = False
        choices = decl.get("choices")
        if choices is not None:
            if not isinstance(choices, list) or not choices:
                error(path + ("choices",), "expected a non-empty list of values")
                continue
            for i, c in enumerate(choices):
                try:
                    check_value(ArgDecl(str(name), typ), c)
                except ArgValueError as exc:
                    error(path + ("choices", i), exc.message, exc.hint)
                    ok = False
            choices = tuple(choices)
        if ok:
            out[str(name)] = ArgDecl(str(name), typ, decl.get("default"), desc or "",
                                     choices, path)
    return out


def _fits(typ: str, value: Any) -> bool:
    if typ == "bool":
        return isinstance(value, bool)
    if isinstance(value, bool):
        return False
    if typ == "int":
        return isinstance(value, int)
    if typ == "float":
        return isinstance(value, (int, float)) and math.isfinite(value)
    return isinstance(value, str)


_WANT = {"str": "a string", "int": "an integer", "float": "a finite number",
         "bool": "true or false"}


def check_value(decl: ArgDecl, value: Any) -> Any:
    """Check a typed value against an argument (an int given to a float becomes a float).

    Raises:
        ArgValueError: wrong type, not one of the choices, or too long.
    """
    if not _fits(decl.type, value):
        got = "a boolean" if isinstance(value, bool) else (
            f"{value!r}" if isinstance(value, (str, int, float)) else type(value).__name__)
        hint = None
        if decl.type == "str" and isinstance(value, (int, float)):
            hint = "quote it to pass it as text"
        raise ArgValueError(f"argument '{decl.name}' is {decl.type}: expected "
                            f"{_WANT[decl.type]}, got {got}", hint=hint)
    if decl.type == "float":
        value = float(value)
    if isinstance(value, str) and len(value) > MAX_ARG_CHARS:
        raise ArgValueError(f"argument '{decl.name}': a value longer than {MAX_ARG_CHARS} "
                            "characters")
    if decl.choices is not None and value not in decl.choices:
        shown = ", ".join(_show(c) for c in decl.choices)
        hint = did_you_mean(str(value), [str(c) for c in decl.choices]) if \
            isinstance(value, str) else None
        raise ArgValueError(f"argument '{decl.name}' is {_show(value)}, not one of: {shown}",
                            hint=hint)
    return value


def _show(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    return str(value)


def from_text(decl: ArgDecl, text: str) -> Any:
    """Convert a command-line value to the argument's type, then check it.

    Raises:
        ArgValueError: the text is not a value of that type, or not one of the choices.
    """
    value: Any = text
    want = _WANT[decl.type]
    if decl.type == "int":
        if not re.fullmatch(r"[+-]?\d{1,30}", text.strip()):
            raise ArgValueError(f"argument '{decl.name}' is int: expected {want}, "
                                f"got {text!r}")
        value = int(text)
    elif decl.type == "float":
        try:
            if len(text) > 64:
                raise ValueError(text)
            value = float(text)
        except ValueError:
            raise ArgValueError(f"argument '{decl.name}' is float: expected {want}, "
                                f"got {text!r}") from None
        if not math.isfinite(value):
            raise ArgValueError(f"argument '{decl.name}' is float: expected {want}, "
                                f"got {text!r}")
    elif decl.type == "bool":
        lowered = text.strip().lower()
        if lowered not in ("true", "false"):
            raise ArgValueError(f"argument '{decl.name}' is bool: expected true or false, "
                                f"got {text!r}")
        value = lowered == "true"
    return check_value(decl, value)


def parse_assignments(items: Iterable[str]) -> dict[str, str]:
    """``["speed:=0.5", "robot:=r1"]`` → ``{"speed": "0.5", "robot": "r1"}``.

    Raises:
        ArgUsageError: an item without ``:=``, a bad name, a name given twice, or too many.
    """
    out: dict[str, str] = {}
    for item in items:
        name, sep, value = item.partition(":=")
        if not sep:
            raise ArgUsageError(f"{item!r} is not NAME:=VALUE")
        if not _IDENT.match(name):
            raise ArgUsageError(f"{name!r} is not an argument name (in {item!r})")
        if name in out:
            raise ArgUsageError(f"argument '{name}' given twice")
        if len(value) > MAX_ARG_CHARS:
            raise ArgUsageError(f"argument '{name}': a value longer than {MAX_ARG_CHARS} "
                                "characters")
        out[name] = value
        if len(out) > MAX_ARGS:
            raise ArgUsageError(f"more than {MAX_ARGS} arguments")
    return out


def check_given(decls: Mapping[str, ArgDecl], given: Mapping[str, str]) -> dict[str, Any]:
    """Convert command-line values against the declarations.

    Raises:
        ArgUsageError: an unknown name (with a did-you-mean) or a value that does not fit.
    """
    out: dict[str, Any] = {}
    for name, text in given.items():
        decl = decls.get(name)
        if decl is None:
            hint = did_you_mean(name, decls) or (
                "declared: " + ", ".join(decls) if decls else "the file declares no args")
            raise ArgUsageError(f"unknown argument '{name}'", hint=hint)
        try:
            out[name] = from_text(decl, text)
        except ArgValueError as exc:
            raise ArgUsageError(exc.message, hint=exc.hint) from None
    return out


def describe(decl: ArgDecl) -> dict[str, Any]:
    """A row for ``--show-args``: name, type, default (``None``: required), description."""
    return {"name": decl.name, "type": decl.type, "default": decl.default,
            "required": decl.required, "description": decl.description,
            "choices": list(decl.choices) if decl.choices is not None else None}


def declared_args(doc: Any) -> dict[str, ArgDecl]:
    """The argument declarations of a parsed file (malformed ones left out)."""
    if not isinstance(doc.data, dict):
        return {}
    return parse_decls(doc.data.get("args"), lambda *a, **k: None)


def arg_specs(expansion: Any) -> dict[str, ArgSpec]:
    """The top file's declarations (of an :class:`~sugarcoat.system.expand.Expansion`) as
    model nodes, with the values they had."""
    doc = expansion.doc
    return {name: ArgSpec(type=d.type, default=d.default, description=d.description,
                          choices=list(d.choices) if d.choices is not None else None,
                          value=expansion.values.get(name), loc=doc.key_loc(d.path))
            for name, d in expansion.decls.items()}


__all__ += ["check_given", "declared_args", "arg_specs"]
