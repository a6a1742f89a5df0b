"""What the dashboard knows of a system from its file: graph, config fields, actions, topics.

The file is the one the launcher reports in its state (``SystemState.file``); a file this
machine cannot read (a launcher on another host) leaves the graph and the forms out, and the
live parts (state, firings, commands) still work.
"""

from __future__ import annotations

import os
import threading
from typing import Any

__all__ = ["describe_system"]

#: good descriptions kept, by (path, mtime_ns, size): the oldest goes first past this many
_CACHE_MAX = 32
_cache: dict[tuple[str, int, int], dict[str, Any]] = {}
_cache_lock = threading.Lock()


def _components(model: Any) -> dict[str, Any]:
    from sugarcoat.system.registry import default_registry

    registry = default_registry()
    out: dict[str, Any] = {}
    for name, comp in model.components.items():
        entry: dict[str, Any] = {"name": name, "type": comp.type, "config": [],
                                 "actions": [], "error": ""}
        try:
            info = registry.component(comp.type)
        except Exception as exc:  # noqa: BLE001 - shown on the page
            entry["error"] = str(exc)
            out[name] = entry
            continue
        getter = getattr(info.config_class, "fields_info", None)
        for f in getter() if callable(getter) else []:
            value = comp.config.get(f.name, f.default) if isinstance(comp.config, dict) \
                else f.default
            entry["config"].append({"name": f.name, "type": f.type_repr, "default": f.default,
                                    "value": value, "description": f.doc,
                                    "validators": f.validators})
        for a in sorted(info.actions.values(), key=lambda a: a.name):
            if a.kind == "builtin":
                continue
            entry["actions"].append({
                "name": a.name, "kind": a.kind, "description": a.description,
                "params": [{"name": p.name, "type": p.annotation, "required": p.required,
                            "default": p.default if not p.required else None}
                           for p in a.params]})
        out[name] = entry
    return out


def describe_system(path: str) -> dict[str, Any]:
    """``{graph: {dot, mermaid, svg}, components: {...}, topics: [...], error}`` of a file.

    Never raises: a problem is in ``error`` (and the parts it spoiled are empty). A good
    description is kept while the file's size and modification time stay the same; a
    failed one is never kept (the file may appear, or become valid, later: a dashboard
    started before the launcher wrote it, or on a host that mounts it late).
    """
    try:
        st = os.stat(path) if path else None
    except OSError:
        st = None
    if st is not None:
        key = (path, st.st_mtime_ns, st.st_size)
        with _cache_lock:
            hit = _cache.get(key)
        if hit is not None:
            return hit
    out = _describe(path)
    if st is not None and not out["error"]:
        with _cache_lock:
            if len(_cache) >= _CACHE_MAX:
                _cache.pop(next(iter(_cache)))
            _cache[key] = out
    return out


def _describe(path: str) -> dict[str, Any]:
    from sugarcoat.system.graph import GraphError, render_graph, to_dot, to_mermaid
    from sugarcoat.system.validate import validate_file

    out: dict[str, Any] = {"file": path, "graph": {"dot": "", "mermaid": "", "svg": ""},
                           "components": {}, "topics": [], "error": ""}
    if not path:
        out["error"] = "the launcher reports no system file"
        return out
    try:
        model = validate_file(path).model
    except Exception as exc:  # noqa: BLE001 - an unreadable file is shown, not raised
        out["error"] = f"cannot read {path}: {exc}"
        return out
    if model is None:
        out["error"] = f"{path} is not a valid system file here"
        return out
    dot = to_dot(model)
    out["graph"] = {"dot": dot, "mermaid": to_mermaid(model), "svg": ""}
    try:
        out["graph"]["svg"] = render_graph(dot, "svg").decode("utf-8", "replace")
    except GraphError as exc:
        out["graph"]["error"] = exc.message
    out["components"] = _components(model)
    seen = set()
    for t in model.all_topics():
        if t.name not in seen:
            seen.add(t.name)
            out["topics"].append({"name": t.name, "type": t.type})
    return out
