"""A system run by ``sugar run`` in a subprocess, and the verbs run against it (CliRunner)."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

from sugarcoat.cli.app import app
from typer.testing import CliRunner

from sugarcoat import testing
from sugarcoat.testing import children_of
from tests.sugar_process import SugarProcess

__all__ = ["SUGAR", "SYSTEMS", "RunningSystem", "sugar", "wait_until"]

SUGAR = str(Path(sys.executable).with_name("sugar"))
SYSTEMS = Path(__file__).parent / "systems"
_runner = CliRunner()


def sugar(*args: str) -> Any:
    """Run one verb in this process (CliRunner); the result has exit_code/stdout/stderr."""
    return _runner.invoke(app, list(args))


def wait_until(fn: Any, timeout: float, period: float = 0.2) -> Any:
    """:func:`sugarcoat.testing.wait_until` polling every ``period`` s (these predicates
    start ``sugar`` verbs or read files: no tighter loop)."""
    return testing.wait_until(fn, timeout, period)


class RunningSystem(SugarProcess):
    """``sugar run FILE --mode MODE --no-live`` in a subprocess, up until every component
    is ACTIVE (seen through ``sugar status``)."""

    def __init__(self, file: Path, mode: str, log: Path, name: str = "control_demo") -> None:
        self.file = file
        self.mode = mode
        self.name = name
        super().__init__([SUGAR, "run", str(file), "--mode", mode, "--no-live"], log)
        self.children: set[int] = set()

    def wait_active(self, timeout: float = 40.0) -> dict[str, Any]:
        """The state once every component is active (else AssertionError with the log)."""
        def ready() -> Any:
            assert self.proc.poll() is None, f"sugar run ended: {self.output()}"
            self.children.update(children_of(self.proc.pid))
            res = sugar("status", self.name, "--format", "json", "--timeout", "2")
            if res.exit_code != 0:
                return None
            state = json.loads(res.stdout)
            comps = [c for h in state["hosts"].values() for c in h["components"]]
            return state if comps and all(c["lifecycle_state"] == "active"
                                          for c in comps) else None

        state = wait_until(ready, timeout)
        assert state is not None, f"not active in {timeout} s: {self.output()}"
        self.children.update(children_of(self.proc.pid))
        return state

