"""The scenario model: what a ``*.scenario.yaml`` file says, as attrs classes.

A scenario names a system file, a virtual duration, timed ``steps`` (publish a message,
change a component's health status, check expectations at that time) and final
``expect`` ations. The JSON Schema (:mod:`sugarcoat.scenario.schema`) is generated from
the ``schema`` metadata of these classes; :mod:`sugarcoat.scenario.load` fills them.
Pure: no rclpy.
"""

from __future__ import annotations

from typing import Any

import attrs

from sugarcoat.errors import SystemFileError
from sugarcoat.limits import MAX_PERIOD_S, MAX_PUBLISH_RATE_HZ
from sugarcoat.protocol.health import LEVELS as HEALTH_LEVELS

__all__ = [
    "EXPECT_KINDS",
    "LEVELS",
    "Expectation",
    "LiveOptions",
    "Publish",
    "Scenario",
    "ScenarioError",
    "StatusChange",
    "Step",
]

LEVELS: dict[str, int] = HEALTH_LEVELS
"""Health levels of a ``status`` step (:data:`sugarcoat.protocol.health.LEVELS`)."""

EXPECT_KINDS = ("event", "action", "published", "log")
"""The keys naming what an expectation is about (exactly one per expectation)."""

_TIME = {"type": "number", "minimum": 0, "maximum": MAX_PERIOD_S}
_NAME = {"type": "string", "minLength": 1}


class ScenarioError(SystemFileError):
    """A scenario file is invalid; ``diagnostics`` holds every problem (FILE:LINE:COL)."""


def _f(schema: dict[str, Any], doc: str, **kw: Any) -> Any:
    return attrs.field(metadata={"schema": schema, "doc": doc}, **kw)


@attrs.define
class Publish:
    """Publish ``msg`` on ``topic`` at the step's time (and every ``every`` s until ``until``)."""

    topic: str = _f(_NAME, "a topic key of the system file, or a ROS topic name")
    msg: Any = _f({}, "the message: a map of its fields (or data its type converts)",
                  default=attrs.Factory(dict))
    every: float | None = _f({"type": "number", "minimum": 1.0 / MAX_PUBLISH_RATE_HZ,
                              "maximum": MAX_PERIOD_S},
                             "repeat the message every so many seconds", default=None)
    until: float | None = _f(_TIME, "last time of a repeated message (default: duration)",
                             default=None)


@attrs.define
class StatusChange:
    """Set a component's health status (its fallbacks react as in ``sugar run``)."""

    component: str = _f(_NAME, "a component of the system file")
    level: str = _f({"enum": list(LEVELS)}, "the new health level")


@attrs.define
class Expectation:
    """One check: an event fired, an action was called, a message published, a log line.

    Exactly one of ``event``, ``action``, ``published``, ``log`` is given. ``times``
    None means "at least once"; 0 means never.
    """

    event: str | None = _f(_NAME, "an event of the system file fired", default=None)
    action: str | None = _f(
        _NAME, "a component action (component.method, also component.start/stop/restart"
               "/reconfigure/set_param/set_params) or a service / action server name",
        default=None)
    published: dict[str, Any] | None = _f(
        {"type": "object", "properties": {"topic": _NAME, "msg": {}},
         "required": ["topic"], "additionalProperties": False},
        "a publish_message action published on topic (msg: fields it had)", default=None)
    log: str | None = _f({"type": "string"}, "a log action's text contains this",
                         default=None)
    times: int | None = _f({"type": "integer", "minimum": 0, "maximum": 1_000_000},
                           "exactly this many times (default: at least once)", default=None)
    values: dict[str, Any] | None = _f(
        {"type": "object"}, "event: fired with these condition values (topic_key.field: v)",
        default=None)
    args: dict[str, Any] | None = _f({"type": "object"},
                                     "action: called with these arguments", default=None)
    path: tuple[Any, ...] = attrs.field(default=(), eq=False, metadata={"internal": True})

    @property
    def kind(self) -> str:
        """``event``, ``action``, ``published`` or ``log``."""
        for k in EXPECT_KINDS:
            if getattr(self, k) is not None:
                return k
        return "event"

    def describe(self) -> str:
        """A one-line text of the expectation (for reports)."""
        kind = self.kind
        if kind == "published":
            what = f"published on {self.published['topic']}"  # type: ignore[index]
            if self.published.get("msg") is not None:  # type: ignore[union-attr]
                what += f" {self.published['msg']}"  # type: ignore[index]
        elif kind == "log":
            what = f"log containing {self.log!r}"
        else:
            what = f"{kind} {getattr(self, kind)}"
        if self.values:
            what += f" with values {self.values}"
        if self.args:
            what += f" with args {self.args}"
        times = "at least once" if self.times is None else (
            "never" if self.times == 0 else f"{self.times} time(s)")
        return f"{what}, {times}"


@attrs.define
class Step:
    """One timed step: exactly one of ``publish``, ``status``, ``expect``."""

    at: float = _f(_TIME, "virtual time of the step, in seconds from the start")
    publish: Publish | None = _f({"$ref": "#/$defs/Publish"}, "publish a message",
                                 default=None)
    status: StatusChange | None = _f({"$ref": "#/$defs/StatusChange"},
                                     "set a component's health status", default=None)
    expect: list[Expectation] | None = _f(
        {"anyOf": [{"$ref": "#/$defs/Expectation"},
                   {"type": "array", "items": {"$ref": "#/$defs/Expectation"}}]},
        "checks made at this time (counts since the start)", default=None)
    path: tuple[Any, ...] = attrs.field(default=(), eq=False, metadata={"internal": True})


@attrs.define
class LiveOptions:
    """How ``sugar test --live`` runs the scenario (offline runs ignore it)."""

    config: dict[str, dict[str, Any]] = _f(
        {"type": "object", "additionalProperties": {"type": "object"}},
        "component config overrides for the live run ({component: {field: value}}), e.g. "
        "loop_rate: 0.001 to silence a component whose outputs the scenario plays",
        default=attrs.Factory(dict))
    mode: str | None = _f({"enum": ["threads", "processes"]},
                          "run mode of the live system (default: the file's launch.mode)",
                          default=None)
    tolerance: float = _f({"type": "number", "minimum": 0, "maximum": 10.0},
                          "seconds of delivery latency allowed: a check at time t counts "
                          "what happened by t + tolerance", default=0.25)


@attrs.define
class Scenario:
    """A whole scenario file."""

    system: str | None = _f(_NAME, "the system file, relative to the scenario (or given "
                                   "on the command line)", default=None)
    args: dict[str, Any] = _f(
        {"type": "object", "additionalProperties": {"type": ["string", "number", "boolean"]}},
        "the system file's arguments (as NAME:=VALUE on the command line)",
        default=attrs.Factory(dict))
    results: dict[str, Any] = _f(
        {"type": "object", "propertyNames": {"pattern": r"^[A-Za-z_][A-Za-z0-9_]*\.[A-Za-z_]"
                                                        r"[A-Za-z0-9_]*$"}},
        "offline: what component actions return ({component.method: value, or a list "
        "used call by call, its last value repeating}); default true", default=attrs.Factory(dict))
    name: str | None = _f(_NAME, "the scenario's name (default: the file name)", default=None)
    description: str | None = _f({"type": "string"}, "what the scenario shows",
                                 default=None)
    duration: float | None = _f({"type": "number", "exclusiveMinimum": 0,
                                 "maximum": MAX_PERIOD_S},
                                "virtual seconds to run (default: the last step's time + 1)",
                                default=None)
    steps: list[Step] = _f({"type": "array", "items": {"$ref": "#/$defs/Step"}},
                           "timed steps, in any order (same time: file order)",
                           default=attrs.Factory(list))
    expect: list[Expectation] = _f({"type": "array",
                                    "items": {"$ref": "#/$defs/Expectation"}},
                                   "checks made at the end", default=attrs.Factory(list))
    live: LiveOptions = _f({"$ref": "#/$defs/LiveOptions"}, "options of --live runs",
                           default=attrs.Factory(LiveOptions))
    file: str = attrs.field(default="<string>", eq=False, metadata={"internal": True})
    system_path: str | None = attrs.field(default=None, eq=False,
                                          metadata={"internal": True})

    @property
    def title(self) -> str:
        """The display name: ``name`` or the file name without ``.scenario.yaml``."""
        if self.name:
            return self.name
        base = self.file.replace("\\", "/").rsplit("/", 1)[-1]
        for suffix in (".scenario.yaml", ".scenario.yml", ".yaml", ".yml"):
            if base.endswith(suffix):
                return base[: -len(suffix)]
        return base

    def end_time(self) -> float:
        """``duration``, else the last step's time (or repeat end) + 1 s."""
        if self.duration is not None:
            return float(self.duration)
        last = 0.0
        for s in self.steps:
            last = max(last, s.at)
            if s.publish is not None and s.publish.until is not None:
                last = max(last, s.publish.until)
        return last + 1.0
