"""Checking expectations against what a run observed, with a readable diff.

An expectation selects the matching observations (event firings with the given
``values``, action calls with the given ``args``, messages containing the given fields,
log lines containing the text) and counts them: ``times`` None passes on at least one,
otherwise on exactly ``times``. A failure says what was expected and what was seen
instead, with times and values (the nearest candidates: other firings of the event,
calls of other actions of the component, other messages on the topic...). Pure.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import attrs

from sugarcoat.errors import ConditionError
from sugarcoat.protocol.field_path import join_ref, split_ref
from sugarcoat.scenario.model import Expectation
from sugarcoat.scenario.observed import Observed
from sugarcoat.system.diagnostics import format_path
from sugarcoat.system.model import SystemFile

__all__ = ["CheckResult", "check", "matches"]

_MAX_SHOWN = 8


@attrs.define
class CheckResult:
    """The outcome of one expectation.

    Attributes:
        expectation: what was checked.
        at: the time of the check (the end, or the step's time).
        ok: passed.
        count: matching observations.
        detail: for a failure, the lines of the diff (what was seen instead).
    """

    expectation: Expectation
    at: float
    ok: bool
    count: int
    detail: list[str] = attrs.Factory(list)

    def to_dict(self) -> dict[str, Any]:
        """JSON-friendly form."""
        return {"expect": self.expectation.describe(), "at": self.at, "ok": self.ok,
                "count": self.count, "detail": list(self.detail),
                "path": format_path(self.expectation.path)}


def matches(want: Any, got: Any) -> bool:
    """``want`` is contained in ``got``: maps by their given keys, lists item by item,
    floats within 1e-6 relative (float32 fields), everything else by equality."""
    if isinstance(want, Mapping):
        return isinstance(got, Mapping) and all(
            k in got and matches(v, got[k]) for k, v in want.items())
    if isinstance(want, list | tuple):
        return isinstance(got, list | tuple) and len(want) == len(got) and all(
            matches(a, b) for a, b in zip(want, got, strict=True))
    if isinstance(want, bool) or isinstance(got, bool):
        return want == got
    if isinstance(want, int | float) and isinstance(got, int | float):
        return math.isclose(want, got, rel_tol=1e-6, abs_tol=1e-9)
    return bool(want == got)


def _topic_name(system: SystemFile, ref: str) -> str:
    from sugarcoat.scenario.load import resolve_topic

    spec = resolve_topic(system, ref)
    return spec.name if spec is not None else ref


def _values_by_name(system: SystemFile, values: Mapping[str, Any]) -> dict[str, Any]:
    """``{"battery.data": v}`` → ``{"/battery_level.data": v}`` (trace keys use names)."""
    out: dict[str, Any] = {}
    for key, v in values.items():
        try:
            ref, path = split_ref(key)
        except ConditionError:
            out[key] = v
            continue
        out[join_ref(_topic_name(system, ref), path) if path else key] = v
    return out


def _fmt(v: Any) -> str:
    from sugarcoat.core.trace import to_jsonable

    text = repr(to_jsonable(v))
    return text if len(text) <= 120 else text[:117] + "..."


def _shown(lines: list[str]) -> list[str]:
    if len(lines) > _MAX_SHOWN:
        return lines[:_MAX_SHOWN] + [f"... and {len(lines) - _MAX_SHOWN} more"]
    return lines


def check(exp: Expectation, obs: Observed, system: SystemFile, at: float,
          slack: float = 0.0) -> CheckResult:
    """Check one expectation on what was observed up to ``at`` (+ ``slack``: the live
    runs' delivery tolerance)."""
    obs = obs.until(at + slack)
    kind = exp.kind
    seen: list[str] = []
    if kind == "event":
        cands = [f for f in obs.firings if f.event == exp.event]
        want = _values_by_name(system, exp.values or {})
        hits = [f for f in cands if matches(want, f.values)]
        seen = [f"{exp.event} fired at t={f.time:.3f} values={_fmt(f.values)}" for f in cands]
        if not cands:
            others = sorted({f.event for f in obs.firings})
            seen = [f"{exp.event} never fired; fired: {', '.join(others) or 'nothing'}"]
    elif kind == "action":
        cands = [c for c in obs.calls if c.name == exp.action]
        hits = [c for c in cands if exp.args is None or c.args is None
                or matches(exp.args, c.args)]
        seen = [f"{c.name} called at t={c.time:.3f} args={_fmt(c.args)}" for c in cands]
        if not cands:
            comp = str(exp.action).partition(".")[0]
            near = [c for c in obs.calls if c.name.partition(".")[0] == comp] or obs.calls
            seen = [f"{exp.action} never called; called: "
                    + (", ".join(f"{c.name} at t={c.time:.3f}" for c in near) or "nothing")]
    elif kind == "published":
        pub = exp.published or {}
        name = _topic_name(system, str(pub["topic"]))
        cands = [m for m in obs.messages if m.topic == name]
        hits = [m for m in cands if pub.get("msg") is None or matches(pub["msg"], m.msg)]
        seen = [f"published on {name} at t={m.time:.3f}: {_fmt(m.msg)}" for m in cands]
        if not cands:
            seen = [f"nothing published on {name}; published on: "
                    + (", ".join(sorted({m.topic for m in obs.messages})) or "no topic")]
    else:
        text = str(exp.log)
        cands = obs.logs
        hits = [g for g in cands if text in g.text]
        seen = [f"log at t={g.time:.3f} [{g.level}]: {g.text}" for g in cands]
        if not cands:
            seen = ["no log line"]
    count = len(hits)
    ok = count >= 1 if exp.times is None else count == exp.times
    detail: list[str] = []
    if not ok:
        want_n = "at least once" if exp.times is None else (
            "never" if exp.times == 0 else f"exactly {exp.times}")
        detail.append(f"expected: {exp.describe()}")
        detail.append(f"got: {count} match(es) by t={at:.3f} (wanted {want_n})")
        detail.extend("  " + s for s in _shown(seen))
    return CheckResult(exp, at, ok, count, detail)
