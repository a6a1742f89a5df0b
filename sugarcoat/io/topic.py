"""Topic: a ROS topic name bound to a SupportedType and a QoS (no rclpy at import)."""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Mapping
from typing import Any

import attrs

from sugarcoat.errors import TopicError, TypeRegistryError
from sugarcoat.io.qos import QoSConfig
from sugarcoat.io.supported_types import SupportedType, get_type

__all__ = ["Topic", "register_condition_builders", "validate_topic_name"]

_condition_builders: dict[str, Callable[[Any], Any]] = {}


def register_condition_builders(msg_root: Callable[[Any], Any],
                                leaf: Callable[[Any], Any]) -> None:
    """Install the condition algebra behind ``topic.msg.data < 20`` and ``topic | cond``.

    Conditions belong to the core, a layer above (:mod:`sugarcoat.core.condition`), which
    registers its builders when it is imported; a Topic offers the operator sugar without
    importing them.

    Args:
        msg_root: ``msg_root(topic)``: the root field of ``topic.msg``.
        leaf: ``leaf(topic)``: the condition "a fresh message arrived on topic".
    """
    _condition_builders["msg"] = msg_root
    _condition_builders["leaf"] = leaf


def _condition_builder(kind: str) -> Callable[[Any], Any]:
    try:
        return _condition_builders[kind]
    except KeyError:
        raise TopicError("conditions on topics need sugarcoat.core.condition",
                         hint="import sugarcoat.core (Event, Condition) before building "
                              "conditions") from None

_SUB = r"\{(?:node|ns|namespace)\}"  # the substitutions rcl knows
_TOKEN = rf"(?:[A-Za-z_]|{_SUB})(?:[A-Za-z0-9_]|{_SUB})*"
MAX_NAME_LENGTH = 247  # rmw: 255 - 8
_NAME_RE = re.compile(rf"^(?:~(?:/{_TOKEN})*|/?{_TOKEN}(?:/{_TOKEN})*)$")
_RULES = (
    "a ROS topic name is tokens of letters, digits and '_' separated by '/', none starting "
    "with a digit; it may start with '/' (absolute) or '~' (private), must not end with '/' "
    "nor contain '//'; the substitutions {node}, {ns} and {namespace} are allowed"
)


def validate_topic_name(name: Any, *, path: str = "name") -> str:
    """Check a topic name against ROS 2's rules (as rcl does, without rclpy).

    Raises:
        TopicError: the name is not valid (the message says which rule it breaks).
    """
    if not isinstance(name, str):
        raise TopicError("a topic name must be a string", path=path, expected="str", got=name)
    if _NAME_RE.match(name) and len(name) <= MAX_NAME_LENGTH:
        return name
    if not name:
        why = "is empty"
    elif len(name) > MAX_NAME_LENGTH:
        why = f"is longer than {MAX_NAME_LENGTH} characters"
    elif name.endswith("/"):
        why = "ends with '/'"
    elif "//" in name:
        why = "contains '//'"
    elif "~" in name[1:]:
        why = "has '~' after the first character"
    elif bad := re.search(r"[^A-Za-z0-9_/~{}]", name):
        why = f"contains {bad.group()!r}"
    elif re.search(r"(?:^|/)[0-9]", name.lstrip("~")):
        why = "has a token starting with a digit"
    elif name.startswith("~") and not name.startswith("~/"):
        why = "has '~' not followed by '/'"
    else:
        why = "has an unknown or malformed '{}' substitution (known: node, ns, namespace)"
    raise TopicError(f"invalid topic name {name!r}: it {why}", path=path,
                     expected="a valid ROS 2 topic name", got=name, hint=_RULES)


def _check_name(inst: Any, attribute: attrs.Attribute, value: Any) -> None:
    validate_topic_name(value)


def _to_type(spec: Any) -> type[SupportedType]:
    try:
        return get_type(spec)
    except TypeRegistryError as exc:
        if exc.path is None:
            exc.path = "msg_type"
        raise


def _to_qos(value: Any) -> QoSConfig:
    return QoSConfig.from_dict(value)


def _to_timeout(value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or math.isnan(value):
        raise TopicError("data_timeout must be a number of seconds", path="data_timeout",
                         expected="float", got=value)
    return float(value)


@attrs.frozen
class Topic:
    """A topic: name, message type, QoS and how long its data stays fresh.

    Args:
        name: ROS topic name (``/battery``, ``cmd_vel``, ``~/status``).
        msg_type: a SupportedType class, a registered name (``"Float32"``), a full ROS
            name (``"std_msgs/msg/Float32"``) or a ROS message class.
        qos_profile: a :class:`QoSConfig` or a dict of its fields (default QoS if None).
        data_timeout: seconds after which the last message is stale; ≤ 0: never stale.

    Instances are immutable and hashable; use ``attrs.evolve(topic, name=...)`` to
    derive another.

    Raises:
        TopicError: bad name, QoS or timeout. TypeRegistryError: unknown ``msg_type``.
    """

    name: str = attrs.field(validator=_check_name)
    msg_type: type[SupportedType] = attrs.field(converter=_to_type)
    qos_profile: QoSConfig = attrs.field(default=None, converter=_to_qos)
    data_timeout: float = attrs.field(default=1.0, converter=_to_timeout)

    @property
    def ros_msg_type(self) -> type:
        """The ROS message class."""
        return self.msg_type.get_ros_type()

    @property
    def msg(self) -> Any:
        """The root of condition field paths: ``topic.msg.data < 20``."""
        return _condition_builder("msg")(self)

    # A Topic is a leaf of condition logic: ``topic | (other.msg.x > 1)``, ``~topic``
    # ("a fresh message arrived"); the condition module registers the builders.
    def _as_condition(self) -> Any:
        return _condition_builder("leaf")(self)

    def __and__(self, other: Any) -> Any:
        return self._as_condition() & other

    def __rand__(self, other: Any) -> Any:
        return other & self._as_condition()

    def __or__(self, other: Any) -> Any:
        return self._as_condition() | other

    def __ror__(self, other: Any) -> Any:
        return other | self._as_condition()

    def __invert__(self) -> Any:
        return ~self._as_condition()

    def to_dict(self) -> dict[str, Any]:
        """``{"name", "msg_type", "qos_profile", "data_timeout"}``; ``msg_type`` is the
        registered name, or the full ROS name for unregistered messages."""
        return {
            "name": self.name,
            "msg_type": self.msg_type.type_name(),
            "qos_profile": self.qos_profile.to_dict(),
            "data_timeout": self.data_timeout,
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], *, path: str = "topic") -> Topic:
        """Build from ``to_dict()`` output; the system-file spellings ``type`` and ``qos``
        are accepted too. Unknown keys are errors; error paths start with ``path``.

        Raises:
            TopicError, TypeRegistryError: with ``path`` pointing at the bad key.
        """
        if not isinstance(data, Mapping):
            raise TopicError("a topic must be a mapping", path=path, expected="dict", got=data)
        aliases = {"type": "msg_type", "qos": "qos_profile"}
        known = ("name", "msg_type", "qos_profile", "data_timeout")
        kwargs: dict[str, Any] = {}
        for key, value in data.items():
            canon = aliases.get(key, key)
            if canon not in known:
                raise TopicError(f"unknown topic key {key!r}", path=f"{path}.{key}",
                                 expected=" | ".join(known), got=key)
            if canon in kwargs:
                raise TopicError(f"topic key {canon!r} given twice", path=f"{path}.{key}")
            kwargs[canon] = value
        for required in ("name", "msg_type"):
            if required not in kwargs:
                raise TopicError(f"topic needs {required!r}", path=f"{path}.{required}")
        try:
            if "qos_profile" in kwargs:
                qos_key = "qos" if "qos" in data else "qos_profile"
                kwargs["qos_profile"] = QoSConfig.from_dict(kwargs["qos_profile"],
                                                            path=f"{path}.{qos_key}")
            return cls(**kwargs)
        except (TopicError, TypeRegistryError) as exc:
            if exc.path and not exc.path.startswith(path):
                key = "type" if exc.path == "msg_type" and "type" in data else exc.path
                exc.path = f"{path}.{key}"
            raise
