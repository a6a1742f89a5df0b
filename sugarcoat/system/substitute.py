"""Substitutions in system-file strings: ``$(var NAME)``, ``$(env NAME [DEFAULT])``, ``$(dirname)``.

The syntax is ros2 launch's. This module is a small scanner of our own: nothing is ever
evaluated, there is no nesting and no re-scanning of a result (a substituted value is never
substituted again), so the work is linear in the text. ``$$(`` writes a literal ``$(``.
Live values ``${topic.field}`` are a different syntax and pass through untouched.

A string that is exactly one substitution takes the substituted value itself (an
argument's int, float or bool stays one); inside a longer string every substitution is
rendered as text (booleans as ``true``/``false``). Each rewrite records an offset map so
diagnostics inside the rewritten string (a condition) still point at the column written.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, NamedTuple

from sugarcoat.errors import SugarcoatError

__all__ = [
    "KINDS",
    "MAX_RESULT_CHARS",
    "Piece",
    "Segment",
    "SubstitutionError",
    "has_substitution",
    "any_substitution",
    "scan",
    "substitute",
    "render",
    "map_back",
]

KINDS = ("var", "env", "dirname")
MAX_RESULT_CHARS = 65_536
_NAME_CHARS = frozenset("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_")


class SubstitutionError(SugarcoatError):
    """A substitution is malformed or cannot be resolved.

    Attributes:
        offset: 0-based character offset of the substitution inside the string.
    """

    def __init__(self, message: str, *, offset: int = 0, **kw: Any) -> None:
        super().__init__(message, **kw)
        self.offset = offset


class Piece(NamedTuple):
    """One ``$(...)`` of a string: its kind, name, default and span ``[start, end)``."""

    kind: str
    name: str
    default: str | None
    start: int
    end: int


class Segment(NamedTuple):
    """A rewritten span: ``[new_start, new_end)`` of the result was ``[old_start, old_end)``."""

    new_start: int
    new_end: int
    old_start: int
    old_end: int


def has_substitution(text: str) -> bool:
    """Whether ``text`` may hold a substitution (or a ``$$(`` escape)."""
    return "$(" in text


def any_substitution(value: Any) -> bool:
    """Whether any string inside ``value`` (maps, lists) may hold a substitution."""
    stack = [value]
    pop, push = stack.pop, stack.extend
    while stack:
        item = pop()
        if type(item) is str:
            if "$(" in item:
                return True
        elif isinstance(item, dict):
            push(item.values())
        elif isinstance(item, list):
            push(item)
        elif isinstance(item, str) and "$(" in item:
            return True
    return False


def scan(text: str) -> list[str | Piece]:
    """Split ``text`` into literal strings and substitution pieces.

    Raises:
        SubstitutionError: unclosed ``$(``, a nested one, an unknown kind or a bad name.
    """
    out: list[str | Piece] = []
    i = 0
    lit: list[str] = []
    n = len(text)
    while i < n:
        j = text.find("$(", i)
        if j < 0:
            lit.append(text[i:])
            break
        if j > 0 and text[j - 1] == "$":  # "$$(" is a literal "$("
            lit.append(text[i:j - 1])
            if lit and "".join(lit):
                out.append("".join(lit))
            lit = []
            out.append(Piece("escape", "", None, j - 1, j + 2))
            i = j + 2
            continue
        lit.append(text[i:j])
        end = text.find(")", j + 2)
        if end < 0:
            raise SubstitutionError("unclosed substitution '$(': a ')' is missing", offset=j,
                                    hint="write $(var NAME), $(env NAME) or $(dirname)")
        body = text[j + 2:end]
        if "$(" in body:
            raise SubstitutionError("nested substitutions are not supported",
                                    offset=j + 2 + body.index("$("))
        if lit:
            out.append("".join(lit))
            lit = []
        out.append(_piece(body, j, end + 1))
        i = end + 1
    out.append("".join(lit))
    return [p for p in out if p != ""]


def _piece(body: str, start: int, end: int) -> Piece:
    parts = body.strip().split(None, 1)
    kind = parts[0] if parts else ""
    rest = parts[1].strip() if len(parts) > 1 else ""
    if kind not in KINDS:
        from sugarcoat.system.diagnostics import did_you_mean

        raise SubstitutionError(
            f"unknown substitution '$({body})'" if kind else "empty substitution '$()'",
            offset=start, hint=(did_you_mean(kind, KINDS) if kind else None)
            or "one of $(var NAME), $(env NAME), $(env NAME DEFAULT), $(dirname)")
    if kind == "dirname":
        if rest:
            raise SubstitutionError("$(dirname) takes no argument", offset=start)
        return Piece(kind, "", None, start, end)
    name_default = rest.split(None, 1)
    name = name_default[0] if name_default else ""
    default: str | None = name_default[1].strip() if len(name_default) > 1 else None
    if not name:
        raise SubstitutionError(f"$({kind}) needs a name", offset=start,
                                hint=f"write $({kind} NAME)")
    if not set(name) <= _NAME_CHARS or name[0].isdigit():
        raise SubstitutionError(f"{name!r} is not a valid {kind} name", offset=start,
                                hint="letters, digits and _, not starting with a digit")
    if kind == "var":
        if default:
            raise SubstitutionError("$(var NAME) takes one name; give defaults in args",
                                    offset=start)
        return Piece(kind, name, None, start, end)
    if default is not None and len(default) >= 2 and default[0] == default[-1] == "'":
        default = default[1:-1]
    return Piece(kind, name, default, start, end)


def render(value: Any) -> str:
    """A substituted value as text inside a longer string."""
    if isinstance(value, bool):
        return "true" if value else "false"
    return str(value)


def substitute(text: str, resolve: Callable[[Piece], Any]
               ) -> tuple[Any, list[Segment]]:
    """Substitute every piece of ``text``.

    Args:
        text: the string as written.
        resolve: gives the value of one piece (raises SubstitutionError to refuse it).

    Returns:
        The value (typed when ``text`` is one substitution) and the offset map.

    Raises:
        SubstitutionError: malformed text, a refused piece, or a result longer than
            :data:`MAX_RESULT_CHARS`.
    """
    pieces = scan(text)
    if len(pieces) == 1 and isinstance(pieces[0], Piece) and pieces[0].kind != "escape":
        value = resolve(pieces[0])
        if isinstance(value, str) and len(value) > MAX_RESULT_CHARS:
            raise _too_long()
        return value, []
    out: list[str] = []
    segs: list[Segment] = []
    size = 0
    for piece in pieces:
        if isinstance(piece, str):
            chunk = piece
        else:
            chunk = "$(" if piece.kind == "escape" else render(resolve(piece))
            segs.append(Segment(size, size + len(chunk), piece.start, piece.end))
        size += len(chunk)
        if size > MAX_RESULT_CHARS:
            raise _too_long()
        out.append(chunk)
    return "".join(out), segs


def _too_long() -> SubstitutionError:
    return SubstitutionError(f"a substituted string is longer than {MAX_RESULT_CHARS} "
                             "characters", hint="substitutions are for names, numbers and "
                             "paths, not bulk data")


def map_back(maps: Sequence[Sequence[Segment]], offset: int) -> int:
    """The offset in the text as written of ``offset`` in the rewritten text.

    Args:
        maps: the offset maps of successive rewrites, oldest first.
        offset: a 0-based offset in the final text.
    """
    for segs in reversed(maps):
        delta = 0
        for seg in segs:
            if offset < seg.new_start:
                break
            if offset < seg.new_end:
                offset, delta = seg.old_start, 0
                break
            delta = seg.old_end - seg.new_end
        offset += delta
    return offset
