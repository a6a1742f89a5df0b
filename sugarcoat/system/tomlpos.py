"""Where each value of a TOML document is: a small scanner mapping key paths to line:col.

:mod:`tomllib` parses TOML but keeps no positions. :func:`scan_toml` walks the text once
and records, for every key path (``("events", "low", "do", 0, "msg")``), the line and
column of the value and of its key. It understands tables, arrays of tables, dotted keys,
quoted keys, inline tables, arrays (multi-line, with comments) and every string form. It
is only used on text :mod:`tomllib` accepts (or, best effort, to locate a duplicate key
in text it rejects), and it never raises.
"""

from __future__ import annotations

import bisect
import json
from typing import NamedTuple

__all__ = ["Loc", "TomlTooDeep", "scan_toml"]

PathT = tuple[str | int, ...]
_BARE = frozenset("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_-")
_SCALAR_END = frozenset(",]}#\n\r")


class Loc(NamedTuple):
    """A 1-based position of a value.

    ``quote`` is the quote character of a quoted string (``"`` or ``'``), ``|``/``>`` for a
    YAML block scalar or ``None``: columns inside a string value shift by one for a quote
    and cannot be computed from the value's position for a block scalar.
    """

    line: int
    col: int
    quote: str | None = None


class _Stop(Exception):
    pass


class TomlTooDeep(Exception):
    """Keys, tables or arrays nest deeper than the scanner's ``max_depth``, or the document
    has more than ``max_values`` values; ``loc`` is where, ``what`` says which."""

    def __init__(self, loc: Loc, what: str = "deep") -> None:
        super().__init__(f"too {what} at {loc.line}:{loc.col}")
        self.loc = loc
        self.what = what


class _Scanner:
    def __init__(self, text: str, max_depth: int | None = None,
                 max_values: int | None = None) -> None:
        self.max_depth = max_depth
        self.max_values = max_values
        self.t = text
        self.n = len(text)
        self.i = 0
        self.starts = [0] + [k + 1 for k, ch in enumerate(text) if ch == "\n"]
        self.locs: dict[PathT, Loc] = {(): Loc(1, 1)}
        self.key_locs: dict[PathT, Loc] = {}
        self.dups: list[tuple[PathT, Loc, Loc]] = []
        self.defined: dict[PathT, Loc] = {}
        self.aot: dict[PathT, int] = {}

    # -- positions and whitespace
    def at(self, pos: int, quote: str | None = None) -> Loc:
        line = bisect.bisect_right(self.starts, pos) - 1
        return Loc(line + 1, pos - self.starts[line] + 1, quote)

    def peek(self, k: int = 0) -> str:
        j = self.i + k
        return self.t[j] if j < self.n else ""

    def skip_ws(self, newlines: bool = False) -> None:
        while self.i < self.n:
            ch = self.t[self.i]
            if ch in " \t" or (newlines and ch in "\r\n"):
                self.i += 1
            elif ch == "#" and newlines:
                while self.i < self.n and self.t[self.i] != "\n":
                    self.i += 1
            else:
                return

    def skip_line(self) -> None:
        while self.i < self.n and self.t[self.i] != "\n":
            self.i += 1

    def check_depth(self, depth: int, pos: int | Loc) -> None:
        """Raise TomlTooDeep past ``max_depth`` (keeps every path short: linear cost)."""
        if self.max_depth is not None and depth > self.max_depth:
            raise TomlTooDeep(pos if isinstance(pos, Loc) else self.at(pos))
        if self.max_values is not None and len(self.locs) > self.max_values:
            raise TomlTooDeep(pos if isinstance(pos, Loc) else self.at(pos), "big")

    def define(self, path: PathT, loc: Loc) -> None:
        first = self.defined.get(path)
        if first is not None:
            self.dups.append((path, loc, first))
        else:
            self.defined[path] = loc

    # -- keys and strings
    def key(self) -> list[tuple[str, Loc]]:
        parts: list[tuple[str, Loc]] = []
        while True:
            self.skip_ws()
            start = self.i
            ch = self.peek()
            if ch in ('"', "'"):
                parts.append((self.string_value(), self.at(start)))
            else:
                while self.i < self.n and self.t[self.i] in _BARE:
                    self.i += 1
                if self.i == start:
                    raise _Stop
                parts.append((self.t[start:self.i], self.at(start)))
            self.skip_ws()
            if self.peek() != ".":
                return parts
            self.i += 1

    def string_value(self) -> str:
        q = self.peek()
        start = self.i
        if self.t.startswith(q * 3, self.i):
            end = self.t.find(q * 3, self.i + 3) if q == "'" else self._find_ml_basic()
            if end < 0:
                raise _Stop
            self.i = end + 3
            while self.peek() == q and self.i - end < 5:
                self.i += 1
            return self.t[start + 3 : end]
        self.i += 1
        while self.i < self.n:
            ch = self.t[self.i]
            if ch == "\\" and q == '"':
                self.i += 2
                continue
            if ch == q:
                self.i += 1
                raw = self.t[start : self.i]
                if q == "'":
                    return raw[1:-1]
                try:
                    return str(json.loads(raw))
                except ValueError:
                    return raw[1:-1]
            if ch == "\n":
                raise _Stop
            self.i += 1
        raise _Stop

    def _find_ml_basic(self) -> int:
        j = self.i + 3
        while j < self.n:
            if self.t[j] == "\\":
                j += 2
                continue
            if self.t.startswith('"""', j):
                return j
            j += 1
        return -1

    # -- values
    def value(self, path: PathT, depth: int = 0) -> None:
        self.check_depth(len(path), self.i)
        if depth > 200:
            raise _Stop
        ch = self.peek()
        start = self.i
        if ch in ('"', "'"):
            triple = self.t.startswith(ch * 3, self.i)
            self.locs[path] = self.at(start, None if triple else ch)
            self.string_value()
        elif ch == "[":
            self.locs[path] = self.at(start)
            self.i += 1
            idx = 0
            while True:
                self.skip_ws(newlines=True)
                if self.peek() in ("]", ""):
                    self.i += 1
                    return
                self.value(path + (idx,), depth + 1)
                idx += 1
                self.skip_ws(newlines=True)
                if self.peek() == ",":
                    self.i += 1
        elif ch == "{":
            self.locs[path] = self.at(start)
            self.i += 1
            while True:
                self.skip_ws(newlines=True)
                if self.peek() in ("}", ""):
                    self.i += 1
                    return
                self.keyval(path, depth + 1)
                self.skip_ws(newlines=True)
                if self.peek() == ",":
                    self.i += 1
        else:
            self.locs[path] = self.at(start)
            while self.i < self.n and self.t[self.i] not in _SCALAR_END:
                self.i += 1
            if self.i == start:
                raise _Stop

    def keyval(self, base: PathT, depth: int = 0) -> None:
        parts = self.key()
        self.check_depth(len(base) + len(parts), parts[0][1])
        if self.peek() != "=":
            raise _Stop
        self.i += 1
        self.skip_ws()
        path = base
        for k, (name, loc) in enumerate(parts):
            path = path + (name,)
            if k < len(parts) - 1:
                self.locs.setdefault(path, loc)
                self.key_locs.setdefault(path, loc)
        self.key_locs[path] = parts[-1][1]
        self.define(path, parts[-1][1])
        self.value(path, depth)

    # -- document
    def resolve(self, names: list[str]) -> PathT:
        out: PathT = ()
        for name in names:
            out = out + (name,)
            if out in self.aot:
                out = out + (self.aot[out],)
        return out

    def header(self) -> PathT:
        start = self.i
        is_aot = self.t.startswith("[[", self.i)
        self.i += 2 if is_aot else 1
        parts = self.key()
        self.check_depth(2 * len(parts) if is_aot else len(parts), start)
        self.skip_ws()
        self.i += 2 if is_aot else 1
        loc = self.at(start)
        names = [p[0] for p in parts]
        if is_aot:
            prefix = self.resolve(names[:-1])
            key = prefix + (names[-1],)
            idx = self.aot.get(key, -1) + 1
            self.aot[key] = idx
            self.locs.setdefault(key, loc)
            self.key_locs.setdefault(key, parts[-1][1])
            path = key + (idx,)
        else:
            path = self.resolve(names)
            self.define(path, loc)
            self.key_locs.setdefault(path, parts[-1][1])
        for k in range(1, len(path)):
            self.locs.setdefault(path[:k], loc)
        self.locs[path] = loc
        return path

    def run(self) -> None:
        current: PathT = ()
        while True:
            self.skip_ws(newlines=True)
            if self.i >= self.n:
                return
            if self.peek() == "[":
                current = self.header()
            else:
                self.keyval(current)
            self.skip_ws()
            if self.peek() == "#":
                self.skip_line()


def scan_toml(text: str, max_depth: int | None = None, max_values: int | None = None
              ) -> tuple[dict[PathT, Loc], dict[PathT, Loc], list[tuple[PathT, Loc, Loc]]]:
    """Positions of every value of a TOML document, in time linear in its size.

    Args:
        text: the TOML text.
        max_depth: when given, a key path longer than this (dotted keys, table headers,
            nested arrays and inline tables) raises :class:`TomlTooDeep`: it keeps every
            recorded path short, so the scan stays linear.
        max_values: when given, more recorded positions than this raises
            :class:`TomlTooDeep` (``what="big"``).

    Returns:
        ``(locs, key_locs, duplicates)``: value positions and key positions by key path,
        and every key defined twice as ``(path, where, first definition)``. On text it
        cannot follow, what was found up to there.
    """
    scanner = _Scanner(text, max_depth, max_values)
    try:
        scanner.run()
    except (_Stop, IndexError, RecursionError):
        pass
    return scanner.locs, scanner.key_locs, scanner.dups
