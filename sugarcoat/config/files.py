"""Reading untrusted files with bounded cost: regular files only, a byte cap, YAML limits.

Used for system files (:mod:`sugarcoat.system.load`) and config files
(:mod:`sugarcoat.config.loader`), so both have the same limits:

- only a regular file is read: it is opened with ``O_NONBLOCK`` (a FIFO without a writer
  cannot block the open) and checked with ``fstat`` on the open descriptor (no race
  between a check and the open); FIFOs, sockets and devices (``/dev/zero``, a pipe given
  as ``/dev/stdin``) are refused;
- at most :data:`MAX_FILE_BYTES` are read, whatever ``stat`` said (a file may grow);
- YAML: at most :data:`MAX_NODES` parser events before anything is composed, and at most
  :data:`MAX_NODES` values and :data:`MAX_DEPTH` levels once aliases are expanded.

Pure Python, no ROS.
"""

from __future__ import annotations

import errno
import os
import stat
from typing import Any

import yaml

from sugarcoat.errors import SugarcoatError, short_repr

__all__ = [
    "MAX_FILE_BYTES",
    "MAX_NODES",
    "MAX_DEPTH",
    "FileRefusedError",
    "YamlTooBigError",
    "read_regular_file",
    "count_yaml_events",
    "yaml_load_bounded",
    "excerpt",
]

#: the largest system or config file read (bytes)
MAX_FILE_BYTES = 16 * 1024 * 1024
#: the most values (YAML events before composition, values after alias expansion)
MAX_NODES = 500_000
#: the deepest nesting of maps and lists
MAX_DEPTH = 64

_LOADER: type = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
_EXCERPT = 40


class FileRefusedError(SugarcoatError):
    """A file was not read. ``reason``: ``missing``, ``directory``, ``permission``,
    ``special`` (not a regular file), ``too-large`` or ``os``."""

    def __init__(self, message: str, *, reason: str, **kw: Any) -> None:
        super().__init__(message, **kw)
        self.reason = reason


class YamlTooBigError(SugarcoatError):
    """A YAML text has more values or deeper nesting than the limits.

    ``line``/``col`` (1-based) point where the limit was passed.
    """

    def __init__(self, message: str, *, line: int = 1, col: int = 1, **kw: Any) -> None:
        super().__init__(message, **kw)
        self.line = line
        self.col = col


def _kind(mode: int) -> str:
    if stat.S_ISFIFO(mode):
        return "a FIFO or pipe"
    if stat.S_ISCHR(mode):
        return "a character device"
    if stat.S_ISBLK(mode):
        return "a block device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def read_regular_file(path: str | os.PathLike[str], max_bytes: int = MAX_FILE_BYTES,
                      what: str = "file") -> bytes:
    """The bytes of a regular file of at most ``max_bytes`` bytes.

    Args:
        path: the file.
        max_bytes: the cap; a larger file is refused (``reason="too-large"``).
        what: its name in messages (``"system file"``, ``"config file"``).

    Raises:
        FileRefusedError: missing, a directory, not readable, not a regular file, too
            large, or another OS error (``reason`` says which).
    """
    name = os.fspath(path)
    if name == "":
        raise FileRefusedError(f"no {what} given (an empty path)", reason="missing",
                               path=name, hint=f"give the path of a {what}")
    try:
        fd = os.open(name, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        raise FileRefusedError(f"no such file: {name}", reason="missing", path=name) from None
    except IsADirectoryError:
        raise FileRefusedError(f"{name} is a directory, not a {what}", reason="directory",
                               path=name) from None
    except PermissionError:
        raise FileRefusedError(f"permission denied: {name}", reason="permission",
                               path=name) from None
    except OSError as exc:
        raise FileRefusedError(f"cannot read {name}: {exc.strerror or exc}", reason="os",
                               path=name) from None
    try:
        st = os.fstat(fd)
        if stat.S_ISDIR(st.st_mode):
            raise FileRefusedError(f"{name} is a directory, not a {what}",
                                   reason="directory", path=name)
        if not stat.S_ISREG(st.st_mode):
            raise FileRefusedError(
                f"{name} is {_kind(st.st_mode)}, not a regular file", reason="special",
                path=name, hint=f"a {what} must be a regular file (save it to a file first)")
        if st.st_size > max_bytes:
            raise FileRefusedError(
                f"file too large ({st.st_size} bytes; the limit is {max_bytes} bytes)",
                reason="too-large", path=name)
        os.set_blocking(fd, True)
        chunks: list[bytes] = []
        total = 0
        while True:
            chunk = os.read(fd, min(1 << 20, max_bytes + 1 - total))
            if not chunk:
                break
            chunks.append(chunk)
            total += len(chunk)
            if total > max_bytes:
                raise FileRefusedError(
                    f"file too large (more than {max_bytes} bytes)", reason="too-large",
                    path=name)
        return b"".join(chunks)
    except FileRefusedError:
        raise
    except OSError as exc:
        reason = "directory" if exc.errno == errno.EISDIR else "os"
        raise FileRefusedError(f"cannot read {name}: {exc.strerror or exc}", reason=reason,
                               path=name) from None
    finally:
        os.close(fd)


def count_yaml_events(text: str, limit: int = MAX_NODES) -> None:
    """Parse ``text`` to events only (nothing composed) and refuse more than ``limit``.

    Cheap (the C parser, no node objects kept): a huge list is refused in a fraction of
    a second instead of being composed. Syntax errors are left to the real parse.

    Raises:
        YamlTooBigError: more than ``limit`` events, located where the limit was passed.
    """
    if 4 * len(text) < limit:
        return  # a YAML character makes at most ~2 events (`[?,?]`): too small to matter
    loader = _LOADER(text)
    count = 0
    try:
        while loader.check_event():
            event = loader.get_event()
            count += 1
            if count > limit:
                mark = event.start_mark
                raise YamlTooBigError(
                    f"more than {limit} values (the limit of a file)",
                    line=mark.line + 1, col=mark.column + 1,
                    hint="split the system, or shorten its lists")
    except yaml.YAMLError:
        return
    finally:
        loader.dispose()


def _check_expanded(node: yaml.Node, limit: int, max_depth: int) -> None:
    """Count values with aliases expanded (iteratively) and check the nesting depth."""
    count = 0
    stack: list[tuple[yaml.Node, int]] = [(node, 0)]
    while stack:
        cur, depth = stack.pop()
        count += 1
        if count > limit:
            mark = cur.start_mark
            raise YamlTooBigError(f"more than {limit} values once aliases are expanded "
                                  f"(an alias bomb?)", line=mark.line + 1,
                                  col=mark.column + 1)
        if depth > max_depth:
            mark = cur.start_mark
            raise YamlTooBigError(f"nesting deeper than {max_depth} levels",
                                  line=mark.line + 1, col=mark.column + 1)
        if isinstance(cur, yaml.SequenceNode):
            stack.extend((child, depth + 1) for child in cur.value)
        elif isinstance(cur, yaml.MappingNode):
            for key, value in cur.value:
                stack.append((key, depth + 1))
                stack.append((value, depth + 1))


def yaml_load_bounded(text: str, max_nodes: int = MAX_NODES, max_depth: int = MAX_DEPTH
                      ) -> Any:
    """``yaml.safe_load`` with the limits: events counted before composition, then values
    counted with aliases expanded, before anything is constructed.

    Raises:
        YamlTooBigError: a limit is passed.
        yaml.YAMLError: the text is not YAML.
    """
    count_yaml_events(text, max_nodes)
    loader = _LOADER(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        _check_expanded(node, max_nodes, max_depth)
        return loader.construct_document(node)
    finally:
        loader.dispose()


def excerpt(value: Any, limit: int = _EXCERPT) -> str:
    """A short, clearly marked excerpt of a value for an error message (its repr, cut to
    ``limit`` characters with the full size: never a whole large value)."""
    return short_repr(value, limit)
