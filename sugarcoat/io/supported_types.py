"""The SupportedType base class and the type registry (no rclpy at import).

A :class:`SupportedType` binds a ROS message class to two conversions: ``convert``
(Python/numpy data → message, used by publishers and the ``publish_message`` action) and
``decode`` (message → Python data, used by subscription callbacks). The built-in types
live in :mod:`sugarcoat.io.types` and are registered on first use of the registry.

Example:
    >>> from sugarcoat.io import get_type
    >>> get_type("Float32").convert(1.5).data
    1.5
"""

from __future__ import annotations

import difflib
import importlib
import re
from collections.abc import Callable, Mapping
from typing import Any, ClassVar, overload

from sugarcoat.errors import TypeRegistryError
from sugarcoat.io.introspection import (
    FieldInfo,
    field_type,
    is_msg_class,
    msg_class_from_name,
    ros_name_of,
)
from sugarcoat.io.msg_dict import MessageConversionError, msg_from_dict, msg_to_dict

__all__ = [
    "FieldInfo",
    "MessageConversionError",
    "SupportedType",
    "field_type",
    "get_type",
    "list_types",
    "msg_class_from_name",
    "msg_from_dict",
    "msg_to_dict",
    "register_type",
    "set_frame_id",
    "unregister_type",
]

_NAME_RE = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")


def set_frame_id(msg: Any, frame_id: str) -> None:
    """Set ``msg.header.frame_id`` when the message has a header."""
    header = getattr(msg, "header", None)
    if header is not None and hasattr(header, "frame_id"):
        if not isinstance(frame_id, str):
            raise MessageConversionError("frame_id must be a string", path="frame_id",
                                         expected="str", got=frame_id)
        header.frame_id = frame_id


class SupportedType:
    """Base class of every supported message type.

    Subclasses set ``_ros_type`` and override ``_convert`` (non-dict Python data →
    message) and ``decode`` (message → Python data). ``convert`` itself already accepts
    a ready message instance (returned as is) and a dict of the message's fields.

    Attributes:
        _ros_type: the ROS message class.
        _python_form: a short description of the decoded data (see ``python_form()``).
        callback: the ``GenericCallback`` subclass that decodes this type on a
            subscription; ``None`` means ``GenericCallback`` (which calls ``decode``).
    """

    _ros_type: ClassVar[type | None] = None
    _python_form: ClassVar[str | None] = None
    callback: ClassVar[type | None] = None

    @classmethod
    def get_ros_type(cls) -> type:
        """The ROS message class this type wraps."""
        if cls._ros_type is None:
            raise TypeRegistryError(f"{cls.__name__} sets no _ros_type")
        return cls._ros_type

    @classmethod
    def ros_name(cls) -> str:
        """The full ROS name, e.g. ``std_msgs/msg/Float32``."""
        return ros_name_of(cls.get_ros_type())

    @classmethod
    def type_name(cls) -> str:
        """The registered name (``Float32``), else the full ROS name."""
        name = _NAMES.get(cls)
        return name if name is not None else cls.ros_name()

    @classmethod
    def python_form(cls) -> str:
        """A short plain-text description of the decoded Python data (for listings)."""
        if cls._python_form:
            return cls._python_form
        return f"the {cls.ros_name()} message (in: a message or a dict of its fields)"

    @classmethod
    def convert(cls, output: Any, *, frame_id: str | None = None, **kwargs: Any) -> Any:
        """Python data → ROS message.

        Args:
            output: a ready message instance (passes through), a dict of the message's
                fields (nested), or the type's own Python form (see the subclass).
            frame_id: when given, set on the message's header (if it has one).
            **kwargs: type-specific options (e.g. ``encoding`` for Image).

        Returns:
            The message.

        Raises:
            MessageConversionError: the data does not fit the type.
        """
        ros_type = cls.get_ros_type()
        if isinstance(output, ros_type):
            msg = output
        elif isinstance(output, Mapping):
            msg = cls._from_mapping(output, **kwargs)
        else:
            msg = cls._convert(output, **kwargs)
        if frame_id is not None:
            cls._apply_frame_id(msg, frame_id)
        return msg

    @classmethod
    def _from_mapping(cls, output: Mapping[str, Any], **kwargs: Any) -> Any:
        """A dict of message fields → message (override for a type-specific dict form)."""
        return msg_from_dict(cls.get_ros_type(), output)

    @classmethod
    def _convert(cls, output: Any, **kwargs: Any) -> Any:
        """The type's own Python form → message. The base accepts nothing else."""
        raise MessageConversionError(
            f"cannot convert {type(output).__name__} to {cls.ros_name()}",
            expected=f"a {cls.ros_name()} message or a dict of its fields",
            got=output,
        )

    @classmethod
    def _apply_frame_id(cls, msg: Any, frame_id: str) -> None:
        set_frame_id(msg, frame_id)

    @classmethod
    def decode(cls, msg: Any, **kwargs: Any) -> Any:
        """ROS message → Python data. The base returns the message itself."""
        return msg


# ---------------------------------------------------------------------------------------
# Registry
# ---------------------------------------------------------------------------------------

_REGISTRY: dict[str, type[SupportedType]] = {}
_NAMES: dict[type, str] = {}
_BY_ROS: dict[type, type[SupportedType]] = {}
_GENERIC: dict[type, type[SupportedType]] = {}
_builtins_state = {"loaded": False, "loading": False}


def _ensure_builtins() -> None:
    if _builtins_state["loaded"] or _builtins_state["loading"]:
        return
    _builtins_state["loading"] = True
    try:
        importlib.import_module("sugarcoat.io.types")
        _builtins_state["loaded"] = True
    finally:
        _builtins_state["loading"] = False


@overload
def register_type(cls: type[SupportedType]) -> type[SupportedType]: ...


@overload
def register_type(
    cls: None = None, *, name: str | None = None, replace: bool = False
) -> Callable[[type[SupportedType]], type[SupportedType]]: ...


def register_type(
    cls: type[SupportedType] | None = None, *, name: str | None = None, replace: bool = False
) -> Any:
    """Register a SupportedType under ``name`` (default: its class name).

    Usable as ``register_type(MyType)``, ``@register_type`` or
    ``@register_type(name="X", replace=True)``.

    Raises:
        TypeRegistryError: not a SupportedType with a message ``_ros_type``, a bad name,
            or the name is taken by another type and ``replace`` is false.
    """
    if cls is None:
        return lambda c: register_type(c, name=name, replace=replace)
    if not (isinstance(cls, type) and issubclass(cls, SupportedType)):
        raise TypeRegistryError("only SupportedType subclasses can be registered",
                                expected="SupportedType subclass", got=cls)
    if not is_msg_class(cls._ros_type):
        raise TypeRegistryError(
            f"{cls.__name__}._ros_type must be a ROS message class",
            path=f"{cls.__name__}._ros_type", expected="message class", got=cls._ros_type,
        )
    key = cls.__name__ if name is None else name
    if not isinstance(key, str) or not _NAME_RE.match(key):
        raise TypeRegistryError("a type name must be an identifier", expected="[A-Za-z]\\w*",
                                got=key)
    _ensure_builtins()
    old = _REGISTRY.get(key)
    if old is not None and old is not cls and not replace:
        raise TypeRegistryError(
            f"a type named {key!r} is already registered ({old.__module__}.{old.__qualname__})",
            got=key,
            hint="pass replace=True to replace it, or choose another name",
        )
    ros = cls._ros_type
    took_over = False
    if old is not None and old is not cls:
        took_over = _BY_ROS.get(old._ros_type) is old and old._ros_type is ros
        _forget(key, old)
    _REGISTRY[key] = cls
    _NAMES.setdefault(cls, key)
    if ros not in _BY_ROS or took_over:
        _BY_ROS[ros] = cls
    return cls


def _forget(key: str, cls: type[SupportedType]) -> None:
    _REGISTRY.pop(key, None)
    other_names = [k for k, c in _REGISTRY.items() if c is cls]
    if other_names:  # still registered under another name: keep its ROS mapping
        if _NAMES.get(cls) == key:
            _NAMES[cls] = other_names[0]
        return
    _NAMES.pop(cls, None)
    if _BY_ROS.get(cls._ros_type) is cls:  # type: ignore[arg-type]
        del _BY_ROS[cls._ros_type]  # type: ignore[arg-type]
        for other in _REGISTRY.values():  # another type of the same message takes over
            if other._ros_type is cls._ros_type:
                _BY_ROS[cls._ros_type] = other  # type: ignore[index]
                break


def unregister_type(name: str) -> None:
    """Remove a registered type (mainly for tests). Unknown names are an error."""
    _ensure_builtins()
    cls = _REGISTRY.get(name)
    if cls is None:
        raise TypeRegistryError(f"no type named {name!r} is registered", got=name)
    _forget(name, cls)


def list_types() -> dict[str, type[SupportedType]]:
    """Every registered type by name, sorted by name."""
    _ensure_builtins()
    return dict(sorted(_REGISTRY.items()))


def _for_msg_class(msg_class: type) -> type[SupportedType]:
    registered = _BY_ROS.get(msg_class)
    if registered is not None:
        return registered
    generic = _GENERIC.get(msg_class)
    if generic is None:
        generic = type(
            msg_class.__name__,
            (SupportedType,),
            {"_ros_type": msg_class, "__module__": __name__,
             "__doc__": f"Generic SupportedType for {ros_name_of(msg_class)}."},
        )
        _GENERIC[msg_class] = generic
    return generic


def get_type(spec: str | type) -> type[SupportedType]:
    """Resolve a type spec to a SupportedType class.

    Args:
        spec: a SupportedType subclass; a registered name (``"Float32"``); a full ROS name
            (``"std_msgs/msg/Float32"``, ``"std_msgs/Float32"``, ``"std_msgs.msg.Float32"``);
            or a ROS message class. A ROS message without a registered type gets a
            generic SupportedType (dict/instance in, message out).

    Raises:
        TypeRegistryError: unknown name (with a did-you-mean hint) or bad spec.
    """
    _ensure_builtins()
    if isinstance(spec, type):
        if issubclass(spec, SupportedType):
            return spec
        if is_msg_class(spec):
            return _for_msg_class(spec)
        raise TypeRegistryError("not a SupportedType or ROS message class", got=spec)
    if not isinstance(spec, str):
        raise TypeRegistryError("a message type must be a name or a class",
                                expected="str or class", got=spec)
    found = _REGISTRY.get(spec)
    if found is not None:
        return found
    if "/" in spec or "." in spec:
        cls = msg_class_from_name(spec)
        if not is_msg_class(cls):
            raise TypeRegistryError(
                f"{spec!r} is a service or action, not a message type", got=spec,
                hint="topics carry messages, e.g. 'std_msgs/msg/Float32'",
            )
        return _for_msg_class(cls)
    lowered = {n.lower(): n for n in _REGISTRY}
    close = difflib.get_close_matches(spec, list(_REGISTRY), n=3, cutoff=0.6)
    if spec.lower() in lowered:
        close = [lowered[spec.lower()]]
    hint = f"did you mean {', '.join(repr(c) for c in close)}?" if close else (
        "use a registered name (see `sugar types`) or a full ROS name like "
        "'std_msgs/msg/Float32'"
    )
    raise TypeRegistryError(f"unknown message type {spec!r}", got=spec, hint=hint)
