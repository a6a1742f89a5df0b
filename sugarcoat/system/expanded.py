"""The expanded view of a system (``sugar config``): one self-contained system file.

Includes merged, substitutions done, argument defaults filled, every ROS name absolute
(relative topic, service and action-server names resolved against ``launch.namespace``;
node-private ``~/`` names stay as written) and every ``config_file`` (of a component or
of a ``reconfigure``) an absolute path. The output is itself a system file without
``args`` or ``include``: it validates and runs the same as the file it came from.
"""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

import yaml

from sugarcoat.errors import SystemFileError
from sugarcoat.system.qualify import absolute_paths

__all__ = ["FORMATS", "expanded_data", "dump"]

FORMATS = ("yaml", "toml", "json")


def _absolute(name: Any, namespace: str) -> Any:
    if not isinstance(name, str) or not name or name.startswith(("/", "~")):
        return name
    ns = namespace.strip("/")
    return f"/{ns}/{name}" if ns else f"/{name}"


def _topic(value: Any, ns: str) -> Any:
    if isinstance(value, dict) and "name" in value:
        value["name"] = _absolute(value["name"], ns)
    return value


def _actions(value: Any, ns: str) -> None:
    for act in value if isinstance(value, list) else [value]:
        if isinstance(act, dict):
            if "topic" in act:
                _topic(act["topic"], ns)
            for key in ("service", "server"):
                if key in act:
                    act[key] = _absolute(act[key], ns)


def _escape(value: Any) -> Any:
    """A literal ``$(`` left by a ``$$(`` escape is written escaped again."""
    if isinstance(value, str):
        return value.replace("$(", "$$(") if "$(" in value else value
    if isinstance(value, dict):
        return {k: _escape(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_escape(v) for v in value]
    return value


def expanded_data(data: dict[str, Any], base_dir: str | Path) -> dict[str, Any]:
    """The expanded document's data, with absolute ROS names and config_file paths.

    Args:
        data: the data of an expanded, valid document.
        base_dir: the directory relative ``config_file`` paths of the top file are in.
    """
    out = _escape(copy.deepcopy(data))
    absolute_paths(out, Path(base_dir).resolve())
    ns = str((out.get("launch") or {}).get("namespace") or "")
    for topic in (out.get("topics") or {}).values():
        _topic(topic, ns)
    for comp in (out.get("components") or {}).values():
        if not isinstance(comp, dict):
            continue
        for key in ("inputs", "outputs"):
            for t in comp.get(key) or []:
                _topic(t, ns)
        for fb in (comp.get("fallbacks") or {}).values():
            if isinstance(fb, dict) and "do" in fb:
                _actions(fb["do"], ns)
    for event in (out.get("events") or {}).values():
        if isinstance(event, dict) and "do" in event:
            _actions(event["do"], ns)
    order = ("version", "name", "launch", "topics", "components", "events")
    return {**{k: out[k] for k in order if k in out},
            **{k: v for k, v in out.items() if k not in order}}


def _no_null(value: Any, path: str) -> None:
    if value is None:
        raise SystemFileError(f"a null value at {path or 'the top'} cannot be written as TOML",
                              path=path, hint="use --format yaml or json")
    if isinstance(value, dict):
        for k, v in value.items():
            _no_null(v, f"{path}.{k}" if path else str(k))
    elif isinstance(value, list):
        for i, v in enumerate(value):
            _no_null(v, f"{path}[{i}]")


def dump(data: dict[str, Any], fmt: str) -> str:
    """Render as ``yaml``, ``toml`` or ``json`` text.

    Raises:
        SystemFileError: TOML cannot hold a null value.
    """
    if fmt == "json":
        return json.dumps(data, indent=2, ensure_ascii=False) + "\n"
    if fmt == "toml":
        import tomli_w

        _no_null(data, "")
        return tomli_w.dumps(data)
    return yaml.safe_dump(data, sort_keys=False, allow_unicode=True, width=100)
