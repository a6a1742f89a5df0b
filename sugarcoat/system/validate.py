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
from collections.abc import Callable, Iterator, Mapping
from pathlib import Path
from typing import Any

import jsonschema

from sugarcoat.errors import SystemFileError, short_repr
from sugarcoat.system.args import arg_specs
from sugarcoat.system.diagnostics import (
    ERROR,
    WARNING,
    Diagnostic,
    PathT,
    did_you_mean,
    format_path,
    has_errors,
)
from sugarcoat.system.expand import Expansion, expand_document
from sugarcoat.system.load import TOML_DATETIME, Document, Loc, load_document, parse_text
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
                 diagnostics: list[Diagnostic], file: str = "",
                 expansion: Expansion | None = None) -> None:
        self._model = model
        self.diagnostics = diagnostics
        self.file = file
        self.expansion = expansion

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
        self._error_prefixes: set[PathT] = set()  # every prefix of an error's path

    def has_errors_under(self, path: PathT) -> bool:
        """Whether an error was reported at ``path`` or below it."""
        return tuple(path) in self._error_prefixes

    def add(self, path: PathT, message: str, hint: str | None = None, *, stage: str,
            severity: str = ERROR, key: bool = False, loc: Loc | None = None) -> None:
        """Record a diagnostic at ``path`` (``key=True``: at its key, not its value)."""
        if severity == ERROR and stage not in ("parse", "schema") and \
                tuple(path) in self._error_paths:
            return  # one error per value: the earliest stage that finds it wins
        loc = loc or (self.doc.key_loc(path) if key else self.doc.loc(path))
        file = self.doc.file_of(path)
        ident = (file, loc.line, loc.col, message)
        if ident in self._seen:
            return
        self._seen.add(ident)
        if severity == ERROR:
            path = tuple(path)
            self._error_paths.add(path)
            self._error_prefixes.update(path[:i] for i in range(len(path) + 1))
        self.diags.append(Diagnostic(
            severity=severity, message=message, hint=hint, stage=stage, file=file,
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
        return f"the string {short_repr(value)}" if len(value) < 40 else "a string"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, dict):
        return "a map"
    return type(value).__name__


def _pattern_message(path: PathT, value: Any) -> tuple[str, str | None]:
    last = next((p for p in reversed(path) if isinstance(p, str)), "")
    if last == "name" and len(path) > 1:
        if isinstance(value, str) and value.startswith("~") and not value.startswith("~/"):
            return (f"{short_repr(value)} is not a valid ROS topic name ('~' must be "
                    f"followed by '/')", f"write {short_repr('~/' + value[1:].lstrip('/'))}"
                    " (private to the component) or a full name such as /driver/x")
        if isinstance(value, str) and value.endswith("/"):
            return (f"{short_repr(value)} is not a valid ROS topic name (a trailing '/')",
                    f"write {value.rstrip('/') or '/x'}")
        return f"{short_repr(value)} is not a valid ROS topic name", "e.g. /battery_level"
    if last == "action" or (path and isinstance(path[-1], int) and last == "do"):
        return (f"{short_repr(value)} is not an action name",
                "write component.method or an action name")
    if last == "namespace":
        if isinstance(value, str) and len(value) > 1 and value.endswith("/"):
            return (f"{short_repr(value)} is not a valid ROS namespace (it ends with '/')",
                    f"remove the trailing '/': write {short_repr(value.rstrip('/'))}")
        return f"{short_repr(value)} is not a valid ROS namespace", "e.g. /robot1"
    return (f"{short_repr(value)} is not an identifier",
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
            rep.error(path, f"unsupported version {short_repr(inst)}: this program reads "
                            f"version "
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
        rep.error(path, f"must be {sym} {err.validator_value}, got {short_repr(inst)}",
                  stage=st)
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
        rep.error(path, f"expected {short_repr(err.validator_value)}, got "
                        f"{short_repr(inst)}", stage=st)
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
    from sugarcoat.system.checks_limits import check_limits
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
    check_limits(doc.data, rep)
    base = Path(base_dir) if base_dir is not None else Path(doc.file).resolve().parent
    checker = Checker(doc, rep, registry or default_registry(), base)
    checker.run()
    model = None
    if not has_errors(rep.diags):
        model = functools.partial(build_model, doc, checker)
    return ValidationResult(model, rep.diags, doc.file)


def _finish(result: ValidationResult, parse_diags: list[Diagnostic],
            expansion: Expansion | None = None) -> ValidationResult:
    # one error per value: a later stage does not report again a TOML date parsing refused
    refused = {d.path for d in parse_diags if d.severity == ERROR and d.path
               and d.message.startswith(TOML_DATETIME)}
    later = [d for d in result.diagnostics if d.path not in refused]
    diags = sorted([*parse_diags, *later], key=Diagnostic.sort_key)
    model = result._model if not has_errors(diags) else None
    if model is not None and expansion is not None and expansion.decls:
        model = functools.partial(_with_args, model, expansion)
    return ValidationResult(model, diags, result.file, expansion)


def _with_args(build: Callable[[], SystemFile], expansion: Expansion) -> SystemFile:
    model = build()
    model.args = arg_specs(expansion)
    return model


def _expanded(doc: Document, args: Mapping[str, str] | None, real: str | os.PathLike[str],
              env: Mapping[str, str] | None, registry: Registry | None,
              base_dir: str | os.PathLike[str] | None,
              parse_diags: list[Diagnostic]) -> ValidationResult:
    """Expand (args, substitutions, includes), then every later stage."""
    expansion = expand_document(doc, args, real_path=real, env=env)
    diags = [*parse_diags, *expansion.diagnostics]
    if has_errors(expansion.diagnostics):
        return ValidationResult(None, sorted(diags, key=Diagnostic.sort_key), doc.file,
                                expansion)
    return _finish(validate_document(expansion.doc, registry, base_dir), diags, expansion)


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
                  base_dir: str | os.PathLike[str] | None = None,
                  args: Mapping[str, str] | None = None,
                  env: Mapping[str, str] | None = None) -> ValidationResult:
    """Validate system-file text (``fmt`` is ``yaml`` or ``toml``).

    ``args`` and ``env`` are as for :func:`validate_file`; includes and ``$(dirname)``
    are relative to ``base_dir`` (default: the working directory).
    """
    with _no_gc():
        doc, diags = parse_text(text, file, fmt)
        if doc is None:
            return ValidationResult(None, diags, file)
        base = base_dir or os.getcwd()
        return _expanded(doc, args, Path(base) / Path(file).name, env, registry, base, diags)


def validate_file(path: str | os.PathLike[str], registry: Registry | None = None,
                  args: Mapping[str, str] | None = None,
                  env: Mapping[str, str] | None = None) -> ValidationResult:
    """Validate a system file.

    Args:
        path: a ``.yaml``/``.yml`` or ``.toml`` file.
        registry: where component types and actions come from (default: installed).
        args: argument values as given on the command line (``NAME`` → text).
        env: the environment ``$(env NAME)`` reads (default: ``os.environ``).

    Returns:
        The model (``None`` when invalid), every diagnostic, and the expansion.

    Raises:
        UnreadableFileError: the file is missing, a directory or unreadable (usage error).
        ArgUsageError: an argument in ``args`` is not declared or its value does not fit.
    """
    with _no_gc():
        doc, diags = load_document(path)
        if doc is None:
            return ValidationResult(None, diags, str(path))
        return _expanded(doc, args, path, env, registry, Path(path).resolve().parent, diags)


def load_system(path: str | os.PathLike[str], registry: Registry | None = None,
                args: Mapping[str, str] | None = None) -> SystemFile:
    """Validate a system file and return its model.

    Raises:
        SystemFileError: the file is invalid; ``.diagnostics`` lists every problem.
        UnreadableFileError: the file cannot be read.
        ArgUsageError: a bad argument in ``args``.
    """
    result = validate_file(path, registry, args)
    if result.model is None:
        errors = result.errors
        first = errors[0].to_text() if errors else "invalid system file"
        raise SystemFileError(f"{path}: {len(errors)} error(s); first: {first}",
                              path=str(path), diagnostics=result.diagnostics)
    return result.model
