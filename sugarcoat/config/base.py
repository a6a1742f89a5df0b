"""Config base classes: :class:`BaseAttrs` and :class:`BaseComponentConfig`.

A component's configuration is an attrs class (``@define(kw_only=True)``) deriving from
:class:`BaseComponentConfig`. Field descriptions go in ``metadata={"description": ...}``
(or ``"doc"``); validators from :mod:`sugarcoat.config.validators`. Instances are mutable
and checked on assignment exactly as at construction: ``cfg.speed = "fast"`` raises the same
:class:`~sugarcoat.errors.ConfigError` (type first, then the validators) as
``from_dict({"speed": "fast"})`` would, and nothing changes.

Example:
    >>> from attrs import define, field
    >>> from sugarcoat.config import BaseComponentConfig, validators
    >>> @define(kw_only=True)
    ... class DriveConfig(BaseComponentConfig):
    ...     speed: float = field(default=0.3, validator=validators.in_range(0.0, 2.0))
    >>> DriveConfig.from_dict({"speed": 1}).speed
    1.0
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from pathlib import Path
from typing import Any, NamedTuple, TypeVar

import attrs
from attrs import define, field

from sugarcoat.limits import MAX_FALLBACK_RATE_HZ, MAX_HEARTBEAT_RATE_HZ, MAX_LOOP_RATE_HZ

from .converter import structure, type_repr, unstructure
from .loader import load_config_file
from .validators import in_, rate_hz

__all__ = ["BaseAttrs", "BaseComponentConfig", "FieldInfo", "deep_merge"]

T = TypeVar("T", bound="BaseAttrs")


class FieldInfo(NamedTuple):
    """One config field as shown by ``sugar components``.

    Attributes:
        name: dotted name (``limits.max`` for nested configs).
        type_repr: the type annotation as text.
        default: the default value (``None`` when required, see ``required``).
        doc: the description from the field's metadata, or "".
        validators: the validators as text (``in_range(0, 100)``), or "".
        required: True when the field has no default.
    """

    name: str
    type_repr: str
    default: Any
    doc: str
    validators: str
    required: bool = False


def deep_merge(base: Mapping[str, Any], over: Mapping[str, Any]) -> dict[str, Any]:
    """Merge ``over`` into a copy of ``base``; nested mappings merge, other values replace."""
    out: dict[str, Any] = copy.deepcopy(dict(base))
    for key, value in over.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = deep_merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def _validator_text(v: Any) -> str:
    if v is None:
        return ""
    inner = getattr(v, "_validators", None)  # attrs.validators.and_
    if inner:
        return ", ".join(_validator_text(x) for x in inner)
    return repr(v)


def _checked_value(obj: BaseAttrs, name: str, value: Any) -> Any:
    """``value`` for field ``name`` of ``obj`` as construction would structure it, or raise."""
    fields = attrs.fields_dict(type(obj))
    f = fields.get(name)
    if f is None or not f.init:
        return value
    data = obj.asdict()
    data[f.alias or name] = value
    return getattr(structure(type(obj), data, path="config"), name)


def _wrap_setattr(own: Any) -> Any:
    def __setattr__(self: BaseAttrs, name: str, value: Any) -> None:  # noqa: N807
        own(self, name, _checked_value(self, name, value))

    __setattr__._sugarcoat_checked = True  # type: ignore[attr-defined]
    return __setattr__


@define(kw_only=True)
class BaseAttrs:
    """Base of every config class: structuring, files, updates and introspection."""

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        own = cls.__dict__.get("__setattr__")  # attrs' (validators) bypasses ours: wrap it
        if own is not None and not getattr(own, "_sugarcoat_checked", False):
            cls.__setattr__ = _wrap_setattr(own)  # type: ignore[method-assign]

    def __setattr__(self, name: str, value: Any) -> None:
        object.__setattr__(self, name, _checked_value(self, name, value))

    def asdict(self) -> dict[str, Any]:
        """Plain data (nested dicts/lists/scalars) of this config."""
        return unstructure(self)

    @classmethod
    def from_dict(cls: type[T], data: Mapping[str, Any], path: str = "config") -> T:
        """Build from plain data. Raises ConfigError listing every issue with its path."""
        return structure(cls, data, path=path)

    @classmethod
    def from_file(
        cls: type[T], file_path: str | Path, nested_root_name: str | None = None
    ) -> T:
        """Build from a YAML/TOML/JSON file (``/**`` defaults, then ``nested_root_name``)."""
        data = load_config_file(file_path, section=nested_root_name)
        return structure(cls, data, path=str(file_path) if nested_root_name is None else
                         f"{file_path}:{nested_root_name}")

    def update(self, path: str = "config", **kwargs: Any) -> None:
        """Update fields in place (nested mappings merge), validated as a whole first.

        Raises:
            ConfigError: nothing is changed when any value is invalid.
        """
        new = structure(type(self), deep_merge(self.asdict(), kwargs), path=path)
        self.copy_from(new)

    def copy_from(self, other: BaseAttrs) -> None:
        """Take every field value of ``other`` (same class), without re-validating."""
        for f in attrs.fields(type(self)):
            object.__setattr__(self, f.name, getattr(other, f.name))

    @classmethod
    def fields_info(cls, prefix: str = "") -> list[FieldInfo]:
        """Every field (nested configs flattened with dotted names) with type, default, doc."""
        attrs.resolve_types(cls)
        out: list[FieldInfo] = []
        for f in attrs.fields(cls):
            if not f.init:
                continue
            name = f"{prefix}{f.name}"
            if isinstance(f.type, type) and attrs.has(f.type) and issubclass(f.type, BaseAttrs):
                out.extend(f.type.fields_info(prefix=name + "."))
                continue
            default = f.default
            required = default is attrs.NOTHING
            if isinstance(default, attrs.Factory):  # type: ignore[arg-type]
                default = default.factory() if not default.takes_self else None
            if required:
                default = None
            doc = str(f.metadata.get("description", f.metadata.get("doc", "")))
            out.append(
                FieldInfo(
                    name=name,
                    type_repr=type_repr(f.type),
                    default=unstructure(default),
                    doc=doc,
                    validators=_validator_text(f.validator),
                    required=required,
                )
            )
        return out


@define(kw_only=True)
class BaseComponentConfig(BaseAttrs):
    """What every component's config has.

    Attributes:
        loop_rate: Hz of the timed run type's ``_execution_step`` (0.001..1000).
        heartbeat_rate: Hz of the status heartbeat on ``<node>/status`` (0.001..100).
        fallback_rate: Hz at which fallbacks are tried while the status is a failure
            (0.001..100). The bounds are :mod:`sugarcoat.limits`' (see SECURITY.md).
        log_level: the node's logger level: debug | info | warn | error.
    """

    loop_rate: float = field(
        default=20.0, validator=rate_hz(MAX_LOOP_RATE_HZ),
        metadata={"description": "main loop rate (Hz)"},
    )
    heartbeat_rate: float = field(
        default=4.0, validator=rate_hz(MAX_HEARTBEAT_RATE_HZ),
        metadata={"description": "status heartbeat rate (Hz)"},
    )
    fallback_rate: float = field(
        default=10.0, validator=rate_hz(MAX_FALLBACK_RATE_HZ),
        metadata={"description": "rate (Hz) of fallback attempts while failing"},
    )
    log_level: str = field(
        default="info", validator=in_(["debug", "info", "warn", "error"]),
        metadata={"description": "logger level"},
    )
