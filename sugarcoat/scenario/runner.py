"""Run scenarios (offline or live) and collect their results.

:func:`run_scenario` loads a scenario (raising located errors), runs it, and checks every
step expectation at its time and every final expectation at the end.
"""

from __future__ import annotations

import os
import time
from typing import Any

import attrs

from sugarcoat.scenario.expect import CheckResult, check
from sugarcoat.scenario.load import LoadedScenario, load_scenario
from sugarcoat.scenario.model import Step
from sugarcoat.scenario.observed import Observed

__all__ = ["ScenarioResult", "check_all", "run_loaded", "run_scenario"]


@attrs.define
class ScenarioResult:
    """The outcome of one scenario.

    Attributes:
        name: the scenario's title.
        file: the scenario file.
        mode: ``offline`` or ``live``.
        ok: every expectation passed and the run had no error.
        seconds: wall-clock time the run took.
        virtual: the scenario's duration (seconds of system time).
        checks: every expectation's result, in time order.
        errors: problems of the run itself (an exception in a driver...).
    """

    name: str
    file: str
    mode: str
    ok: bool
    seconds: float
    virtual: float
    checks: list[CheckResult] = attrs.Factory(list)
    errors: list[str] = attrs.Factory(list)

    @property
    def failures(self) -> list[CheckResult]:
        """The failed checks."""
        return [c for c in self.checks if not c.ok]

    def to_dict(self) -> dict[str, Any]:
        """JSON-friendly form."""
        return {"name": self.name, "file": self.file, "mode": self.mode, "ok": self.ok,
                "seconds": round(self.seconds, 6), "duration": self.virtual,
                "checks": [c.to_dict() for c in self.checks], "errors": list(self.errors)}


def check_all(loaded: LoadedScenario, final: Observed,
              steps: list[tuple[Step, Observed]], slack: float = 0.0) -> list[CheckResult]:
    """Every step expectation (at its time) and final expectation (at the end); ``slack``
    seconds later for live runs (delivery latency)."""
    sc = loaded.scenario
    out: list[CheckResult] = []
    for step, obs in steps:
        for exp in step.expect or []:
            out.append(check(exp, obs, loaded.system, step.at, slack))
    end = sc.end_time()
    for exp in sc.expect:
        out.append(check(exp, final, loaded.system, end, slack))
    return out


def run_loaded(loaded: LoadedScenario, live: bool = False, **live_kwargs: Any
               ) -> ScenarioResult:
    """Run a loaded scenario offline (default) or against the real system."""
    started = time.perf_counter()
    if live:
        from sugarcoat.scenario.live import run_live

        final, steps = run_live(loaded, **live_kwargs)
    else:
        from sugarcoat.scenario.offline import run_offline

        final, steps = run_offline(loaded)
    checks = check_all(loaded, final, steps, loaded.scenario.live.tolerance if live else 0.0)
    sc = loaded.scenario
    ok = all(c.ok for c in checks) and not final.errors
    return ScenarioResult(sc.title, sc.file, "live" if live else "offline", ok,
                          time.perf_counter() - started, sc.end_time(), checks,
                          list(final.errors))


def run_scenario(path: str | os.PathLike[str], system: str | None = None,
                 live: bool = False, **live_kwargs: Any) -> ScenarioResult:
    """Load and run one scenario file.

    Raises:
        UnreadableFileError: a file cannot be read.
        ScenarioError: the scenario (or its system) is invalid, with diagnostics.
    """
    return run_loaded(load_scenario(path, system), live=live, **live_kwargs)
