"""Config ⇄ ROS parameters.

:class:`ParameterBridge` declares every scalar and list field of a component's config
(nested configs with dotted names, ``limits.max``) as a ROS parameter, and keeps the two in
step: a standard ``SetParameters`` request (what ``ros2 param set`` sends) is checked
against the field's type and validators by structuring the whole new config through
cattrs; an invalid value is refused with the reason and the old value stays. Accepted
values are applied to the config after ROS stored them (post-set callback).

Parameters are declared with ``dynamic_typing`` so that an int is accepted for a float
field; the config class is the type authority. The strings ``true/false/yes/no/on/off/1/0``
are accepted for bool fields (``bool("False")`` is never used). Parameter overrides given on
the command line are ignored: the config is the source of truth.
"""

from __future__ import annotations

import array
import enum
import threading
import typing
from collections.abc import Callable, Iterator, Sequence
from typing import Any

import attrs
from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
from rclpy.parameter import Parameter

from sugarcoat.config import BaseAttrs, deep_merge, structure
from sugarcoat.errors import ConfigError

__all__ = ["ParameterBridge", "config_parameters", "nest_name"]

_SCALARS = (bool, int, float, str)
_ARRAY_TYPES = {
    bool: Parameter.Type.BOOL_ARRAY,
    int: Parameter.Type.INTEGER_ARRAY,
    float: Parameter.Type.DOUBLE_ARRAY,
    str: Parameter.Type.STRING_ARRAY,
}
_TRUE = {"true", "yes", "on", "1"}
_FALSE = {"false", "no", "off", "0"}


def _scalar_kind(tp: Any) -> type | None:
    """bool/int/float/str for a parameter-able scalar annotation, else None."""
    if tp in _SCALARS:
        return tp
    if isinstance(tp, type) and issubclass(tp, enum.Enum):
        values = {type(m.value) for m in tp}
        return values.pop() if len(values) == 1 and next(iter(values), None) in _SCALARS else None
    if typing.get_origin(tp) is typing.Literal:
        kinds = {type(a) for a in typing.get_args(tp)}
        return kinds.pop() if len(kinds) == 1 and next(iter(kinds)) in _SCALARS else None
    return None


def _list_kind(tp: Any) -> type | None:
    origin = typing.get_origin(tp)
    if origin in (list, tuple, Sequence):
        args = [a for a in typing.get_args(tp) if a is not Ellipsis]
        if len(args) == 1:
            return _scalar_kind(args[0])
    return None


def config_parameters(
    config: BaseAttrs, prefix: str = ""
) -> Iterator[tuple[str, Any, type, bool, str]]:
    """Yield ``(dotted_name, value, kind, is_list, description)`` for every parameter field."""
    cls = type(config)
    attrs.resolve_types(cls)
    for f in attrs.fields(cls):
        if not f.init:
            continue
        value = getattr(config, f.name)
        name = f"{prefix}{f.name}"
        if isinstance(value, BaseAttrs):
            yield from config_parameters(value, prefix=name + ".")
            continue
        doc = str(f.metadata.get("description", f.metadata.get("doc", "")))
        kind = _scalar_kind(f.type)
        if kind is not None:
            yield name, value, kind, False, doc
            continue
        kind = _list_kind(f.type)
        if kind is not None:
            yield name, value, kind, True, doc


def _plain(value: Any) -> Any:
    if isinstance(value, enum.Enum):
        return value.value
    if isinstance(value, array.array | tuple):
        return list(value)
    return value


def _coerce(value: Any, kind: type, is_list: bool) -> Any:
    """A ROS parameter value → data for the converter (only bool strings are coerced)."""
    value = _plain(value)
    if kind is bool and not is_list and isinstance(value, str):
        low = value.strip().lower()
        if low in _TRUE:
            return True
        if low in _FALSE:
            return False
    return value


def nest_name(name: str, value: Any) -> dict[str, Any]:
    """``nest_name('a.b', 1)`` → ``{'a': {'b': 1}}``."""
    out: dict[str, Any] = {}
    cur = out
    parts = name.split(".")
    for p in parts[:-1]:
        cur = cur.setdefault(p, {})
    cur[parts[-1]] = value
    return out


class ParameterBridge:
    """Declares a config as ROS parameters and validates/applies parameter changes.

    Args:
        node: the rclpy node.
        get_config: returns the current config instance.
        on_changed: called with the changed dotted names after a change was applied.
    """

    def __init__(
        self,
        node: Any,
        get_config: Callable[[], BaseAttrs],
        on_changed: Callable[[list[str]], None] | None = None,
    ) -> None:
        self._node = node
        self._get_config = get_config
        self._on_changed = on_changed
        self._kinds: dict[str, tuple[type, bool]] = {}
        self._pending: BaseAttrs | None = None
        self._lock = threading.Lock()
        self._registered = False
        self._syncing = False

    @property
    def names(self) -> list[str]:
        """The declared parameter names."""
        return list(self._kinds)

    def declare(self) -> None:
        """Declare every config field not yet declared, then start validating changes."""
        config = self._get_config()
        for name, value, kind, is_list, doc in config_parameters(config):
            if name in self._kinds or self._node.has_parameter(name):
                self._kinds[name] = (kind, is_list)
                continue
            value = _plain(value)
            desc = ParameterDescriptor(description=doc)
            if value is None:
                continue
            if is_list and not value:
                self._node.declare_parameter(name, _ARRAY_TYPES[kind], desc, ignore_override=True)
            else:
                desc.dynamic_typing = True
                self._node.declare_parameter(name, value, desc, ignore_override=True)
            self._kinds[name] = (kind, is_list)
        if not self._registered:
            self._node.add_on_set_parameters_callback(self._validate)
            self._node.add_post_set_parameters_callback(self._apply)
            self._registered = True

    def _candidate(self, params: list[Parameter]) -> tuple[BaseAttrs | None, str]:
        config = self._get_config()
        data = config.asdict()
        for p in params:
            if p.name not in self._kinds:
                continue
            kind, is_list = self._kinds[p.name]
            if p.type_ == Parameter.Type.NOT_SET:
                return None, f"parameter {p.name!r} cannot be undeclared"
            data = deep_merge(data, nest_name(p.name, _coerce(p.value, kind, is_list)))
        try:
            return structure(type(config), data, path="config"), ""
        except ConfigError as exc:
            reasons = "; ".join(
                f"{i.path.removeprefix('config.') if i.path else '?'}: expected {i.expected}, "
                f"got {i.got!r}"
                for i in exc.issues
            )
            return None, f"invalid value: {reasons}"

    def _validate(self, params: list[Parameter]) -> SetParametersResult:
        ours = [p for p in params if p.name in self._kinds]
        if not ours:
            return SetParametersResult(successful=True)
        new, reason = self._candidate(ours)
        if new is None:
            self._node.get_logger().warning(f"refused parameter change: {reason}")
            return SetParametersResult(successful=False, reason=reason)
        with self._lock:
            self._pending = new
        return SetParametersResult(successful=True)

    def _apply(self, params: list[Parameter]) -> None:
        names = [p.name for p in params if p.name in self._kinds]
        if not names:
            return
        with self._lock:
            new, self._pending = self._pending, None
        if new is None:
            return
        self._get_config().copy_from(new)
        if self._on_changed is not None and not self._syncing:
            self._on_changed(names)

    def set(self, names: list[str], values: list[Any]) -> tuple[bool, str]:
        """Set parameters atomically through ROS (validated as a remote change would be).

        Returns:
            (success, reason).
        """
        unknown = [n for n in names if n not in self._kinds]
        if unknown:
            return False, f"unknown parameter(s) {unknown}; known: {sorted(self._kinds)}"
        try:
            params = [self._param(n, v) for n, v in zip(names, values, strict=True)]
        except TypeError as exc:
            return False, str(exc)
        result = self._node.set_parameters_atomically(params)
        return bool(result.successful), result.reason

    def _param(self, name: str, value: Any) -> Parameter:
        value = _plain(value)
        kind, is_list = self._kinds[name]
        if is_list and isinstance(value, list) and not value:
            return Parameter(name, _ARRAY_TYPES[kind], [])
        return Parameter(name, value=value)

    def sync_from_config(self) -> None:
        """Push the current config values into the ROS parameters (after a reconfigure)."""
        config = self._get_config()
        params = [self._param(name, value) for name, value, *_ in config_parameters(config)
                  if name in self._kinds and value is not None]
        if params:
            self._syncing = True
            try:
                self._node.set_parameters_atomically(params)
            finally:
                self._syncing = False

    def close(self) -> None:
        """Stop validating (the declared parameters stay)."""
        if self._registered:
            self._node.remove_on_set_parameters_callback(self._validate)
            self._node.remove_post_set_parameters_callback(self._apply)
            self._registered = False
