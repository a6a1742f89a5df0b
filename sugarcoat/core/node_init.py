"""A component's rclpy node, created when ROS is there: construction is ROS-free.

Upstream Sugarcoat recipes build their components *before* ``rclpy.init()`` and let the
Launcher initialise ROS. :class:`DeferredNode` (a mixin of
:class:`~sugarcoat.core.component.BaseComponent`) makes that work while the component stays
an ``rclpy.lifecycle.LifecycleNode`` (``isinstance`` checks and executors are unchanged):

* the constructor records the node's name and keyword arguments; when ROS is initialised
  (the default context, or the ``context=`` given) the node is created at once, as before;
* otherwise config, fallbacks, inputs/outputs, hosted events and actions are usable, and
  the node is created by :meth:`DeferredNode.rclpy_init_node` — the Launcher calls it (in
  its own context) at bring-up — or on the first ROS use once ``rclpy.init()`` was called
  (any rclpy attribute of the node: ``trigger_configure()``, ``start()``, adding it to an
  executor...);
* before that, ``get_name()``, ``get_namespace()``, ``get_fully_qualified_name()``,
  ``get_logger()`` and ``lifecycle_state`` (``unconfigured``) answer from what was recorded;
  any other ROS use raises :class:`NodeNotCreatedError` (an ``AttributeError`` too, so
  ``getattr(component, name, default)`` keeps working) saying what to do.
"""

from __future__ import annotations

import contextlib
import re
import threading
from collections.abc import Iterator
from typing import Any

from lifecycle_msgs.msg import State
from rclpy.lifecycle import LifecycleNode

from sugarcoat.errors import ComponentError

__all__ = [
    "DeferredNode", "NodeNotCreatedError", "ros_ready", "check_node_name", "deferring_nodes",
    "nodes_deferred",
]

_NODE_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_NAME_HINT = "a component name is a ROS node name: [A-Za-z][A-Za-z0-9_]*"
_INIT_HINT = (
    "bring it up with a Launcher (it initialises ROS), or call rclpy.init() (or pass "
    "context=) before using the component's node"
)


_defer_lock = threading.Lock()
_defer_depth = 0


@contextlib.contextmanager
def deferring_nodes() -> Iterator[None]:
    """Components built inside never create their node at construction, even with ROS up.

    A component process imports the user's script to find a component class; the
    components the script builds at module level must not become stray nodes there.
    """
    global _defer_depth
    with _defer_lock:
        _defer_depth += 1
    try:
        yield
    finally:
        with _defer_lock:
            _defer_depth -= 1


def nodes_deferred() -> bool:
    """True inside :func:`deferring_nodes`."""
    return _defer_depth > 0


class NodeNotCreatedError(ComponentError, AttributeError):
    """A ROS attribute of a component whose node does not exist yet (ROS not initialised)."""


def ros_ready(context: Any = None) -> bool:
    """True when ``context`` (None: rclpy's default context) is initialised."""
    if context is None:
        from rclpy.utilities import get_default_context

        context = get_default_context()
    try:
        return bool(context.ok())
    except Exception:  # noqa: BLE001 - not a context
        return False


def check_node_name(name: Any) -> str:
    """The name if it is a valid ROS node name, else ComponentError (no rclpy needed)."""
    if not isinstance(name, str) or not _NODE_NAME.fullmatch(name) or len(name) > 255:
        raise ComponentError(
            f"cannot create component {name!r}: not a valid ROS node name",
            path=str(name), expected="[A-Za-z_][A-Za-z0-9_]*", got=name, hint=_NAME_HINT,
        )
    return name


class DeferredNode:
    """Mixin (before ``LifecycleNode`` in the MRO): the node is created on demand.

    Call :meth:`_record_node` first thing in ``__init__`` and :meth:`_node_created` is
    called once the node exists (override it to finish the ROS side).
    """

    _node_state: str
    _node_name: str
    _node_kwargs: dict[str, Any]
    _node_lock: threading.RLock

    def _record_node(self, name: str, kwargs: dict[str, Any]) -> None:
        self._node_state = "none"  # none | creating | ready | destroyed
        self._node_name = name
        self._node_kwargs = dict(kwargs)
        self._node_lock = threading.RLock()

    @property
    def has_ros_node(self) -> bool:
        """True once the rclpy node exists (and until it is destroyed)."""
        return self.__dict__.get("_node_state") == "ready"

    def rclpy_init_node(self, context: Any = None, **node_kwargs: Any) -> Any:
        """Create the rclpy node now (idempotent); returns the component.

        Args:
            context: the rclpy context (None: the one given at construction, else the
                default context).
            **node_kwargs: further ``rclpy`` node keyword arguments (override the
                constructor's).

        Raises:
            ComponentError: ROS is not initialised in that context, the name is not a
                valid node name, or the component was destroyed.
        """
        with self._node_lock:
            if self._node_state == "ready":
                return self
            if self._node_state == "destroyed":
                raise ComponentError(
                    f"component {self._node_name!r} was destroyed", path=self._node_name,
                    hint="build a new component",
                )
            kwargs = dict(self._node_kwargs)
            kwargs.update(node_kwargs)
            if context is not None:
                kwargs["context"] = context
            ctx = kwargs.get("context")
            if not ros_ready(ctx):
                raise ComponentError(
                    f"cannot create the node of component {self._node_name!r}: ROS is not "
                    "initialised", path=self._node_name, hint=_INIT_HINT,
                )
            self._node_state = "creating"
            try:
                LifecycleNode.__init__(self, self._node_name, **kwargs)  # type: ignore[arg-type]
            except Exception as exc:  # noqa: BLE001 - say what is wrong, in our family
                self._node_state = "none"
                not_init = not ros_ready(ctx) or "init" in str(exc).lower()
                raise ComponentError(
                    f"cannot create component {self._node_name!r}: "
                    f"{type(exc).__name__}: {exc}",
                    path=self._node_name,
                    hint="call rclpy.init() (or pass context=) before building components"
                    if not_init else _NAME_HINT,
                ) from exc
            self._node_kwargs = kwargs
            self._node_state = "ready"
            self._node_created()
            return self

    def _node_created(self) -> None:
        """Hook: the node was just created."""

    def _forget_node(self) -> None:
        """The node is gone (destroyed): no ROS use any more."""
        self.__dict__["_node_state"] = "destroyed"

    def __getattr__(self, name: str) -> Any:
        # only called for attributes that do not exist: rclpy's, before the node is made
        d = self.__dict__
        if name.startswith("__") or d.get("_node_state") != "none":
            raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")
        if ros_ready(d["_node_kwargs"].get("context")) and not nodes_deferred():
            self.rclpy_init_node()
            return getattr(self, name)
        raise NodeNotCreatedError(
            f"component {d['_node_name']!r} has no ROS node yet (needed for {name!r})",
            path=d["_node_name"], hint=_INIT_HINT,
        )

    # --- answered before the node exists -------------------------------------------------
    @property
    def node_name(self) -> str:
        """The node's name (upstream's ``component.node_name``), before the node exists too."""
        return self.get_name()

    def get_name(self) -> str:
        if self.has_ros_node:
            return super().get_name()  # type: ignore[misc]
        return self._node_name

    def get_namespace(self) -> str:
        if self.has_ros_node:
            return super().get_namespace()  # type: ignore[misc]
        ns = str(self._node_kwargs.get("namespace") or "").strip("/")
        return f"/{ns}"

    def get_fully_qualified_name(self) -> str:
        if self.has_ros_node:
            return super().get_fully_qualified_name()  # type: ignore[misc]
        ns = self.get_namespace().rstrip("/")
        return f"{ns}/{self._node_name}"

    def get_logger(self) -> Any:
        if self.has_ros_node:
            return super().get_logger()  # type: ignore[misc]
        from rclpy.logging import get_logger

        ns = self.get_namespace().strip("/").replace("/", ".")
        return get_logger(f"{ns}.{self._node_name}" if ns else self._node_name)

    @property
    def lifecycle_state(self) -> str:
        """``unconfigured``, ``inactive``, ``active``, ``finalized`` (or a transition label)."""
        if self.has_ros_node:
            return super().lifecycle_state  # type: ignore[misc]
        return "finalized" if self.__dict__.get("_node_state") == "destroyed" else "unconfigured"

    @property
    def lifecycle_state_id(self) -> int:
        """The lifecycle_msgs State id of the current state."""
        if self.has_ros_node:
            return super().lifecycle_state_id  # type: ignore[misc]
        if self.__dict__.get("_node_state") == "destroyed":
            return State.PRIMARY_STATE_FINALIZED
        return State.PRIMARY_STATE_UNCONFIGURED
