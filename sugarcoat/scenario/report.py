"""Reports of scenario runs: text lines, JUnit XML (one testcase per scenario), JSON."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from collections.abc import Iterable

from sugarcoat.scenario.runner import ScenarioResult
from sugarcoat.system.diagnostics import format_path

__all__ = ["failure_text", "render_json", "render_junit", "render_text", "summary_line"]


def summary_line(r: ScenarioResult) -> str:
    """``PASS name (file) 0.012 s`` / ``FAIL ...``."""
    status = "PASS" if r.ok else "FAIL"
    span = "simulated" if r.mode == "offline" else "in real time"
    return f"{status} {r.name} ({r.file}) {r.seconds:.3f} s [{r.mode}, {r.virtual:g} s {span}]"


def failure_text(r: ScenarioResult) -> str:
    """The diff of a failed scenario: each failed expectation, where, what was seen."""
    lines: list[str] = []
    for c in r.failures:
        where = format_path(c.expectation.path)
        lines.append(f"  at t={c.at:.3f} ({where}):")
        lines.extend("    " + d for d in c.detail)
    for e in r.errors:
        lines.append(f"  error: {e}")
    return "\n".join(lines)


def render_text(results: Iterable[ScenarioResult]) -> str:
    """One line per scenario, the diff under each failure, and a total."""
    results = list(results)
    out: list[str] = []
    for r in results:
        out.append(summary_line(r))
        if not r.ok:
            out.append(failure_text(r))
    failed = sum(not r.ok for r in results)
    out.append(f"{len(results) - failed} passed, {failed} failed")
    return "\n".join(out)


def render_junit(results: Iterable[ScenarioResult], invalid: Iterable[tuple[str, str]] = ()
                 ) -> str:
    """JUnit XML: one ``testcase`` per scenario (``invalid``: ``(file, text)`` errors)."""
    results = list(results)
    invalid = list(invalid)
    suite = ET.Element("testsuite", name="sugar test",
                       tests=str(len(results) + len(invalid)),
                       failures=str(sum(not r.ok for r in results)),
                       errors=str(len(invalid)),
                       time=f"{sum(r.seconds for r in results):.6f}")
    for r in results:
        case = ET.SubElement(suite, "testcase", name=r.name, classname=r.file,
                             time=f"{r.seconds:.6f}")
        if not r.ok:
            first = r.failures[0].detail[0] if r.failures else (r.errors or ["failed"])[0]
            fail = ET.SubElement(case, "failure", message=first, type="ScenarioFailure")
            fail.text = failure_text(r)
    for file, text in invalid:
        case = ET.SubElement(suite, "testcase", name=file, classname=file, time="0")
        err = ET.SubElement(case, "error", message="invalid scenario", type="ScenarioError")
        err.text = text
    ET.indent(suite)
    return '<?xml version="1.0" encoding="utf-8"?>\n' + ET.tostring(
        suite, encoding="unicode") + "\n"


def render_json(results: Iterable[ScenarioResult], invalid: Iterable[tuple[str, str]] = ()
                ) -> str:
    """``{"scenarios": [...], "invalid": [...], "passed": n, "failed": n}``."""
    results = list(results)
    return json.dumps({
        "scenarios": [r.to_dict() for r in results],
        "invalid": [{"file": f, "diagnostics": t} for f, t in invalid],
        "passed": sum(r.ok for r in results),
        "failed": sum(not r.ok for r in results),
    }, indent=2) + "\n"
