"""Reading system files: YAML and TOML to plain data, keeping the line:col of every value.

YAML is composed to nodes with PyYAML's safe loader (no arbitrary tags, nothing is ever
constructed but plain scalars, maps and lists) and walked with limits on depth and node
count, so alias bombs and deep nesting end in a diagnostic, not a hang or a traceback.
TOML is parsed by :mod:`tomllib`; as it keeps no positions, :mod:`sugarcoat.system.tomlpos`
scans the text for them.
"""

from __future__ import annotations

import datetime
import os
import re
import sys
import tomllib
from typing import Any

import attrs
import yaml

from sugarcoat.config.files import (
    MAX_DEPTH,
    MAX_FILE_BYTES,
    MAX_NODES,
    FileRefusedError,
    YamlTooBigError,
    count_yaml_events,
    read_regular_file,
)
from sugarcoat.errors import SystemFileError
from sugarcoat.system.diagnostics import Diagnostic, PathT, format_path
from sugarcoat.system.tomlpos import Loc, TomlTooDeep, scan_toml

__all__ = [
    "Document",
    "Loc",
    "UnreadableFileError",
    "MAX_FILE_BYTES",
    "MAX_NODES",
    "MAX_DEPTH",
    "load_document",
    "parse_text",
    "format_of",
    "TOML_DATETIME",
]


_LOADER: type = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
_YAML_SCALARS = {
    "tag:yaml.org,2002:str",
    "tag:yaml.org,2002:int",
    "tag:yaml.org,2002:float",
    "tag:yaml.org,2002:bool",
    "tag:yaml.org,2002:null",
}
_STR = "tag:yaml.org,2002:str"
_QUOTES = ("'", '"', "|", ">")
_MAP = "tag:yaml.org,2002:map"
_SEQ = "tag:yaml.org,2002:seq"
_MERGE = "tag:yaml.org,2002:merge"
_TOML_AT = re.compile(r"\s*\(at line (\d+), column (\d+)\)\s*$")
#: the message of a TOML date or time value (refused)
TOML_DATETIME = "TOML dates and times are not supported"
_MAX_INT_DIGITS = sys.get_int_max_str_digits() or 4300
_TOML_END = re.compile(r"\s*\(at end of document\)\s*$")


class UnreadableFileError(SystemFileError):
    """The file cannot be read at all (missing, a directory, no permission): a usage error."""


@attrs.define
class Document:
    """A parsed system file: its data and where every value came from.

    Attributes:
        file: the file name used in diagnostics.
        fmt: ``"yaml"`` or ``"toml"``.
        data: the plain data (dicts, lists, scalars).
        locs: key path → position of the value (a :class:`Loc`, or for YAML the node,
            converted on demand by :meth:`loc`).
        key_locs: key path → position of the key naming the value (same forms).
        files: key path → the file its value was written in, for values merged from an
            included file (the longest prefix of a path wins; absent: ``file``).
        shifts: key path of a rewritten string (substitutions, qualified names) → its
            offset maps, oldest first (see :func:`sugarcoat.system.substitute.map_back`).
    """

    file: str
    fmt: str
    data: Any
    locs: dict[PathT, Any] = attrs.field(factory=dict)
    key_locs: dict[PathT, Any] = attrs.field(factory=dict)
    files: dict[PathT, str] = attrs.field(factory=dict)
    shifts: dict[PathT, Any] = attrs.field(factory=dict)

    def file_of(self, path: PathT) -> str:
        """The file the value at ``path`` was written in."""
        if self.files:
            path = tuple(path)
            for n in range(len(path), 0, -1):
                found = self.files.get(path[:n])
                if found is not None:
                    return found
        return self.file

    def string_loc(self, path: PathT, offset: int) -> Loc:
        """Position of character ``offset`` of the (possibly rewritten) string at ``path``."""
        base = self.loc(path)
        if offset < 0 or base.quote in ("|", ">"):
            return base
        maps = self.shifts.get(tuple(path))
        if maps:
            from sugarcoat.system.substitute import map_back

            offset = map_back(maps, offset)
        return Loc(base.line, base.col + offset + (1 if base.quote else 0))

    def loc(self, path: PathT) -> Loc:
        """Position of the value at ``path``, else of its nearest ancestor, else 1:1."""
        path = tuple(path)
        while path:
            found = self.locs.get(path)
            if found is not None:
                return _as_loc(found)
            path = path[:-1]
        return _as_loc(self.locs.get((), Loc(1, 1)))

    def key_loc(self, path: PathT) -> Loc:
        """Position of the key of ``path`` (for unknown-key errors), else of the value."""
        found = self.key_locs.get(tuple(path))
        return _as_loc(found) if found is not None else self.loc(path)


def _as_loc(found: Any) -> Loc:
    """A Loc from a Loc or from a YAML node (YAML positions are computed on demand)."""
    if isinstance(found, Loc):
        return found
    mark = found.start_mark
    style = getattr(found, "style", None)
    return Loc(mark.line + 1, mark.column + 1, style if style in _QUOTES else None)


def format_of(path: str | os.PathLike[str]) -> str:
    """``"toml"`` for ``.toml`` files, ``"yaml"`` otherwise."""
    return "toml" if str(path).lower().endswith(".toml") else "yaml"


def _diag(file: str, message: str, line: int = 1, col: int = 1, hint: str | None = None,
          path: PathT = ()) -> Diagnostic:
    return Diagnostic(message=message, file=file, line=line, col=col, hint=hint,
                      path=format_path(path), stage="parse")


def load_document(path: str | os.PathLike[str]) -> tuple[Document | None, list[Diagnostic]]:
    """Read and parse a system file.

    Args:
        path: a ``.yaml``/``.yml`` or ``.toml`` file.

    Returns:
        The document (``None`` when it does not parse) and the parse diagnostics.

    Only a regular file is read (a FIFO, a device or a pipe given as ``/dev/stdin`` is
    refused before anything is read), at most :data:`MAX_FILE_BYTES` bytes.

    Raises:
        UnreadableFileError: the file is missing, a directory, not readable or not a
            regular file.
    """
    name = str(path)
    try:
        raw = read_regular_file(name, MAX_FILE_BYTES, what="system file")
    except FileRefusedError as exc:
        if exc.reason == "too-large":
            return None, [_diag(name, exc.message,
                                hint="split the system, or shorten its lists")]
        raise UnreadableFileError(exc.message, path=name, hint=exc.hint) from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        return None, [_diag(name, f"not a UTF-8 text file (byte {exc.start}: "
                                  f"{raw[exc.start:exc.start + 1]!r})",
                            hint="system files are UTF-8 YAML or TOML")]
    return parse_text(text, name, format_of(name))


def parse_text(text: str, file: str = "<string>", fmt: str = "yaml"
               ) -> tuple[Document | None, list[Diagnostic]]:
    """Parse system-file text.

    Args:
        text: the file's text.
        file: the name to report in diagnostics.
        fmt: ``"yaml"`` or ``"toml"``.

    Returns:
        The document (``None`` on a parse error) and the diagnostics.
    """
    if len(text.encode("utf-8", "surrogatepass")) > MAX_FILE_BYTES:
        return None, [_diag(file, f"file too large (the limit is {MAX_FILE_BYTES} bytes)")]
    if text.startswith("\ufeff"):
        text = text[1:]
    if "\x00" in text:
        line = text.count("\n", 0, text.index("\x00")) + 1
        return None, [_diag(file, "binary content (a NUL byte) in a text file", line, 1)]
    if fmt == "toml":
        return _parse_toml(text, file)
    return _parse_yaml(text, file)


# --------------------------------------------------------------------------- TOML


_LONG_INT = re.compile(rf"[0-9][0-9_]{{{_MAX_INT_DIGITS},}}")


def _parse_toml(text: str, file: str) -> tuple[Document | None, list[Diagnostic]]:
    # The scanner runs first (linear, and it stops at MAX_DEPTH levels of keys, tables or
    # arrays), so a deep document is refused before tomllib builds it.
    try:
        locs, key_locs, _dups = scan_toml(text, max_depth=MAX_DEPTH, max_values=MAX_NODES)
    except TomlTooDeep as exc:
        if exc.what == "big":
            return None, [_diag(file, f"more than {MAX_NODES} values and tables (the limit "
                                      f"of a file)", exc.loc.line, exc.loc.col,
                                "split the system, or shorten its lists")]
        return None, [_diag(file, f"nesting deeper than {MAX_DEPTH} levels (keys, tables "
                                  f"or arrays)", exc.loc.line, exc.loc.col,
                            "flatten the structure")]
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        return None, [_toml_error(text, file, str(exc))]
    except RecursionError:
        return None, [_diag(file, "nesting too deep to parse")]
    except ValueError:  # an integer past Python's int-from-string limit (4300 digits)
        m = _LONG_INT.search(text)
        line, col = (_line_col(text, m.start()) if m else (1, 1))
        return None, [_diag(file, f"integer too long (more than {_MAX_INT_DIGITS} digits)",
                            line, col, "numbers in a system file are small")]
    locs.setdefault((), Loc(1, 1))
    doc = Document(file, "toml", data, locs, key_locs)
    return doc, _toml_datetimes(doc)


def _line_col(text: str, pos: int) -> tuple[int, int]:
    line = text.count("\n", 0, pos) + 1
    return line, pos - (text.rfind("\n", 0, pos) + 1) + 1


def _toml_datetimes(doc: Document) -> list[Diagnostic]:
    """TOML dates and times are refused: nothing in a system file takes one (and they
    cannot be passed on to a component process)."""
    out: list[Diagnostic] = []
    stack: list[tuple[Any, PathT]] = [(doc.data, ())]
    while stack:
        value, path = stack.pop()
        if isinstance(value, dict):
            stack.extend((v, path + (k,)) for k, v in value.items())
        elif isinstance(value, list):
            stack.extend((v, path + (i,)) for i, v in enumerate(value))
        elif isinstance(value, datetime.date | datetime.time):
            loc = doc.loc(path)
            out.append(_diag(doc.file, TOML_DATETIME, loc.line,
                             loc.col, "write it as a string (quoted) or a number of "
                             "seconds", path))
    return sorted(out, key=lambda d: (d.line, d.col))


def _toml_error(text: str, file: str, message: str) -> Diagnostic:
    try:
        _locs, _keys, dups = scan_toml(text, max_depth=MAX_DEPTH, max_values=MAX_NODES)
    except Exception:  # noqa: BLE001 - the scanner is best effort on broken text
        dups = []
    if dups:
        path, loc, first = dups[0]
        return _diag(file, f"duplicate key '{path[-1]}'", loc.line, loc.col,
                     hint=f"it is already set at line {first.line}", path=path)
    line, col = 1, 1
    m = _TOML_AT.search(message)
    if m:
        line, col = int(m.group(1)), int(m.group(2))
        message = message[: m.start()]
    elif _TOML_END.search(message):
        message = message[: _TOML_END.search(message).start()] + " (at end of file)"
        line = text.count("\n") + 1
    return _diag(file, f"invalid TOML: {message}", line, col)


# --------------------------------------------------------------------------- YAML


class _Walker:
    """Turns a composed YAML node graph into plain data, recording positions."""

    def __init__(self, file: str) -> None:
        self.file = file
        self.locs: dict[PathT, Loc] = {}
        self.key_locs: dict[PathT, Loc] = {}
        self.diags: list[Diagnostic] = []
        self.count = 0
        self._constructor = yaml.SafeLoader("")

    @staticmethod
    def loc_of(node: yaml.Node) -> Loc:
        mark = node.start_mark
        style = getattr(node, "style", None)
        return Loc(mark.line + 1, mark.column + 1, style if style in _QUOTES else None)

    def error(self, node: yaml.Node, message: str, path: PathT, hint: str | None = None) -> None:
        loc = self.loc_of(node)
        self.diags.append(_diag(self.file, message, loc.line, loc.col, hint, path))

    def walk(self, node: yaml.Node, path: PathT, depth: int = 0) -> Any:
        self.count += 1
        if self.count > MAX_NODES:
            raise _TooBig(f"more than {MAX_NODES} values (an alias bomb?)")
        if depth > MAX_DEPTH:
            raise _TooBig(f"nesting deeper than {MAX_DEPTH} levels (a recursive alias?)")
        self.locs[path] = node
        if isinstance(node, yaml.ScalarNode):
            return self.scalar(node, path)
        if isinstance(node, yaml.SequenceNode):
            if node.tag != _SEQ:
                self.error(node, f"unsupported YAML tag '{node.tag}'", path,
                           "only plain maps, lists and scalars are allowed")
            return [self.walk(item, path + (i,), depth + 1) for i, item in enumerate(node.value)]
        if isinstance(node, yaml.MappingNode):
            if node.tag != _MAP:
                self.error(node, f"unsupported YAML tag '{node.tag}'", path,
                           "only plain maps, lists and scalars are allowed")
            return self.mapping(node, path, depth)
        self.error(node, "unsupported YAML node", path)
        return None

    def scalar(self, node: yaml.ScalarNode, path: PathT) -> Any:
        if node.tag == _STR:
            return node.value
        if node.tag not in _YAML_SCALARS:
            self.error(node, f"unsupported YAML tag '{node.tag}'", path,
                       "only strings, numbers, booleans and null are allowed")
            return node.value
        try:
            return self._constructor.construct_object(node, deep=False)
        except (yaml.YAMLError, ValueError) as exc:
            self.error(node, f"invalid scalar: {exc}", path)
            return node.value

    def mapping(self, node: yaml.MappingNode, path: PathT, depth: int) -> dict[str, Any]:
        out: dict[str, Any] = {}
        merges: list[yaml.Node] = []
        seen: dict[str, yaml.Node] = {}
        explicit: list[tuple[str, yaml.Node, yaml.Node]] = []
        for key_node, value_node in node.value:
            if key_node.tag == _MERGE:
                merges.append(value_node)
                continue
            if not isinstance(key_node, yaml.ScalarNode):
                self.error(key_node, "a key must be a plain string", path)
                continue
            key = str(key_node.value)
            if key in seen:
                kloc = self.loc_of(key_node)
                self.diags.append(_diag(self.file, f"duplicate key '{key}'", kloc.line,
                                        kloc.col, f"it is already set at line "
                                        f"{self.loc_of(seen[key]).line}", path + (key,)))
                continue
            seen[key] = key_node
            explicit.append((key, key_node, value_node))
        for merge in merges:
            sources = merge.value if isinstance(merge, yaml.SequenceNode) else [merge]
            for src in sources:
                if not isinstance(src, yaml.MappingNode):
                    self.error(src, "a merge key (<<) needs a map or a list of maps", path)
                    continue
                merged = self.mapping(src, path, depth + 1)
                for k, v in merged.items():
                    out.setdefault(k, v)
        for key, key_node, value_node in explicit:
            sub = path + (key,)
            self.key_locs[sub] = key_node
            out[key] = self.walk(value_node, sub, depth + 1)
        return out


class _TooBig(Exception):
    pass


#: PyYAML problems that, in a system file, almost always mean a mis-indented line
_INDENT_PROBLEMS = ("did not find expected key", "mapping values are not allowed",
                    "expected <block end>", "could not find expected ':'",
                    "did not find expected '-' indicator")


def _yaml_hint(text: str, exc: yaml.MarkedYAMLError, line: int) -> str | None:
    """A hint for PyYAML's bare message: tabs, or the indentation of a block."""
    lines = text.splitlines()
    near = lines[max(0, line - 2):line]
    tab_line = next((i for i, ln in enumerate(lines, 1)
                     if "\t" in ln[:len(ln) - len(ln.lstrip())]), None)
    if tab_line is not None and (any("\t" in ln for ln in near) or "\t" in str(exc.problem)):
        return (f"line {tab_line} is indented with a tab: YAML indents with spaces only")
    text_of = f"{exc.problem or ''} {exc.context or ''}"
    if any(p in text_of for p in _INDENT_PROBLEMS):
        hint = ("check the indentation near this line: the keys of one map start in the "
                "same column, a nested block is indented further (spaces, not tabs)")
        if tab_line is not None:
            hint += f"; line {tab_line} is indented with a tab"
        return hint
    return None


def _parse_yaml(text: str, file: str) -> tuple[Document | None, list[Diagnostic]]:
    try:
        count_yaml_events(text, MAX_NODES)  # before composing: a huge list ends here
    except YamlTooBigError as exc:
        return None, [_diag(file, exc.message, exc.line, exc.col, exc.hint)]
    try:
        loader = _LOADER(text)
        try:
            node = loader.get_single_node()
        finally:
            loader.dispose()
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line, col = (mark.line + 1, mark.column + 1) if mark else (1, 1)
        problem = exc.problem or exc.context or "invalid YAML"
        ctx = f" ({exc.context})" if exc.context and exc.problem else ""
        return None, [_diag(file, f"invalid YAML: {problem}{ctx}", line, col,
                            _yaml_hint(text, exc, line))]
    except yaml.YAMLError as exc:
        return None, [_diag(file, f"invalid YAML: {exc}")]
    except RecursionError:
        return None, [_diag(file, "nesting too deep to parse")]
    if node is None:
        return Document(file, "yaml", None, {(): Loc(1, 1)}), []
    walker = _Walker(file)
    try:
        data = walker.walk(node, ())
    except _TooBig as exc:
        return None, [_diag(file, str(exc))]
    except RecursionError:
        return None, [_diag(file, "nesting too deep to parse")]
    return Document(file, "yaml", data, walker.locs, walker.key_locs), walker.diags
