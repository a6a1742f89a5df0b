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
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml

from sugarcoat.errors import ConfigError

__all__ = ["read_data_file", "load_config_file", "SHARED_SECTION"]

SHARED_SECTION = "/**"


def read_data_file(path: str | Path) -> Any:
    """Parse a YAML/TOML/JSON file by its suffix (YAML with ``yaml.safe_load``).

    Raises:
        ConfigError: unreadable file, unknown suffix or parse error (with the file path).
    """
    p = Path(path)
    suffix = p.suffix.lower()
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(f"cannot read config file: {exc.strerror}", path=str(p)) from None
    try:
        if suffix in (".yaml", ".yml"):
            return yaml.safe_load(text) or {}
        if suffix == ".toml":
            return tomllib.loads(text)
        if suffix == ".json":
            return json.loads(text)
    except (yaml.YAMLError, tomllib.TOMLDecodeError, json.JSONDecodeError) as exc:
        raise ConfigError(f"cannot parse config file: {exc}", path=str(p)) from None
    raise ConfigError(
        "unsupported config file type",
        path=str(p),
        expected=".yaml, .yml, .toml or .json",
        got=suffix or "(no suffix)",
    )


def _unwrap(section: Any, where: str) -> dict[str, Any]:
    if section is None:
        return {}
    if not isinstance(section, Mapping):
        raise ConfigError("config section must be a mapping", path=where, got=section)
    if set(section) == {"ros__parameters"}:
        return _unwrap(section["ros__parameters"], f"{where}.ros__parameters")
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
        raise ConfigError("config file must hold a mapping", path=str(path), got=data)
    sectioned = SHARED_SECTION in data or (section is not None and section in data)
    if not sectioned:
        return _unwrap(data, str(path))
    shared = _unwrap(data.get(SHARED_SECTION), f"{path}:{SHARED_SECTION}")
    own = _unwrap(data.get(section), f"{path}:{section}") if section else {}
    return deep_merge(shared, own)
