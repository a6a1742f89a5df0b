"""Reading config files: YAML (safe loader), TOML and JSON, with the ``/**`` convention.

A config file is either *flat* (the config itself) or *sectioned* like a ros2 params file:
``"/**"`` holds defaults shared by every component and a section named after the
component overrides them. A section (or ``/**``) may wrap its values in ``ros__parameters``.

```yaml
/**:
  fallback_rate: 10.0
my_component:
  loop_rate: 20.0
```

A file is sectioned when it has a ``/**`` key or a key equal to the requested section;
otherwise it is flat and returned whole.
"""

from __future__ import annotations

import json
import re
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml

from sugarcoat.config.files import (
    MAX_DEPTH,
    MAX_FILE_BYTES,
    MAX_NODES,
    FileRefusedError,
    YamlTooBigError,
    read_regular_file,
    yaml_load_bounded,
)
from sugarcoat.errors import ConfigError

__all__ = ["read_data_file", "load_config_file", "SHARED_SECTION"]

SHARED_SECTION = "/**"


def _yaml_message(exc: yaml.YAMLError) -> str:
    """A YAML error without the snippet of the line PyYAML adds (file content)."""
    if isinstance(exc, yaml.MarkedYAMLError):
        mark = exc.problem_mark or exc.context_mark
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        return f"{exc.problem or exc.context or 'invalid YAML'}{where}"
    return "invalid YAML"


def read_data_file(path: str | Path) -> Any:
    """Parse a YAML/TOML/JSON file by its suffix (YAML with the safe loader).

    The same limits as system files (:mod:`sugarcoat.config.files`): a regular file only
    (FIFOs and devices refused, size checked on the open file), at most
    ``MAX_FILE_BYTES``, and for YAML at most ``MAX_NODES`` values (aliases expanded) and
    ``MAX_DEPTH`` levels, checked before anything is constructed. Error messages never
    quote the file's lines.

    Raises:
        ConfigError: unreadable or refused file, unknown suffix or parse error (with the
            file path).
    """
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix not in (".yaml", ".yml", ".toml", ".json"):
        raise ConfigError(
            "unsupported config file type",
            path=str(p),
            expected=".yaml, .yml, .toml or .json",
            got=suffix or "(no suffix)",
        )
    try:
        raw = read_regular_file(p, MAX_FILE_BYTES, what="config file")
    except FileRefusedError as exc:
        raise ConfigError(f"cannot read config file: {exc.message}", path=str(p),
                          hint=exc.hint) from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError(f"cannot read config file: not UTF-8 text (byte {exc.start})",
                          path=str(p)) from None
    try:
        if suffix in (".yaml", ".yml"):
            data = yaml_load_bounded(text, MAX_NODES, MAX_DEPTH)
            return {} if data is None else data
        if suffix == ".toml":
            data = tomllib.loads(text)
        else:
            data = json.loads(text)
    except YamlTooBigError as exc:
        raise ConfigError(f"config file too big: {exc.message} (line {exc.line}, column "
                          f"{exc.col})", path=str(p), hint=exc.hint) from None
    except yaml.YAMLError as exc:
        raise ConfigError(f"cannot parse config file: {_yaml_message(exc)}",
                          path=str(p)) from None
    except (tomllib.TOMLDecodeError, json.JSONDecodeError) as exc:
        raise ConfigError(f"cannot parse config file: {exc}", path=str(p)) from None
    except (ValueError, RecursionError) as exc:  # ints past 4300 digits, deep nesting
        what = "nesting too deep" if isinstance(exc, RecursionError) else "a value is too large"
        raise ConfigError(f"cannot parse config file: {what}", path=str(p)) from None
    _check_plain(data, str(p))
    return data


def _check_plain(data: Any, where: str) -> None:
    """TOML/JSON data: at most MAX_NODES values and MAX_DEPTH levels (iteratively)."""
    count = 0
    stack: list[tuple[Any, int]] = [(data, 0)]
    while stack:
        cur, depth = stack.pop()
        count += 1
        if count > MAX_NODES or depth > MAX_DEPTH:
            what = (f"more than {MAX_NODES} values" if count > MAX_NODES
                    else f"nesting deeper than {MAX_DEPTH} levels")
            raise ConfigError(f"config file too big: {what}", path=where)
        if isinstance(cur, dict):
            stack.extend((v, depth + 1) for v in cur.values())
        elif isinstance(cur, list):
            stack.extend((v, depth + 1) for v in cur)


def _kind(value: Any) -> str:
    """What a value is, without quoting it (it may be the content of any file)."""
    return {str: "a string", list: "a list", int: "an integer", float: "a number",
            bool: "a boolean"}.get(type(value), f"a {type(value).__name__}")


_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]{0,127}")


def _check_keys(mapping: Mapping[Any, Any], where: str) -> None:
    """Every key is a parameter or section name (an identifier, ``/**``).

    A file whose keys are not names (``/etc/shadow`` through a symlink reads as a map of
    ``root:$6$...`` keys) is refused whole, and none of its keys is quoted.
    """
    bad = sum(1 for k in mapping if not (isinstance(k, str) and (
        k in (SHARED_SECTION, "ros__parameters") or _NAME.fullmatch(k))))
    if bad:
        raise ConfigError(
            f"not a config file: {bad} of its {len(mapping)} keys are not parameter names",
            path=where, hint="keys are names such as loop_rate (the file's content is not "
                             "shown)")


def _unwrap(section: Any, where: str) -> dict[str, Any]:
    if section is None:
        return {}
    if not isinstance(section, Mapping):
        raise ConfigError(f"config section must be a mapping, not {_kind(section)}",
                          path=where)
    if set(section) == {"ros__parameters"}:
        return _unwrap(section["ros__parameters"], f"{where}.ros__parameters")
    _check_keys(section, where)
    return dict(section)


def load_config_file(path: str | Path, section: str | None = None) -> dict[str, Any]:
    """Read a config file and return the config for ``section``.

    Args:
        path: a ``.yaml``/``.yml``/``.toml``/``.json`` file.
        section: the component name; ``None`` gives the shared ``/**`` part (or the whole
            file when it is flat).

    Returns:
        ``/**`` defaults deep-merged with the section (sectioned file), or the whole file.

    Raises:
        ConfigError: unreadable/unparsable file or a section that is not a mapping.
    """
    from .base import deep_merge

    data = read_data_file(path)
    if not isinstance(data, Mapping):
        raise ConfigError(f"config file must hold a mapping, not {_kind(data)}",
                          path=str(path),
                          hint="a config file is a map of parameter names to values")
    _check_keys(data, str(path))
    sectioned = SHARED_SECTION in data or (section is not None and section in data)
    if not sectioned:
        return _unwrap(data, str(path))
    shared = _unwrap(data.get(SHARED_SECTION), f"{path}:{SHARED_SECTION}")
    own = _unwrap(data.get(section), f"{path}:{section}") if section else {}
    return deep_merge(shared, own)
