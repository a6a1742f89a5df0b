"""The Launcher serves every internal event kind there is (none listed without a handler)."""

from __future__ import annotations

from sugarcoat.launch import Launcher
from sugarcoat.protocol.events import KINDS


def test_the_launcher_has_one_handler_per_kind() -> None:
    served = [h.kind for h in Launcher(name="kinds_case")._event_handlers()]
    assert sorted(served) == sorted(KINDS)
