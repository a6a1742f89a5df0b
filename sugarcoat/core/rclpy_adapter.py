"""The one place that touches rclpy's private lifecycle internals, and why.

rclpy's ``LifecycleNode`` (Jazzy, rclpy 7.x) has no public API for three things Sugarcoat
needs in-process, without a service round trip to itself:

* **the current state** — ``LifecycleNode._state_machine.current_state`` (``(id, label)``
  of the rcl state machine); the public way is the ``get_state`` service, which a node
  cannot call on itself from its own executor thread;
* **running a transition and getting its callback's return code** — the name-mangled
  ``_LifecycleNodeMixin__change_state(transition_id)``; the public ``trigger_*`` raise on an
  invalid transition and exist only for the four primary transitions by name;
* **the ``change_state`` service callback** — ``_LifecycleNodeMixin__on_change_state`` and
  the service object ``_service_change_state``: an invalid request must be answered with
  ``success=False`` instead of letting rcl's error escape from spin (docs gotcha 2), so
  Sugarcoat wraps that callback;
* **letting a destroyed lifecycle node leave the graph** — the state machine
  ``_state_machine`` keeps the node's handle in use, so ``destroy_node()`` alone leaves the
  node in the ROS graph until garbage collection (a ghost another launcher of the same
  names would take for a running system): :func:`release_state_machine` first.

These names may change with rclpy; keeping them here means one module to fix (and
``tests/core/test_rclpy_adapter.py`` checks that nothing else in the package uses them).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

__all__ = [
    "change_state",
    "current_state",
    "has_lifecycle",
    "release_state_machine",
    "state_label",
    "state_label_or",
    "wrap_change_state_service",
]

ChangeStateCallback = Callable[[Any, Any], Any]
"""``callback(request, response) -> response`` of the ``<node>/change_state`` service."""


def current_state(node: Any) -> tuple[int, str]:
    """``(lifecycle_msgs State id, label)`` of a lifecycle node's current state."""
    state_id, label = node._state_machine.current_state
    return int(state_id), str(label)


def has_lifecycle(node: Any) -> bool:
    """True for a node with a lifecycle state machine (a LifecycleNode, not destroyed)."""
    return getattr(node, "_state_machine", None) is not None


def state_label(node: Any) -> str:
    """The label of the current state (``unconfigured``, ``active``...)."""
    return current_state(node)[1]


def state_label_or(node: Any, not_lifecycle: str, destroyed: str) -> str:
    """The current state's label; ``not_lifecycle`` for a node without a lifecycle,
    ``destroyed`` when its state machine is gone."""
    machine = getattr(node, "_state_machine", None)
    if machine is None:
        return not_lifecycle
    try:
        return str(machine.current_state[1])
    except Exception:  # noqa: BLE001 - a destroyed node's state machine raises
        return destroyed


def change_state(node: Any, transition_id: int) -> Any:
    """Run transition ``transition_id`` in the calling thread; the callbacks' return code.

    Raises:
        Exception: rcl's error for a transition invalid from the current state.
    """
    return node._LifecycleNodeMixin__change_state(transition_id)


def wrap_change_state_service(node: Any,
                              wrap: Callable[[ChangeStateCallback], ChangeStateCallback]
                              ) -> None:
    """Replace the ``change_state`` service callback by ``wrap(original callback)``
    (nothing when the node serves no such service)."""
    original = node._LifecycleNodeMixin__on_change_state
    service = getattr(node, "_service_change_state", None)
    if service is not None:
        service.callback = wrap(original)


def release_state_machine(node: Any) -> None:
    """Destroy a lifecycle node's state machine (call it right before ``destroy_node()``)
    so that the node really leaves the ROS graph; a no-op for other nodes."""
    machine = getattr(node, "_state_machine", None)
    release = getattr(machine, "destroy_when_not_in_use", None)
    if callable(release):
        try:
            release()
        except Exception:  # noqa: S110 - already destroyed
            pass
