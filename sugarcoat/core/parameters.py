"""Config ⇄ ROS parameters.

:class:`ParameterBridge` declares every scalar and list field of a component's config
(nested configs with dotted names, ``limits.max``) as a ROS parameter, and keeps the two in
step: a standard ``SetParameters`` request (what ``ros2 param set`` sends) is checked
against the field's type and validators by structuring the whole new config through
cattrs; an invalid value is refused with the reason and the old value stays. Accepted
values are applied to the config after ROS stored them (post-set callback).

A parameter keeps its ROS type: a value of another type is refused (the string ``"false"``
for a bool field too), except an integer for a float field (or an integer array for a float
list), which is converted to a double before it is stored. An empty or undeclared name is
refused with the name and a did-you-mean (rclpy itself would answer success for ``""`` and
``Invalid access to undeclared parameter(s): []`` for the others). Parameter overrides given
on the command line are ignored: the config is the source of truth.
"""

from __future__ import annotations

import array
import difflib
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
_T = Parameter.Type
#: the ROS parameter types a field of each kind accepts (the first is the one stored)
_ACCEPTED_SCALAR = {bool: (_T.BOOL,), int: (_T.INTEGER,), float: (_T.DOUBLE, _T.INTEGER),
                    str: (_T.STRING,)}
_ACCEPTED_ARRAY = {bool: (_T.BOOL_ARRAY,), int: (_T.INTEGER_ARRAY,),
                   float: (_T.DOUBLE_ARRAY, _T.INTEGER_ARRAY), str: (_T.STRING_ARRAY,)}
_ARRAYS = {_T.BOOL_ARRAY, _T.INTEGER_ARRAY, _T.DOUBLE_ARRAY, _T.STRING_ARRAY, _T.BYTE_ARRAY}
_ROS_TYPE_NAMES = {_T.BOOL: "bool", _T.INTEGER: "integer", _T.DOUBLE: "double",
                   _T.STRING: "string", _T.BYTE_ARRAY: "byte array", _T.BOOL_ARRAY: "bool array",
                   _T.INTEGER_ARRAY: "integer array", _T.DOUBLE_ARRAY: "double array",
                   _T.STRING_ARRAY: "string array", _T.NOT_SET: "not set"}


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


def _type_refusal(name: str, param: Parameter, kind: type, is_list: bool) -> str:
    """Why ``param``'s ROS type does not fit a field of ``kind`` ("" when it does)."""
    accepted = (_ACCEPTED_ARRAY if is_list else _ACCEPTED_SCALAR)[kind]
    if param.type_ in accepted:
        return ""
    value = _plain(param.value)
    if is_list and param.type_ in _ARRAYS and not value:
        return ""  # an empty array of any type is an empty list
    want = f"list[{kind.__name__}]" if is_list else kind.__name__
    got = _ROS_TYPE_NAMES.get(param.type_, str(param.type_))
    shown = repr(value) if len(repr(value)) <= 80 else repr(value)[:77] + "..."
    return f"{name}: expected {want}, got {got} {shown}"


def _did_you_mean(name: str, known: list[str]) -> str:
    close = difflib.get_close_matches(name, known, n=1, cutoff=0.6)
    return f"; did you mean {close[0]!r}?" if close else ""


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
            self._node.add_pre_set_parameters_callback(self._widen)
            self._node.add_on_set_parameters_callback(self._validate)
            self._node.add_post_set_parameters_callback(self._apply)
            self._registered = True
            self._guard_services()

    def _guard_services(self) -> None:
        """Answer SetParameters[Atomically] for an empty or undeclared name ourselves."""
        from rcl_interfaces.srv import SetParameters, SetParametersAtomically

        for srv in list(getattr(self._node, "services", [])):  # the node's parameter service
            if srv.srv_type is SetParameters:
                srv.callback = self._make_guard(srv.callback, atomic=False)
            elif srv.srv_type is SetParametersAtomically:
                srv.callback = self._make_guard(srv.callback, atomic=True)

    def name_refusal(self, name: str) -> str:
        """Why a peer may not set ``name`` ("" when it may: a declared parameter)."""
        if not name:
            return "empty parameter name"
        if self._node.has_parameter(name):
            return ""
        known = sorted(set(self._kinds) | set(self._node._parameters))
        shown = name if len(name) <= 80 else name[:77] + "..."
        return f"undeclared parameter {shown!r}{_did_you_mean(name, known)}"

    def _make_guard(self, original: Callable[[Any, Any], Any], atomic: bool
                    ) -> Callable[[Any, Any], Any]:
        def guarded(req: Any, resp: Any) -> Any:
            refusals = [self.name_refusal(p.name) for p in req.parameters]
            if atomic:
                bad = [r for r in refusals if r]
                if bad:
                    resp.result = SetParametersResult(successful=False, reason="; ".join(bad))
                    return resp
                return original(req, resp)
            if not any(refusals):
                return original(req, resp)
            for p, refusal in zip(req.parameters, refusals, strict=True):
                if refusal:
                    resp.results.append(SetParametersResult(successful=False, reason=refusal))
                    continue
                one = type(req)(parameters=[p])
                sub = original(one, type(resp)())
                resp.results.extend(sub.results)
            return resp

        return guarded

    def _widen(self, params: list[Parameter]) -> list[Parameter]:
        """An integer for a float field is stored as a double (the parameter keeps its type)."""
        out = []
        for p in params:
            kind, is_list = self._kinds.get(p.name, (None, False))
            if kind is float and p.type_ == Parameter.Type.INTEGER:
                p = Parameter(p.name, Parameter.Type.DOUBLE, float(p.value))
            elif kind is float and is_list and p.type_ == Parameter.Type.INTEGER_ARRAY:
                p = Parameter(p.name, Parameter.Type.DOUBLE_ARRAY, [float(v) for v in p.value])
            out.append(p)
        return out

    def _candidate(self, params: list[Parameter]) -> tuple[BaseAttrs | None, str]:
        config = self._get_config()
        data = config.asdict()
        for p in params:
            if p.name not in self._kinds:
                continue
            kind, is_list = self._kinds[p.name]
            if p.type_ == Parameter.Type.NOT_SET:
                return None, f"parameter {p.name!r} cannot be undeclared"
            refusal = _type_refusal(p.name, p, kind, is_list)
            if refusal:
                return None, f"invalid value: {refusal}"
            data = deep_merge(data, nest_name(p.name, _plain(p.value)))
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
            hints = "".join(_did_you_mean(n, list(self._kinds)) for n in unknown[:1])
            return False, f"unknown parameter(s) {unknown}{hints}; known: {sorted(self._kinds)}"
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
            self._node.remove_pre_set_parameters_callback(self._widen)
            self._node.remove_on_set_parameters_callback(self._validate)
            self._node.remove_post_set_parameters_callback(self._apply)
            self._registered = False
