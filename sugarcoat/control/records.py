"""Conversions between the launcher's view and the control-plane messages (no rclpy import).

A firing travels as an ``EventFiring`` whose ``record_json`` is the trace record
(:meth:`sugarcoat.core.trace.TraceRecord.to_dict`) capped at
:data:`~sugarcoat.control.names.MAX_RECORD` bytes; a state travels as a ``SystemState``.
Clients turn both back into plain dicts (:func:`firing_to_dict`, :func:`state_to_dict`),
which is what ``sugar ... --format json`` prints.
"""

from __future__ import annotations

import json
import math
from typing import Any

from sugarcoat.control.names import MAX_MESSAGE, MAX_RECORD
from sugarcoat.core.formatting import short_value

__all__ = [
    "record_json",
    "fill_firing",
    "firing_to_dict",
    "fill_state",
    "state_to_dict",
    "short_value",
    "short_text",
]


def record_json(record: Any) -> str:
    """The JSON of a trace record (or its dict), at most :data:`MAX_RECORD` bytes (a
    record's own line when it fits: made once, shared with the trace file)."""
    if not isinstance(record, dict):
        try:
            line = record.json_line()
        except (AttributeError, TypeError, ValueError):
            line = None
        if line is not None and len(line) <= MAX_RECORD:  # ASCII: characters are bytes
            return line
    data = record if isinstance(record, dict) else record.to_dict()
    text = json.dumps(data, sort_keys=True, default=str)
    if len(text.encode("utf-8")) <= MAX_RECORD:
        return text
    data = dict(data)
    size = len(json.dumps(data.get("values", {}), default=str))
    data["values"] = {"_truncated": f"values of {size} bytes left out"}
    text = json.dumps(data, sort_keys=True, default=str)
    if len(text.encode("utf-8")) <= MAX_RECORD:
        return text
    data["actions"] = [
        {**a, "message": str(a.get("message", ""))[:200]} for a in data.get("actions", [])
    ][:50]
    text = json.dumps(data, sort_keys=True, default=str)
    if len(text.encode("utf-8")) <= MAX_RECORD:
        return text
    return json.dumps({"event": str(data.get("event", ""))[:200], "time": data.get("time"),
                       "ok": data.get("ok"), "_truncated": "record too large"})


def fill_firing(msg: Any, record: Any, system: str, host: str) -> Any:
    """Fill an ``EventFiring`` from a trace record (or its dict); returns ``msg``."""
    if isinstance(record, dict):
        event, owner = record.get("event", ""), record.get("owner", "")
        t, ok = record.get("time", 0.0), record.get("ok", True)
    else:  # a TraceRecord: no to_dict() when its JSON line is already made
        event, owner, t, ok = record.event, record.owner, record.time, record.ok
    msg.system = system
    msg.host = host
    msg.event = str(event)[:256]
    msg.owner = str(owner)[:256]
    msg.time = float(t) if isinstance(t, int | float) and math.isfinite(t) else 0.0
    msg.ok = bool(ok)
    msg.record_json = record_json(record)
    return msg


def firing_to_dict(msg: Any) -> dict[str, Any]:
    """An ``EventFiring`` as the trace record's dict (plus ``system`` and ``host``)."""
    try:
        data = json.loads(msg.record_json) if msg.record_json else {}
    except ValueError:
        data = {}
    if not isinstance(data, dict):
        data = {}
    data.setdefault("event", msg.event)
    data.setdefault("owner", msg.owner)
    data.setdefault("time", msg.time)
    data.setdefault("ok", msg.ok)
    data.setdefault("values", {})
    data.setdefault("actions", [])
    data["system"] = msg.system
    data["host"] = msg.host
    return data


def fill_state(msg: Any, component_msg: type, head: dict[str, Any],
               components: dict[str, Any]) -> Any:
    """Fill a ``SystemState``: ``head`` has the system fields, ``components`` maps names
    to ``ComponentInfo``-like rows (``health_message`` optional); returns ``msg``."""
    for key in ("system", "host", "file", "mode", "phase"):
        setattr(msg, key, str(head.get(key, "")))
    msg.start_time = float(head.get("start_time", 0.0))
    msg.stamp = float(head.get("stamp", 0.0))
    msg.seq = int(head.get("seq", 0))
    msg.pid = int(head.get("pid", 0))
    msg.events = [str(e) for e in head.get("events", [])]
    msg.firings = int(head.get("firings", 0))
    rows = []
    for name, info in components.items():
        row = component_msg()
        row.name = name
        row.host = str(getattr(info, "host", "") or head.get("host", ""))
        row.lifecycle_state = str(info.lifecycle_state)
        row.health = str(info.health)
        row.health_message = str(getattr(info, "health_message", "") or "")[:MAX_MESSAGE]
        row.restarts = max(0, int(info.restarts))
        row.pid = int(info.pid or 0)
        row.phase = str(info.phase)
        age = info.heartbeat_age
        row.heartbeat_age = float(age) if age is not None else -1.0
        row.errors = max(0, int(getattr(info, "errors", 0) or 0))
        row.node = str(getattr(info, "node", "") or "")
        rows.append(row)
    msg.components = rows
    return msg


def state_to_dict(msg: Any) -> dict[str, Any]:
    """A ``SystemState`` as a plain dict (``components``: a list of dicts)."""
    return {
        "system": msg.system,
        "host": msg.host,
        "file": msg.file,
        "mode": msg.mode,
        "phase": msg.phase,
        "start_time": msg.start_time,
        "stamp": msg.stamp,
        "seq": int(msg.seq),
        "pid": int(msg.pid),
        "events": list(msg.events),
        "firings": int(msg.firings),
        "components": [
            {
                "name": c.name,
                "host": c.host,
                "lifecycle_state": c.lifecycle_state,
                "health": c.health,
                "health_message": c.health_message,
                "restarts": int(c.restarts),
                "pid": int(c.pid) or None,
                "phase": c.phase,
                "heartbeat_age": None if c.heartbeat_age < 0 else round(c.heartbeat_age, 3),
                "errors": int(c.errors),
                "node": c.node,
            }
            for c in msg.components
        ],
    }


def short_text(values: Any, limit: int = 60) -> str:
    """A one-line JSON of ``values`` (short floats), cut at ``limit`` characters."""
    text = json.dumps(short_value(values), default=str, sort_keys=True)
    return text if len(text) <= limit else text[: limit - 3] + "..."
