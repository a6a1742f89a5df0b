"""Component addresses: where a component's node lives in the ROS graph (pure, no rclpy).

A component has two names:

* its **key** in the system (``front_battery``): the handle of conditions, actions,
  ``depends_on``, ``sugar call``, the launcher's tables; unique within a system;
* its **address**: the ROS node name and namespace (``battery`` in ``/front``, fully
  qualified ``/front/battery``). Its standard services (``/front/battery/change_state``,
  ``…/execute_method``) and its ``…/status`` topic hang under the fully qualified name.

The **qualified name** ``front.battery`` is the address written relative to the launch
namespace with dots (the namespace's tokens, then the node name): what an ``include:``
under ``namespace: front`` makes of the included component ``battery``. It is spelled
with dots, never in a system file's keys (the key of that component is ``front_battery``,
an identifier usable in conditions).

Functions here check ROS's rules (rcl's ``rmw_validate_node_name`` /
``rmw_validate_namespace``): a node name is letters, digits and ``_``, not starting with
a digit, at most 255 characters; a namespace is absolute, tokens of the same characters
(a token does not start with a digit) separated by single ``/``, no trailing ``/``
(except ``/`` itself), at most 245 characters with the node name appended.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any

from sugarcoat.errors import SugarcoatError, short_repr

__all__ = [
    "AddressError",
    "ComponentAddress",
    "MAX_NODE_NAME",
    "MAX_FQN",
    "check_node_name",
    "check_namespace",
    "join_namespace",
    "parse_address",
    "address_of",
]

#: characters of a node name (rmw)
MAX_NODE_NAME = 255
#: characters of a fully qualified node name (rmw's namespace limit + the name, leaving
#: room for the longest standard service suffix ``/get_available_transitions``)
MAX_FQN = 245

_TOKEN = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


class AddressError(SugarcoatError):
    """A node name, namespace or address that ROS would refuse."""


def check_node_name(name: Any) -> str:
    """``name`` if it is a valid ROS node name.

    Raises:
        AddressError: not a string, empty, bad characters, starts with a digit, too long.
    """
    if not isinstance(name, str) or not name:
        raise AddressError("a node name must be a non-empty string", got=short_repr(name),
                           expected="letters, digits and _", hint="e.g. battery")
    if len(name) > MAX_NODE_NAME:
        raise AddressError(f"node name longer than {MAX_NODE_NAME} characters",
                           got=short_repr(name), hint="use a shorter name")
    if _TOKEN.fullmatch(name) is None:
        why = "starts with a digit" if name[0].isdigit() else \
            "may contain only letters, digits and _"
        raise AddressError(f"{short_repr(name)} is not a valid ROS node name: it {why}",
                           got=short_repr(name), expected="letters, digits and _",
                           hint="e.g. battery, front_battery")
    return name


def check_namespace(namespace: Any) -> str:
    """``namespace`` normalised to its absolute form (``""`` → ``/``, ``front`` → ``/front``).

    A relative namespace is read as relative to the root.

    Raises:
        AddressError: a token is empty (``//``, a trailing ``/``), has bad characters or
            starts with a digit; or the namespace is too long.
    """
    if not isinstance(namespace, str):
        raise AddressError("a namespace must be a string", got=short_repr(namespace),
                           hint="e.g. /robot1 or front")
    if namespace in ("", "/"):
        return "/"
    body = namespace[1:] if namespace.startswith("/") else namespace
    for token in body.split("/"):
        if _TOKEN.fullmatch(token) is None:
            what = "an empty token ('//' or a trailing '/')" if not token else \
                f"the token {short_repr(token)}" + (
                    " starts with a digit" if token[0].isdigit() else
                    " has characters other than letters, digits and _")
            raise AddressError(f"{short_repr(namespace)} is not a valid ROS namespace: "
                               f"{what}", got=short_repr(namespace),
                               hint="tokens of letters, digits and _, separated by one '/'"
                                    ", e.g. /robot1/front")
    out = "/" + body
    if len(out) > MAX_FQN:
        raise AddressError(f"namespace longer than {MAX_FQN} characters",
                           got=short_repr(namespace), hint="use a shorter namespace")
    return out


def join_namespace(*parts: str | None) -> str:
    """Namespaces joined, each relative to the ones before (``/robot``, ``front`` →
    ``/robot/front``); an absolute part restarts from the root; empty parts are skipped.

    Raises:
        AddressError: a part is not a valid namespace.
    """
    out = "/"
    for part in parts:
        if not part or part == "/":
            continue
        ns = check_namespace(part)
        out = ns if part.startswith("/") or out == "/" else out + ns
    return check_namespace(out)


@dataclass(frozen=True, order=True)
class ComponentAddress:
    """A component's node in the ROS graph: its ``namespace`` and node ``name``.

    Build it with :meth:`make` (validates, normalises the namespace); the fields are
    always valid and ``namespace`` absolute.
    """

    namespace: str
    name: str

    def __post_init__(self) -> None:
        check_node_name(self.name)
        if check_namespace(self.namespace) != self.namespace:
            raise AddressError("an address's namespace must be absolute and normalised",
                               got=self.namespace, hint="use ComponentAddress.make()")
        if len(self.fqn) > MAX_FQN:
            raise AddressError(f"fully qualified node name longer than {MAX_FQN} characters",
                               got=short_repr(self.fqn), hint="shorten the namespace or name")

    @classmethod
    def make(cls, name: str, namespace: str | None = None, base: str | None = None
             ) -> ComponentAddress:
        """The address of node ``name`` in ``namespace`` under the launch namespace ``base``.

        Raises:
            AddressError: an invalid name or namespace.
        """
        return cls(join_namespace(base, namespace), check_node_name(name))

    @property
    def fqn(self) -> str:
        """The fully qualified node name: ``/front/battery``."""
        return f"/{self.name}" if self.namespace == "/" else f"{self.namespace}/{self.name}"

    def qualified(self, base: str | None = None) -> str:
        """The qualified name relative to the launch namespace ``base``: ``front.battery``.

        Raises:
            AddressError: the address is not under ``base``.
        """
        root = join_namespace(base)
        if root == "/":
            rel = self.namespace.strip("/")
        elif self.namespace == root or self.namespace.startswith(root + "/"):
            rel = self.namespace[len(root):].strip("/")
        else:
            raise AddressError(f"{self.fqn} is not under the namespace {root}",
                               got=self.fqn, hint=f"an address under {root}/")
        return ".".join([*(rel.split("/") if rel else []), self.name])

    def service(self, suffix: str) -> str:
        """The absolute name of one of its services or topics: ``/front/battery/<suffix>``."""
        return f"{self.fqn}/{suffix}"

    @property
    def status_topic(self) -> str:
        """Its ``ComponentStatus`` heartbeat topic: ``/front/battery/status``."""
        return self.service("status")

    def __str__(self) -> str:
        return self.fqn


def parse_address(text: str, base: str | None = None) -> ComponentAddress:
    """Read an address as a user writes it.

    ``/front/battery`` (fully qualified), ``front/battery`` or ``front.battery`` (relative
    to the launch namespace ``base``), ``battery``.

    Raises:
        AddressError: not a valid address.
    """
    if not isinstance(text, str) or not text:
        raise AddressError("an address must be a non-empty string", got=short_repr(text),
                           hint="e.g. /front/battery or front.battery")
    if text.startswith("/"):
        ns, _, name = text.rpartition("/")
        return ComponentAddress.make(name, ns or "/")
    if "/" in text and "." in text:
        raise AddressError(f"{short_repr(text)} mixes '/' and '.'", got=short_repr(text),
                           hint="write /front/battery or front.battery")
    parts = text.replace(".", "/").split("/")
    return ComponentAddress.make(parts[-1], "/".join(parts[:-1]), base)


def address_of(node: Any) -> ComponentAddress:
    """The address of a node object (anything with ``get_name()`` and
    ``get_namespace()``, like an rclpy ``Node``).

    Raises:
        AddressError: what it answers is not a valid address.
    """
    ns = node.get_namespace() if hasattr(node, "get_namespace") else "/"
    return ComponentAddress.make(str(node.get_name()), str(ns or "/"))
