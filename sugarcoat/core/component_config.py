"""A component's configuration: its config class, the initial config, the file merge.

What :class:`~sugarcoat.core.component.BaseComponent` does with ``config=`` /
``config_file=``, as functions of the class and the config (no node needed).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from rclpy.logging import LoggingSeverity

from sugarcoat.config import BaseComponentConfig, deep_merge, load_config_file, structure
from sugarcoat.errors import ConfigError
from sugarcoat.protocol.component_types import annotated_config

__all__ = [
    "LOG_SEVERITIES",
    "annotated_config_class",
    "initial_config",
    "load_config_file_into",
]

LOG_SEVERITIES = {
    "debug": LoggingSeverity.DEBUG,
    "info": LoggingSeverity.INFO,
    "warn": LoggingSeverity.WARN,
    "error": LoggingSeverity.ERROR,
}
"""``config.log_level`` → rclpy logger severity."""


def annotated_config_class(cls: type) -> type[BaseComponentConfig]:
    """The annotation of ``__init__``'s ``config`` parameter, from the nearest class of
    the MRO that annotates it, else BaseComponentConfig (see
    :func:`sugarcoat.protocol.component_types.annotated_config`)."""
    found = annotated_config(cls, lambda c: issubclass(c, BaseComponentConfig))
    return found if found is not None else BaseComponentConfig


def initial_config(component_cls: Any, config: Any
                   ) -> tuple[BaseComponentConfig, dict[str, Any]]:
    """``(config, explicit keys)`` of a component built with ``config=``.

    Args:
        component_cls: the component's class (its ``config_class()`` structures a dict).
        config: None, a dict for the config class, or an instance of it.

    Raises:
        ConfigError: ``config`` is none of these.
    """
    cfg_cls = component_cls.config_class()
    if config is None:
        return cfg_cls(), {}
    if isinstance(config, Mapping):
        return structure(cfg_cls, config, path="config"), dict(config)
    if isinstance(config, cfg_cls):
        defaults = cfg_cls().asdict()
        return config, {k: v for k, v in config.asdict().items() if defaults.get(k) != v}
    raise ConfigError(
        f"config of {component_cls.__name__} must be a {cfg_cls.__name__}",
        path="config", expected=cfg_cls.__name__, got=type(config).__name__,
    )


def load_config_file_into(config: BaseComponentConfig, explicit: Mapping[str, Any],
                          config_file: str | Path, section: str) -> None:
    """Update ``config`` from ``config_file`` (``/**`` + ``section``); ``explicit`` wins."""
    data = load_config_file(config_file, section=section)
    merged = deep_merge(deep_merge(config.asdict(), data), dict(explicit))
    config.copy_from(structure(type(config), merged, path=str(config_file)))
