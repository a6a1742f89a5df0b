"""rclpy's private lifecycle internals: used by core/rclpy_adapter.py only, and working."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
ADAPTER = ROOT / "sugarcoat" / "core" / "rclpy_adapter.py"
#: rclpy private names Sugarcoat needs (see the adapter's docstring)
PRIVATE = {"_state_machine", "_service_change_state"}
MANGLED = re.compile(r"^_[A-Z]\w*?__\w+")  # _LifecycleNodeMixin__change_state, _Node__...


def _private_uses(path: Path) -> list[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    found = []
    for node in ast.walk(tree):
        name = None
        if isinstance(node, ast.Attribute):
            name = node.attr
        elif isinstance(node, ast.Constant) and isinstance(node.value, str):
            name = node.value  # getattr(node, "_state_machine")
        if name is not None and (name in PRIVATE or MANGLED.match(name)):
            found.append(f"{path.relative_to(ROOT)}:{node.lineno} {name}")
    return found


def test_only_the_adapter_touches_rclpy_private_names() -> None:
    sources = sorted((ROOT / "sugarcoat").rglob("*.py")) + sorted((ROOT / "cli").rglob("*.py"))
    offenders = [use for p in sources if p != ADAPTER for use in _private_uses(p)]
    assert offenders == []
    assert _private_uses(ADAPTER), "the adapter is where they are (the scan must see them)"


@pytest.mark.ros
def test_adapter_reads_states_runs_transitions_and_wraps_the_service(ros_context) -> None:
    from lifecycle_msgs.msg import Transition
    from rclpy.lifecycle import LifecycleNode, TransitionCallbackReturn
    from rclpy.node import Node

    from sugarcoat.core import rclpy_adapter as rcl

    node = LifecycleNode("adapter_probe", context=ros_context)
    plain = Node("adapter_plain", context=ros_context)
    try:
        assert rcl.current_state(node) == (1, "unconfigured")
        assert rcl.change_state(node, Transition.TRANSITION_CONFIGURE) == \
            TransitionCallbackReturn.SUCCESS
        assert rcl.state_label(node) == "inactive"
        with pytest.raises(Exception):  # noqa: B017 - rcl's error for an invalid transition
            rcl.change_state(node, Transition.TRANSITION_CONFIGURE)
        assert rcl.state_label_or(plain, not_lifecycle="n/a", destroyed="gone") == "n/a"
        seen = []

        def wrap(original):
            def callback(req, resp):
                seen.append(req.transition.id)
                return original(req, resp)
            return callback

        rcl.wrap_change_state_service(node, wrap)
        from lifecycle_msgs.srv import ChangeState

        req = ChangeState.Request()
        req.transition.id = Transition.TRANSITION_ACTIVATE
        resp = node._service_change_state.callback(req, ChangeState.Response())  # noqa: SLF001
        assert seen == [Transition.TRANSITION_ACTIVATE] and resp.success
        assert rcl.current_state(node) == (3, "active")
    finally:
        node.destroy_node()
        plain.destroy_node()
