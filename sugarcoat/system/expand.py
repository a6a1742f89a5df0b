"""Expansion: arguments, substitutions and includes → one flat document (stage ``expand``).

It runs between parsing and the schema. For the file and, recursively, each file it
includes: read the ``args`` declarations, resolve their values (given on the command line,
by the including file, or their defaults), substitute ``$(var)``, ``$(env)``,
``$(dirname)`` in every string value, then merge each ``include`` (its own path, args and
namespace; qualified by :mod:`sugarcoat.system.qualify`). The result is a
:class:`~sugarcoat.system.load.Document` without ``args``/``include`` whose positions
still point into the file each value was written in (``Document.files``), so every later
stage reports an included file's own path, line and column.

Bounds (see SECURITY.md): include depth :data:`MAX_INCLUDE_DEPTH`, include instances
:data:`MAX_INCLUDES`, values walked :data:`MAX_VALUES`, substituted characters
:data:`MAX_SUBSTITUTED_CHARS` (one string: ``substitute.MAX_RESULT_CHARS``).
"""

from __future__ import annotations

import os
import re
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import attrs

from sugarcoat.system.args import (
    ArgDecl,
    ArgValueError,
    check_given,
    check_value,
    parse_decls,
)
from sugarcoat.system.diagnostics import (
    ERROR,
    WARNING,
    Diagnostic,
    PathT,
    did_you_mean,
    format_path,
)
from sugarcoat.system.load import Document, UnreadableFileError, load_document
from sugarcoat.system.model import IDENT, SUPPORTED_VERSIONS
from sugarcoat.system.qualify import SECTIONS, absolute_paths, qualify_section_item, rename_path
from sugarcoat.system.substitute import (
    Piece,
    SubstitutionError,
    any_substitution,
    has_substitution,
    substitute,
)

__all__ = [
    "MAX_INCLUDE_DEPTH",
    "MAX_INCLUDES",
    "MAX_VALUES",
    "MAX_SUBSTITUTED_CHARS",
    "Expansion",
    "expand_document",
]

MAX_INCLUDE_DEPTH = 8
MAX_INCLUDES = 64
MAX_VALUES = 1_000_000
MAX_SUBSTITUTED_CHARS = 16 * 1024 * 1024
STAGE = "expand"
_TOP_KEYS = ("version", "name", "launch", "args", "include", *SECTIONS)
_INCLUDE_KEYS = ("file", "namespace", "args")
_BAD = object()


@attrs.define
class Expansion:
    """The outcome of expanding one system file.

    Attributes:
        doc: the flat document (``None`` when the input was not a map: nothing to expand).
        decls: the top file's argument declarations.
        values: the top file's argument values (given or defaults).
        files: every file included, as reported in diagnostics, in order.
        diagnostics: every problem found while expanding.
    """

    doc: Document
    decls: dict[str, ArgDecl]
    values: dict[str, Any]
    files: list[str]
    diagnostics: list[Diagnostic]


@attrs.define
class _View:
    data: dict[str, Any]
    locs: dict[PathT, Any]
    key_locs: dict[PathT, Any]
    files: dict[PathT, str]
    shifts: dict[PathT, list[Any]]


class _TooMuch(Exception):
    pass


class _Silent(Exception):
    """A substitution of an argument whose own problem was already reported."""


class _Expander:
    def __init__(self, env: Mapping[str, str], loader: Callable[[str], Any]) -> None:
        self.env = env
        self.loader = loader
        self.diags: list[Diagnostic] = []
        self.cache: dict[str, tuple[Document | None, list[Diagnostic]]] = {}
        self.instances = 0
        self.values_walked = 0
        self.chars = 0
        self.files: list[str] = []

    # ------------------------------------------------------------------ reporting
    def report(self, doc: Document, path: PathT, message: str, hint: str | None = None, *,
               key: bool = False, offset: int = -1, severity: str = ERROR) -> None:
        loc = doc.key_loc(path) if key else (
            doc.string_loc(path, offset) if offset >= 0 else doc.loc(path))
        self.diags.append(Diagnostic(severity=severity, message=message, hint=hint,
                                     path=format_path(path), line=loc.line, col=loc.col,
                                     file=doc.file, stage=STAGE))

    # ------------------------------------------------------------------ one file
    def expand(self, doc: Document, decls: dict[str, ArgDecl], values: dict[str, Any],
               chain: tuple[str, ...], top: bool) -> _View:
        data: dict[str, Any] = doc.data
        base = Path(chain[-1]).parent
        shifts: dict[PathT, list[Any]] = {}
        out: dict[str, Any] = {}
        for key, value in data.items():
            if key == "args":
                continue
            out[key] = self.walk(doc, value, (key,), values, decls, base, shifts)
        view = _View(out, dict(doc.locs), dict(doc.key_locs), {}, shifts)
        if not top:
            absolute_paths(out, base)
        if "include" in out:
            self.includes(doc, view, out.pop("include"), chain)
        return view

    def resolve_args(self, doc: Document, decls: dict[str, ArgDecl], given: dict[str, Any],
                     missing: Callable[[ArgDecl], None], base: Path) -> dict[str, Any]:
        values: dict[str, Any] = {}
        busy: list[str] = []

        def value_of(name: str) -> Any:
            if name in values:
                return values[name]
            decl = decls[name]
            if name in given:
                values[name] = given[name]
                return values[name]
            if decl.default is None:
                values[name] = _BAD
                missing(decl)
                return _BAD
            if name in busy:
                cycle = " → ".join([*busy[busy.index(name):], name])
                raise SubstitutionError(f"argument defaults refer to each other: {cycle}")
            busy.append(name)
            dpath = decl.path + ("default",)
            try:
                value = decl.default
                if isinstance(value, str) and has_substitution(value):
                    value = self.sub(doc, value, dpath, value_of, decls, base, {})
                values[name] = check_value(decl, value)
            except ArgValueError as exc:
                self.report(doc, dpath, exc.message, exc.hint)
                values[name] = _BAD
            except _Silent:
                values[name] = _BAD
            finally:
                busy.pop()
            return values[name]

        for name in decls:
            try:
                value_of(name)
            except SubstitutionError as exc:
                self.report(doc, decls[name].path + ("default",), exc.message, exc.hint)
                values[name] = _BAD
        return values

    def sub(self, doc: Document, text: str, path: PathT, values: Any,
            decls: dict[str, ArgDecl], base: Path, shifts: dict[PathT, list[Any]]) -> Any:
        """Substitute one string; errors are reported at their column (then ``_Silent``)."""

        def resolve(piece: Piece) -> Any:
            if piece.kind == "dirname":
                return str(base)
            if piece.kind == "env":
                found = self.env.get(piece.name)
                if found is None:
                    if piece.default is None:
                        raise SubstitutionError(
                            f"environment variable '{piece.name}' is not set",
                            offset=piece.start, hint=f"set it, or give a default: "
                            f"$(env {piece.name} DEFAULT)")
                    return piece.default
                return found
            if piece.name not in decls:
                raise SubstitutionError(
                    f"undeclared argument '{piece.name}'", offset=piece.start,
                    hint=did_you_mean(piece.name, decls) or f"declare it under args: "
                    f"{{{piece.name}: {{type: str, default: ...}}}}")
            value = values(piece.name) if callable(values) else values[piece.name]
            if value is _BAD:
                raise _Silent()
            return value

        try:
            value, segs = substitute(text, resolve)
        except SubstitutionError as exc:
            self.report(doc, path, exc.message, exc.hint, offset=exc.offset)
            raise _Silent() from None
        if isinstance(value, str):
            self.chars += len(value)
            if self.chars > MAX_SUBSTITUTED_CHARS:
                raise _TooMuch(f"substitutions produce more than {MAX_SUBSTITUTED_CHARS} "
                               "characters")
        if segs:
            shifts[tuple(path)] = [segs]
        return value

    def walk(self, doc: Document, value: Any, path: PathT, values: dict[str, Any],
             decls: dict[str, ArgDecl], base: Path, shifts: dict[PathT, list[Any]]) -> Any:
        self.values_walked += 1
        if self.values_walked > MAX_VALUES:
            raise _TooMuch(f"more than {MAX_VALUES} values in the expanded system")
        if isinstance(value, str):
            if not has_substitution(value):
                return value
            try:
                return self.sub(doc, value, path, values, decls, base, shifts)
            except _Silent:
                return value
        if isinstance(value, dict):
            return {k: self.walk(doc, v, path + (k,), values, decls, base, shifts)
                    for k, v in value.items()}
        if isinstance(value, list):
            return [self.walk(doc, v, path + (i,), values, decls, base, shifts)
                    for i, v in enumerate(value)]
        return value

    # ------------------------------------------------------------------ includes
    def includes(self, doc: Document, view: _View, includes: Any, chain: tuple[str, ...]
                 ) -> None:
        if not isinstance(includes, list):
            self.report(doc, ("include",), "expected a list of {file, namespace, args}")
            return
        for i, entry in enumerate(includes):
            path: PathT = ("include", i)
            if not isinstance(entry, dict):
                self.report(doc, path, "expected a map {file, namespace, args}",
                            "e.g. {file: sensor.yaml, namespace: front}")
                continue
            bad = False
            for key in entry:
                if key not in _INCLUDE_KEYS:
                    self.report(doc, path + (key,), f"unknown key '{key}'",
                                did_you_mean(str(key), _INCLUDE_KEYS)
                                or "allowed keys: file, namespace, args", key=True)
                    bad = True
            file, ns, args = entry.get("file"), entry.get("namespace"), entry.get("args", {})
            if not isinstance(file, str) or not file:
                self.report(doc, path + (("file",) if "file" in entry else ()),
                            "an include needs 'file': a system file path" if "file" not in
                            entry else "expected a file path (a string)")
                continue
            if ns is not None and not (isinstance(ns, str) and _is_ident(ns)):
                self.report(doc, path + ("namespace",), f"{ns!r} is not a namespace: an "
                            "identifier (letters, digits, _)", "e.g. namespace: front")
                continue
            if not isinstance(args, dict):
                self.report(doc, path + ("args",), "expected a map of argument values")
                continue
            if not bad:
                self.include(doc, view, path, file, ns, args, chain)

    def include(self, doc: Document, view: _View, path: PathT, file: str, ns: str | None,
                args: dict[str, Any], chain: tuple[str, ...]) -> None:
        real = str((Path(chain[-1]).parent / file).resolve())
        shown = file if os.path.isabs(file) else os.path.normpath(
            os.path.join(os.path.dirname(doc.file), file))
        fpath = path + ("file",)
        if real in chain:
            names = [os.path.basename(c) for c in chain[chain.index(real):]]
            self.report(doc, fpath, "include cycle: " + " → ".join([*names,
                                                                     os.path.basename(real)]),
                        "a file cannot include itself, directly or through others")
            return
        if len(chain) > MAX_INCLUDE_DEPTH:
            self.report(doc, fpath, f"includes nested deeper than {MAX_INCLUDE_DEPTH} levels")
            return
        self.instances += 1
        if self.instances > MAX_INCLUDES:
            raise _TooMuch(f"more than {MAX_INCLUDES} includes in one system")
        if real not in self.cache:
            if not os.path.exists(real):
                self.report(doc, fpath, f"cannot include {file}: no such file",
                            "paths are relative to the including file")
                return
            try:
                child, pdiags = self.loader(real)
            except UnreadableFileError as exc:
                self.report(doc, fpath, f"cannot include {file}: {exc.message}",
                            "paths are relative to the including file")
                return
            if child is not None:
                child.file = shown
            self.cache[real] = (child, [attrs.evolve(d, file=shown) for d in pdiags])
            self.diags.extend(self.cache[real][1])
            self.files.append(shown)
        child, _ = self.cache[real]
        if child is None:
            return
        if not isinstance(child.data, dict):
            self.report(doc, fpath, f"{file} is not a system file (expected a map)")
            return
        if not self.check_child(child):
            return
        decls = self.decls(child)
        given = self.given(doc, path, decls, args, file)
        if given is None:
            return

        def missing(decl: ArgDecl) -> None:
            loc = child.key_loc(decl.path)
            self.report(doc, path, f"required argument '{decl.name}' of {file} not given",
                        f"declared at {shown}:{loc.line}; pass it in args: "
                        f"{{{decl.name}: ...}}")

        values = self.resolve_args(child, decls, given, missing, Path(real).parent)
        sub = self.expand(child, decls, values, (*chain, real), top=False)
        self.merge(doc, view, sub, ns, shown, child)

    def check_child(self, child: Document) -> bool:
        data = child.data
        ok = True
        for key in data:
            if key not in _TOP_KEYS:
                self.report(child, (key,), f"unknown key '{key}'",
                            did_you_mean(str(key), _TOP_KEYS), key=True)
                ok = False
        if data.get("version") not in SUPPORTED_VERSIONS:
            got = data.get("version")
            self.report(child, ("version",) if "version" in data else (),
                        f"unsupported version {got!r}" if "version" in data else
                        "missing required key 'version'", "write version: 1")
            ok = False
        if "launch" in data:
            self.report(child, ("launch",), "launch settings of an included file are "
                        "ignored", "the top file's launch section applies", key=True,
                        severity=WARNING)
        return ok

    def decls(self, doc: Document) -> dict[str, ArgDecl]:
        if "args" in doc.data and doc.data["args"] is None:
            self.report(doc, ("args",), "expected a map of argument name to declaration, "
                        "got null", "remove 'args:' or declare an argument under it")
            return {}
        return parse_decls(doc.data.get("args"), lambda path, msg, hint=None, key=False:
                           self.report(doc, path, msg, hint, key=key))

    def given(self, doc: Document, path: PathT, decls: dict[str, ArgDecl],
              args: dict[str, Any], shown: str) -> dict[str, Any] | None:
        out: dict[str, Any] = {}
        ok = True
        for name, value in args.items():
            apath = path + ("args", name)
            decl = decls.get(name)
            if decl is None:
                self.report(doc, apath, f"{shown} declares no argument '{name}'",
                            did_you_mean(str(name), decls) or (
                                "it declares: " + ", ".join(decls) if decls
                                else "it declares no args"), key=True)
                ok = False
                continue
            try:
                out[name] = check_value(decl, value)
            except ArgValueError as exc:
                self.report(doc, apath, exc.message, exc.hint)
                ok = False
        return out if ok else None

    def merge(self, doc: Document, view: _View, sub: _View, ns: str | None, shown: str,
              child: Document) -> None:
        groups: dict[PathT, list[tuple[int, PathT, Any]]] = {}
        for n, src in enumerate((sub.locs, sub.key_locs, sub.shifts, sub.files)):
            for p, v in src.items():
                if len(p) >= 2 and p[0] in SECTIONS:
                    groups.setdefault(p[:2], []).append((n, p, v))
        dsts = (view.locs, view.key_locs, view.shifts, view.files)
        for section in SECTIONS:
            items = sub.data.get(section)
            if items is None:
                continue
            if not isinstance(items, dict):
                self.report(child, (section,), f"expected a map of {section}")
                continue
            target = view.data.setdefault(section, {})
            if not isinstance(target, dict):
                continue
            for key, value in items.items():
                old = (section, key)
                new_key = key if ns is None else rename_path(ns, old)[1]  # type: ignore[index]
                if new_key in target:
                    self.collision(doc, view, section, new_key, child, sub, old)
                    continue
                for n, p, v in groups.get(old, ()):
                    dsts[n][(section, new_key, *p[2:])] = v
                view.files.setdefault((section, new_key), sub.files.get(old, shown))
                if ns is not None:
                    new_key, value = qualify_section_item(ns, section, key, value,
                                                          view.shifts)
                target[new_key] = value

    def collision(self, doc: Document, view: _View, section: str, key: str,
                  child: Document, sub: _View, old: PathT) -> None:
        first = view.key_locs.get((section, key)) or view.locs.get((section, key))
        where = ""
        if first is not None:
            loc = Document("", "yaml", None, {(): first}).loc(())
            where = f"; the first is at {view.files.get((section, key), doc.file)}:{loc.line}"
        holder = Document(sub.files.get(old, child.file), child.fmt, None, sub.locs,
                          sub.key_locs)
        self.report(holder, old, f"{section[:-1]} '{key}' is defined twice after "
                    "qualification", f"rename one, or include under another "
                    f"namespace{where}", key=True)


def _is_ident(text: str) -> bool:
    return re.fullmatch(IDENT, text) is not None


def expand_document(doc: Document, args: Mapping[str, str] | None = None, *,
                    real_path: str | os.PathLike[str] | None = None,
                    env: Mapping[str, str] | None = None,
                    loader: Callable[[str], Any] = load_document) -> Expansion:
    """Expand a parsed system file.

    Args:
        doc: the parsed top file.
        args: command-line values (``NAME`` → text, converted to each argument's type).
        real_path: where the file is (``$(dirname)``, relative includes); default
            ``doc.file``.
        env: the environment of ``$(env)`` (default: ``os.environ``).
        loader: reads an included file (default: :func:`load_document`).

    Returns:
        The expansion (``doc`` is the input itself when there is nothing to expand).

    Raises:
        ArgUsageError: a command-line argument is unknown or its value does not fit.
    """
    exp = _Expander(os.environ if env is None else env, loader)
    if not isinstance(doc.data, dict):
        if args:
            check_given({}, args)
        return Expansion(doc, {}, {}, [], [])
    decls = exp.decls(doc)
    given = check_given(decls, dict(args or {}))
    real = str(Path(real_path if real_path is not None else doc.file).resolve())

    def missing(decl: ArgDecl) -> None:
        exp.report(doc, decl.path, f"required argument '{decl.name}' not given",
                   f"pass {decl.name}:=VALUE on the command line", key=True)

    if "args" not in doc.data and "include" not in doc.data and not any_substitution(doc.data):
        return Expansion(doc, decls, {}, [], exp.diags)
    values: dict[str, Any] = {}
    try:
        values = exp.resolve_args(doc, decls, given, missing, Path(real).parent)
        view = exp.expand(doc, decls, values, (real,), top=True)
    except _TooMuch as exc:
        exp.report(doc, (), str(exc), "includes and substitutions are bounded; see "
                                       "SECURITY.md")
        return Expansion(doc, decls, {}, exp.files, _unique(exp.diags))
    values = {n: v for n, v in values.items() if v is not _BAD}
    out = Document(doc.file, doc.fmt, view.data, view.locs, view.key_locs, view.files,
                   view.shifts)
    return Expansion(out, decls, values, exp.files, _unique(exp.diags))


def _unique(diags: list[Diagnostic]) -> list[Diagnostic]:
    seen: set[tuple[Any, ...]] = set()
    out = []
    for d in diags:
        ident = (d.file, d.line, d.col, d.message)
        if ident not in seen:
            seen.add(ident)
            out.append(d)
    return out
