"""The pytest plugin (entry point ``pytest11``): each ``*.scenario.yaml`` is one test item.

``pytest`` then runs scenarios beside the user's own tests, offline by default;
``--scenario-live`` runs them against the real system (as ``sugar test --live``). A
failing scenario reports the same diff as ``sugar test``; an invalid one its located
errors (FILE:LINE:COL). Only imported by pytest.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

__all__ = ["ScenarioFailure", "ScenarioFile", "ScenarioItem"]

_SUFFIXES = (".scenario.yaml", ".scenario.yml")


class ScenarioFailure(Exception):
    """A scenario ran and an expectation failed (carries the result)."""

    def __init__(self, result: Any) -> None:
        super().__init__(result.name)
        self.result = result


def pytest_addoption(parser: pytest.Parser) -> None:
    group = parser.getgroup("sugarcoat scenarios")
    group.addoption("--scenario-live", action="store_true", default=False,
                    help="run *.scenario.yaml against the real system (sugar test --live)")


def pytest_collect_file(parent: pytest.Collector, file_path: Path) -> pytest.Collector | None:
    if file_path.name.endswith(_SUFFIXES):
        return ScenarioFile.from_parent(parent, path=file_path)
    return None


class ScenarioFile(pytest.File):
    """A scenario file: one item."""

    def collect(self) -> Any:
        name = self.path.name
        for suffix in _SUFFIXES:
            name = name.removesuffix(suffix)
        yield ScenarioItem.from_parent(self, name=name)


class ScenarioItem(pytest.Item):
    """Runs one scenario."""

    def runtest(self) -> None:
        from sugarcoat.scenario.runner import run_scenario

        live = bool(self.config.getoption("--scenario-live", default=False))
        result = run_scenario(self.path, live=live)
        if not result.ok:
            raise ScenarioFailure(result)

    def repr_failure(self, excinfo: pytest.ExceptionInfo[BaseException],
                     style: Any = None) -> Any:
        from sugarcoat.scenario.model import ScenarioError
        from sugarcoat.scenario.report import failure_text, summary_line
        from sugarcoat.system.diagnostics import render_text

        exc = excinfo.value
        if isinstance(exc, ScenarioFailure):
            return summary_line(exc.result) + "\n" + failure_text(exc.result)
        if isinstance(exc, ScenarioError):
            return render_text(exc.diagnostics) if exc.diagnostics else exc.message
        if hasattr(exc, "message"):  # another SugarcoatError (unreadable system file...)
            return f"{type(exc).__name__}: {exc.message}"
        return super().repr_failure(excinfo)

    def reportinfo(self) -> tuple[Path, int, str]:
        return self.path, 0, f"scenario: {self.name}"
