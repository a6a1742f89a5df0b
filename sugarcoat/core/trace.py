"""Traces of event firings: what fired, why, and what its actions did.

Every firing becomes a :class:`TraceRecord`: the event name, when, the field values that
made the condition true, and per action its outcome (ok / error + message, duration).
:class:`TraceRecorder` keeps the last N in memory, at most :data:`MAX_RING_BYTES` of them,
and writes each to an optional :class:`TraceSink` (JSON lines). Thread-safe. Pure: no rclpy.

Values are bounded when the record is made (:func:`bound_value`): a string longer than
:data:`MAX_VALUE_CHARS` keeps its start and a marker with its original size
(``…[truncated: 20000000 chars]``), a sequence or array longer than :data:`MAX_VALUE_ITEMS`
keeps its first items and a marker, bytes longer than that a marker; a ROS message or an
array is copied into plain data, so a record never keeps a message (or its buffer) alive.
A record's JSON line is therefore at most a few hundred KB whatever the topic carries.

Cost on the event hot path (:meth:`TraceRecorder.record` runs in an event's worker after
its actions): a record's JSON line is made only when a sink writes it or a reader asks
(:meth:`TraceRecord.json_line`, once per record however many recorders keep it); the ring
counts a record by an upper bound of that line's length found without serialising it.
"""

from __future__ import annotations

import collections
import json
import math
import os
import threading
import time
from collections.abc import Callable, Mapping
from typing import IO, Any

import attrs

__all__ = [
    "ActionOutcome", "TraceRecord", "TraceRecorder", "TraceSink", "TRACE_FILE_ENV", "to_jsonable",
    "bound_value", "truncate_text", "MAX_VALUE_CHARS", "MAX_LOG_CHARS", "MAX_VALUE_ITEMS",
    "MAX_RING_BYTES",
]

#: characters of a string value (or an action's message) kept in a trace record
MAX_VALUE_CHARS = 1024
#: characters of a message the ``log`` action writes (live values can be huge)
MAX_LOG_CHARS = 4096
#: items of a sequence/array value kept in a trace record
MAX_VALUE_ITEMS = 64
#: values kept per record (``topic.path`` keys)
MAX_VALUES = 64
#: bytes (of JSON) the in-memory ring holds at most, besides its record count
MAX_RING_BYTES = 8 * 1024 * 1024
_MAX_DEPTH = 8


def truncate_text(text: str, limit: int = MAX_VALUE_CHARS) -> str:
    """``text`` itself, or its first ``limit`` characters and ``…[truncated: N chars]``."""
    if len(text) <= limit:
        return text
    return f"{text[:limit]}…[truncated: {len(text)} chars]"


def bound_value(value: Any, _depth: int = 0) -> Any:
    """A bounded, plain copy of a traced value (see the module doc); small scalars as-is."""
    if value is None or isinstance(value, bool | int | float):
        return value
    if isinstance(value, str):
        return truncate_text(value)
    if _depth >= _MAX_DEPTH:
        return truncate_text(repr(value), 200)
    if isinstance(value, bytes | bytearray | memoryview):
        if len(value) > MAX_VALUE_ITEMS:
            return f"…[truncated: {len(value)} bytes]"
        return bytes(value)
    if isinstance(value, Mapping):
        items = list(value.items())
        out = {str(k)[:MAX_VALUE_CHARS]: bound_value(v, _depth + 1)
               for k, v in items[:MAX_VALUES]}
        if len(items) > MAX_VALUES:
            out["…"] = f"[truncated: {len(items)} keys]"
        return out
    size = getattr(value, "size", None)  # numpy arrays: never copy a large one
    if isinstance(size, int) and hasattr(value, "tolist") and size > MAX_VALUE_ITEMS:
        shape = "x".join(str(d) for d in getattr(value, "shape", (size,)))
        return f"…[truncated: array {shape} of {size} items]"
    if isinstance(value, list | tuple | set | frozenset) or (
            hasattr(value, "tolist") and not hasattr(value, "get_fields_and_field_types")):
        seq = value if isinstance(value, list | tuple) else (
            sorted(value, key=repr) if isinstance(value, set | frozenset) else None)
        if seq is None:
            try:
                count = len(value)
            except TypeError:
                count = 0
            if count > MAX_VALUE_ITEMS:  # array.array and friends
                return f"…[truncated: {count} items]"
            plain = value.tolist()
            if not isinstance(plain, list):
                return bound_value(plain, _depth + 1)
            seq = plain
        out_list = [bound_value(v, _depth + 1) for v in seq[:MAX_VALUE_ITEMS]]
        if len(seq) > MAX_VALUE_ITEMS:
            out_list.append(f"…[truncated: {len(seq)} items]")
        return out_list
    fields = getattr(value, "get_fields_and_field_types", None)  # a ROS message
    if callable(fields):
        return {k: bound_value(getattr(value, k, None), _depth + 1)
                for k in list(fields())[:MAX_VALUES]}
    return truncate_text(repr(value), 200)


def _bound_values(values: Mapping[str, Any] | None) -> dict[str, Any]:
    return bound_value(dict(values or {})) if values else {}


def _bound_message(message: str) -> str:
    return truncate_text(str(message))


def to_jsonable(value: Any, _depth: int = 0) -> Any:
    """A JSON-friendly copy of ``value`` (numpy, array.array, bytes, ROS messages)."""
    if value is None or isinstance(value, bool | int | str):
        return value
    if isinstance(value, float):
        return value if math.isfinite(value) else str(value)
    if _depth > 8:
        return repr(value)
    if isinstance(value, bytes | bytearray):
        return value.hex()
    if isinstance(value, Mapping):
        return {str(k): to_jsonable(v, _depth + 1) for k, v in value.items()}
    if isinstance(value, list | tuple | set | frozenset):
        return [to_jsonable(v, _depth + 1) for v in value]
    tolist = getattr(value, "tolist", None)  # numpy arrays/scalars, array.array
    if callable(tolist):
        return to_jsonable(tolist(), _depth + 1)
    fields = getattr(value, "get_fields_and_field_types", None)  # a ROS message
    if callable(fields):
        return {k: to_jsonable(getattr(value, k, None), _depth + 1) for k in fields()}
    return repr(value)


@attrs.define(frozen=True)
class ActionOutcome:
    """What one action of a firing did.

    Attributes:
        action: the action's name.
        ok: it returned without raising (and did not return False).
        message: the error message, or a short repr of the result.
        duration: seconds it ran.
    """

    action: str
    ok: bool
    message: str = attrs.field(default="", converter=_bound_message)
    duration: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        """JSON-friendly form."""
        return {"action": self.action, "ok": self.ok, "message": self.message,
                "duration": self.duration}


@attrs.define(frozen=True)
class TraceRecord:
    """One firing of one event.

    Attributes:
        event: the event's name.
        time: wall-clock time of the firing (``time.time()``).
        values: ``{"topic.path": value}`` that made the condition true (bounded copies).
        actions: the outcome of each action, in order.
        owner: who ran it (the Monitor's or the component's node name).
        latency: seconds from the firing decision to the start of the first action.
    """

    event: str
    time: float
    values: dict[str, Any] = attrs.field(factory=dict, converter=_bound_values)
    actions: tuple[ActionOutcome, ...] = ()
    owner: str = ""
    latency: float = 0.0
    _line: str | None = attrs.field(default=None, init=False, repr=False, eq=False)

    def json_line(self) -> str:
        """The record's JSON line (no newline), made once: every recorder, sink and the
        control plane that get this record share it.

        Raises:
            TypeError, ValueError: a value JSON cannot encode.
        """
        line = self._line
        if line is None:
            line = json.dumps(self.to_dict(), sort_keys=True)
            object.__setattr__(self, "_line", line)
        return line

    @property
    def ok(self) -> bool:
        """True when every action succeeded."""
        return all(a.ok for a in self.actions)

    def to_dict(self) -> dict[str, Any]:
        """JSON-friendly form (values converted with :func:`to_jsonable`)."""
        return {
            "event": self.event,
            "time": self.time,
            "owner": self.owner,
            "latency": self.latency,
            "values": to_jsonable(self.values),
            "actions": [a.to_dict() for a in self.actions],
            "ok": self.ok,
        }


def record_line(record: TraceRecord) -> str:
    """The JSON line of a record (no newline; made once per record)."""
    return record.json_line()


#: JSON characters of a record besides its strings and values: the seven keys, separators,
#: braces, three numbers and ``ok``; per action the same for its four keys
_RECORD_FIXED = 96 + 3 * 24
_ACTION_FIXED = 64 + 24 + 5
_encode_str = json.encoder.encode_basestring_ascii  # what json.dumps uses: exact length


def _json_size_bound(value: Any) -> int | None:
    """An upper bound of the JSON length of a bounded value (:func:`bound_value`'s output)
    as :func:`to_jsonable` converts it; None for anything else."""
    if value is None or value is True or value is False:
        return 5
    if isinstance(value, float):
        return 24  # the longest repr of a double; "nan"/"inf" become short strings
    if isinstance(value, int):
        return 21 if -10**19 < value < 10**19 else None
    if isinstance(value, str):
        return len(_encode_str(value))
    if isinstance(value, bytes):
        return 2 * len(value) + 2  # hex
    if isinstance(value, dict):
        total = 2
        for k, v in value.items():
            size = _json_size_bound(v)
            if size is None or not isinstance(k, str):
                return None
            total += len(_encode_str(k)) + size + 4
        return total
    if isinstance(value, list | tuple):
        total = 2
        for v in value:
            size = _json_size_bound(v)
            if size is None:
                return None
            total += size + 2
        return total
    return None


def _record_size(record: TraceRecord) -> int:
    """Bytes a record counts for in a ring: an upper bound of its JSON line's length,
    found without serialising it (its line when already made; the line itself for values
    the bound does not know)."""
    if record._line is not None:
        return len(record._line)
    size = _json_size_bound(record.values)
    if size is not None:
        size += _RECORD_FIXED + len(_encode_str(record.event)) + len(_encode_str(record.owner))
        for a in record.actions:
            size += _ACTION_FIXED + len(_encode_str(a.action)) + len(_encode_str(a.message))
        return size
    try:
        return len(record.json_line())
    except (TypeError, ValueError):
        return 1024


class TraceSink:
    """Appends each record as one JSON line to ``path`` (created with its folders).

    Args:
        path: the file to append to.
        flush: flush after every record (default True: a crash loses nothing).
    """

    def __init__(self, path: str | os.PathLike[str], flush: bool = True) -> None:
        self.path = os.fspath(path)
        folder = os.path.dirname(self.path)
        if folder:
            os.makedirs(folder, exist_ok=True)
        self._fh: IO[str] | None = open(self.path, "a", encoding="utf-8")  # noqa: SIM115
        self._flush = flush
        self._lock = threading.Lock()

    def write(self, record: TraceRecord, line: str | None = None) -> None:
        """Append one record (its JSON ``line`` when already made; ignored after
        :meth:`close`)."""
        if line is None:
            line = record_line(record)
        with self._lock:
            if self._fh is None:
                return
            self._fh.write(line + "\n")
            if self._flush:
                self._fh.flush()

    def close(self) -> None:
        """Flush and close the file."""
        with self._lock:
            if self._fh is not None:
                self._fh.close()
                self._fh = None

    def __enter__(self) -> TraceSink:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class TraceRecorder:
    """A bounded, thread-safe ring of :class:`TraceRecord` with an optional sink.

    Args:
        maxlen: records kept in memory (oldest dropped first).
        sink: a :class:`TraceSink` each record is also written to.
    """

    def __init__(self, maxlen: int = 1000, sink: TraceSink | None = None,
                 max_bytes: int = MAX_RING_BYTES) -> None:
        self._ring: collections.deque[tuple[TraceRecord, int]] = collections.deque()
        self._maxlen = maxlen
        self._max_bytes = max_bytes
        self._bytes = 0
        self._lock = threading.Lock()
        self._cond = threading.Condition(self._lock)
        self._total = 0
        self.sink = sink
        self._listeners: list[Callable[[TraceRecord], Any]] = []

    def record(self, record: TraceRecord) -> None:
        """Write ``record`` to the sink, store it (waking :meth:`wait_for`), call the
        listeners."""
        # hot path (an event's worker, after its actions): no JSON unless a sink wants it
        if self.sink is not None:  # written before waiters wake
            try:
                self.sink.write(record, record.json_line())
            except (OSError, TypeError, ValueError):
                pass
        size = _record_size(record)
        with self._cond:
            self._ring.append((record, size))
            self._bytes += size
            while self._ring and (len(self._ring) > self._maxlen
                                  or (self._bytes > self._max_bytes and len(self._ring) > 1)):
                self._bytes -= self._ring.popleft()[1]
            self._total += 1
            self._cond.notify_all()
        for fn in list(self._listeners):
            try:
                fn(record)
            except Exception:  # a listener never breaks the recorder
                pass

    def add_listener(self, fn: Callable[[TraceRecord], Any]) -> None:
        """Call ``fn(record)`` after every record."""
        self._listeners.append(fn)

    def records(self, event: str | None = None) -> list[TraceRecord]:
        """A copy of the kept records (of one event when given), oldest first."""
        with self._lock:
            items = [r for r, _ in self._ring]
        return items if event is None else [r for r in items if r.event == event]

    @property
    def ring_bytes(self) -> int:
        """JSON bytes of the kept records (an upper bound: see :func:`_record_size`)."""
        with self._lock:
            return self._bytes

    @property
    def total(self) -> int:
        """How many records were ever recorded (also those dropped from the ring)."""
        return self._total

    def wait_for(self, count: int, timeout: float) -> bool:
        """Block until :attr:`total` ≥ ``count`` or ``timeout`` s; True if reached."""
        deadline = time.monotonic() + timeout
        with self._cond:
            while self._total < count:
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    return False
                self._cond.wait(remaining)
            return True

    def clear(self) -> None:
        """Drop the kept records (the total stays)."""
        with self._lock:
            self._ring.clear()
            self._bytes = 0

    def __len__(self) -> int:
        with self._lock:
            return len(self._ring)

    @classmethod
    def shared(cls) -> TraceRecorder:
        """The process-wide recorder every EventWatcher and Monitor also records into.

        ``sugar run`` reads it for its live table. When the environment variable
        ``SUGARCOAT_TRACE_FILE`` is set (the launcher sets it for component processes
        under ``--trace``), its records are appended to that file as JSON lines.
        """
        with _SHARED_LOCK:
            global _SHARED
            if _SHARED is None:
                path = os.environ.get(TRACE_FILE_ENV)
                _SHARED = cls(sink=TraceSink(path) if path else None)
            return _SHARED

    @classmethod
    def forwarding_to_shared(cls, sink: TraceSink | None = None) -> TraceRecorder:
        """A new recorder whose records also go to :meth:`shared`."""
        rec = cls(sink=sink)
        rec.add_listener(cls.shared().record)
        return rec


#: environment variable naming the JSON-lines trace file of a process
TRACE_FILE_ENV = "SUGARCOAT_TRACE_FILE"
_SHARED: TraceRecorder | None = None
_SHARED_LOCK = threading.Lock()
