"""Validation of system files, in stages, collecting every diagnostic.

Stages (dora-rs style; a stage runs on whatever the previous ones left usable):
``parse`` → ``schema`` (JSON Schema, errors made human and mapped to line:col) →
``references`` (topics, components, actions, depends_on, entry points) → ``config``
(component configs against their config classes) → ``types`` (message types, field paths
and literals; publishers and subscribers of a topic agree on its type) → ``graph``
(depends_on cycles, unread outputs and unpublished inputs as warnings).

Nothing here imports rclpy, calls ``rclpy.init`` or creates a node; loading a component
class imports its module (and so rclpy) but does not start ROS.
"""

from __future__ import annotations

import contextlib
import functools
import gc
import os
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import jsonschema

from sugarcoat.errors import SystemFileError
from sugarcoat.system.diagnostics import (
    ERROR,
    WARNING,
    Diagnostic,
    PathT,
    did_you_mean,
    format_path,
    has_errors,
)
from sugarcoat.system.load import Document, Loc, load_document, parse_text
from sugarcoat.system.model import SUPPORTED_VERSIONS, SystemFile
from sugarcoat.system.registry import Registry, default_registry

__all__ = [
    "ValidationResult",
    "Reporter",
    "validate_file",
    "validate_text",
    "validate_document",
    "load_system",
    "schema_validator",
]


class ValidationResult:
    """The outcome of validating one file.

    Attributes:
        model: the typed model, when the file has no error (warnings allowed); built on
            first access.
        diagnostics: every finding, in file order.
        file: the file name.
    """

    def __init__(self, model: SystemFile | Callable[[], SystemFile] | None,
                 diagnostics: list[Diagnostic], file: str = "") -> None:
        self._model = model
        self.diagnostics = diagnostics
        self.file = file

    @property
    def model(self) -> SystemFile | None:
        """The model (``None`` when the file has an error)."""
        if callable(self._model) and not isinstance(self._model, SystemFile):
            self._model = self._model()
        return self._model

    def __repr__(self) -> str:
        return (f"ValidationResult(file={self.file!r}, errors={len(self.errors)}, "
                f"warnings={len(self.warnings)})")

    @property
    def errors(self) -> list[Diagnostic]:
        """The errors only."""
        return [d for d in self.diagnostics if d.severity == ERROR]

    @property
    def warnings(self) -> list[Diagnostic]:
        """The warnings only."""
        return [d for d in self.diagnostics if d.severity == WARNING]

    def ok(self, strict: bool = False) -> bool:
        """No error (and, with ``strict``, no warning)."""
        return not has_errors(self.diagnostics, strict)


class Reporter:
    """Collects diagnostics for one document, placing each at its value's line:col."""

    def __init__(self, doc: Document) -> None:
        self.doc = doc
        self.diags: list[Diagnostic] = []
        self._seen: set[tuple[Any, ...]] = set()
        self._error_paths: set[PathT] = set()

    def has_errors_under(self, path: PathT) -> bool:
        """Whether an error was reported at ``path`` or below it."""
        n = len(path)
        return any(p[:n] == tuple(path) for p in self._error_paths)

    def add(self, path: PathT, message: str, hint: str | None = None, *, stage: str,
            severity: str = ERROR, key: bool = False, loc: Loc | None = None) -> None:
        """Record a diagnostic at ``path`` (``key=True``: at its key, not its value)."""
        if severity == ERROR and stage not in ("parse", "schema") and \
                tuple(path) in self._error_paths:
            return  # one error per value: the earliest stage that finds it wins
        loc = loc or (self.doc.key_loc(path) if key else self.doc.loc(path))
        ident = (loc.line, loc.col, message)
        if ident in self._seen:
            return
        self._seen.add(ident)
        if severity == ERROR:
            self._error_paths.add(tuple(path))
        self.diags.append(Diagnostic(
            severity=severity, message=message, hint=hint, stage=stage, file=self.doc.file,
            path=format_path(path),
            line=loc.line, col=loc.col))

    def error(self, path: PathT, message: str, hint: str | None = None, *, stage: str,
              **kw: Any) -> None:
        """Record an error."""
        self.add(path, message, hint, stage=stage, **kw)

    def warn(self, path: PathT, message: str, hint: str | None = None, *, stage: str,
             **kw: Any) -> None:
        """Record a warning."""
        self.add(path, message, hint, stage=stage, severity=WARNING, **kw)


def schema_validator() -> jsonschema.Draft202012Validator:
    """The one validator instance, built once from the generated schema.

    It validates against :func:`sugarcoat.system.fastschema.fast_schema`, the same
    constraints as the committed schema in a faster form (a test checks they agree).
    """
    from sugarcoat.system.fastschema import fast_validator

    return fast_validator()


_JSON_TYPES = {"object": "a map", "array": "a list", "string": "a string",
               "integer": "an integer", "number": "a number", "boolean": "true or false",
               "null": "null"}


def _got(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, int):
        return "an integer"
    if isinstance(value, float):
        return "a number"
    if isinstance(value, str):
        return f"the string {value!r}" if len(value) < 40 else "a string"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, dict):
        return "a map"
    return type(value).__name__


def _pattern_message(path: PathT, value: Any) -> tuple[str, str | None]:
    last = next((p for p in reversed(path) if isinstance(p, str)), "")
    if last == "name" and len(path) > 1:
        return f"{value!r} is not a valid ROS topic name", "e.g. /battery_level"
    if last == "action" or (path and isinstance(path[-1], int) and last == "do"):
        return f"{value!r} is not an action name", "write component.method or an action name"
    if last == "namespace":
        return f"{value!r} is not a valid ROS namespace", "e.g. /robot1"
    return (f"{value!r} is not an identifier",
            "identifiers start with a letter, then letters, digits or _")


def _schema_stage(rep: Reporter, data: Any) -> None:
    """Run the JSON Schema and translate its errors."""
    for err in schema_validator().iter_errors(data):
        _schema_error(rep, err)


def _schema_error(rep: Reporter, err: jsonschema.ValidationError) -> None:
    path: PathT = tuple(err.absolute_path)
    v = err.validator
    inst = err.instance
    st = "schema"
    if "propertyNames" in err.absolute_schema_path:
        msg, hint = _pattern_message((), inst)
        rep.error(path + (inst,), f"{msg}: {'a key must be an identifier'}", hint, stage=st,
                  key=True)
    elif v == "additionalProperties":
        allowed = sorted((err.schema.get("properties") or {}).keys())
        for extra in sorted(set(inst) - set(allowed)) if isinstance(inst, dict) else []:
            hint = did_you_mean(extra, allowed) or (
                "allowed keys: " + ", ".join(allowed) if allowed else None)
            rep.error(path + (extra,), f"unknown key '{extra}'", hint, stage=st, key=True)
    elif v == "required":
        for name in err.validator_value:
            if isinstance(inst, dict) and name not in inst:
                rep.error(path, f"missing required key '{name}'", stage=st)
    elif v == "type" and "all" in (err.schema.get("properties") or {}):
        rep.error(path, f"expected a condition (a string like 'battery.data < 20', or a map "
                        f"such as {{all: [...]}}), got {_got(inst)}", stage=st)
    elif v == "type" and "action" in (err.schema.get("properties") or {}):
        rep.error(path, f"expected an action ('component.method' or a map with 'action'), "
                        f"got {_got(inst)}", stage=st)
    elif v == "type":
        want = err.validator_value
        wants = [want] if isinstance(want, str) else list(want)
        text = " or ".join(_JSON_TYPES.get(w, w) for w in wants)
        rep.error(path, f"expected {text}, got {_got(inst)}", stage=st)
    elif v == "enum":
        options = list(err.validator_value)
        if path == ("version",):
            rep.error(path, f"unsupported version {inst!r}: this program reads version "
                            f"{', '.join(map(str, SUPPORTED_VERSIONS))}",
                      "write version: 1", stage=st)
            return
        hint = did_you_mean(str(inst), [str(o) for o in options]) if isinstance(inst, str) \
            else None
        rep.error(path, f"{_got(inst)} is not one of: {', '.join(map(str, options))}", hint,
                  stage=st)
    elif v == "pattern":
        msg, hint = _pattern_message(path, inst)
        rep.error(path, msg, hint, stage=st)
    elif v in ("minimum", "exclusiveMinimum", "maximum", "exclusiveMaximum"):
        sym = {"minimum": ">=", "exclusiveMinimum": ">", "maximum": "<=",
               "exclusiveMaximum": "<"}[v]
        rep.error(path, f"must be {sym} {err.validator_value}, got {inst!r}", stage=st)
    elif v == "minItems":
        rep.error(path, "must not be empty (give at least one item)", stage=st)
    elif v == "minProperties":
        what = "at least one component" if path == ("components",) else "at least one key"
        rep.error(path, f"must not be empty: give {what}", stage=st)
    elif v == "minLength":
        rep.error(path, "must not be an empty string", stage=st)
    elif v == "uniqueItems":
        rep.error(path, "has duplicate items", stage=st)
    elif v == "const":
        rep.error(path, f"expected {err.validator_value!r}, got {inst!r}", stage=st)
    else:
        rep.error(path, err.message, stage=st)


def validate_document(doc: Document, registry: Registry | None = None,
                      base_dir: str | os.PathLike[str] | None = None) -> ValidationResult:
    """Run every stage after parsing on a parsed document.

    Args:
        doc: the parsed document.
        registry: where component types and actions come from (default: installed).
        base_dir: the directory ``config_file`` paths are relative to.
    """
    from sugarcoat.system.checks import Checker
    from sugarcoat.system.fill import build_model

    rep = Reporter(doc)
    if doc.data is None:
        rep.error((), "the file is empty", "a system file needs version, name and "
                                             "components", stage="schema")
        return ValidationResult(None, rep.diags, doc.file)
    if not isinstance(doc.data, dict):
        rep.error((), f"expected a map at the top level, got {_got(doc.data)}", stage="schema")
        return ValidationResult(None, rep.diags, doc.file)
    _schema_stage(rep, doc.data)
    base = Path(base_dir) if base_dir is not None else Path(doc.file).resolve().parent
    checker = Checker(doc, rep, registry or default_registry(), base)
    checker.run()
    model = None
    if not has_errors(rep.diags):
        model = functools.partial(build_model, doc, checker)
    return ValidationResult(model, rep.diags, doc.file)


def _finish(result: ValidationResult, parse_diags: list[Diagnostic]) -> ValidationResult:
    diags = sorted([*parse_diags, *result.diagnostics], key=Diagnostic.sort_key)
    model = result._model if not has_errors(diags) else None
    return ValidationResult(model, diags, result.file)


@contextlib.contextmanager
def _no_gc() -> Iterator[None]:
    """Pause the cyclic GC while building many small objects (a big file: ~20% faster)."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


def validate_text(text: str, file: str = "<string>", fmt: str = "yaml",
                  registry: Registry | None = None,
                  base_dir: str | os.PathLike[str] | None = None) -> ValidationResult:
    """Validate system-file text (``fmt`` is ``yaml`` or ``toml``)."""
    with _no_gc():
        doc, diags = parse_text(text, file, fmt)
        if doc is None:
            return ValidationResult(None, diags, file)
        return _finish(validate_document(doc, registry, base_dir or os.getcwd()), diags)


def validate_file(path: str | os.PathLike[str], registry: Registry | None = None
                  ) -> ValidationResult:
    """Validate a system file.

    Args:
        path: a ``.yaml``/``.yml`` or ``.toml`` file.
        registry: where component types and actions come from (default: installed).

    Returns:
        The model (``None`` when invalid) and every diagnostic.

    Raises:
        UnreadableFileError: the file is missing, a directory or unreadable (usage error).
    """
    with _no_gc():
        doc, diags = load_document(path)
        if doc is None:
            return ValidationResult(None, diags, str(path))
        return _finish(validate_document(doc, registry, Path(path).resolve().parent), diags)


def load_system(path: str | os.PathLike[str], registry: Registry | None = None) -> SystemFile:
    """Validate a system file and return its model.

    Raises:
        SystemFileError: the file is invalid; ``.diagnostics`` lists every problem.
        UnreadableFileError: the file cannot be read.
    """
    result = validate_file(path, registry)
    if result.model is None:
        errors = result.errors
        first = errors[0].to_text() if errors else "invalid system file"
        raise SystemFileError(f"{path}: {len(errors)} error(s); first: {first}",
                              path=str(path), diagnostics=result.diagnostics)
    return result.model
