"""Bounds on what a system file may ask for: durations, rates, name lengths.

Run right after the JSON Schema stage (diagnostics of stage ``schema``), so a value out of
bounds is reported once, here, and never again by the config stage. Every duration is
checked with :func:`sugarcoat.limits.check_seconds` and every rate with
:func:`sugarcoat.limits.check_rate`: NaN, infinite, negative or above the documented
maximum is a located error with a hint. Names are kept well under the ROS limits (node
names 255 characters, full topic names 247, namespaces 244 with everything derived from
them: ``<namespace>/<component>/get_available_transitions``, ``<system>_monitor_<pid>``).
"""

from __future__ import annotations

from typing import Any

from sugarcoat.errors import short_repr
from sugarcoat.limits import (
    MAX_FALLBACK_RATE_HZ,
    MAX_HEARTBEAT_RATE_HZ,
    MAX_LOOP_RATE_HZ,
    MAX_PERIOD_S,
    MAX_PUBLISH_RATE_HZ,
    MAX_TIMEOUT_S,
    MAX_WAIT_S,
    LimitError,
    check_rate,
    check_seconds,
)
from sugarcoat.system.diagnostics import PathT
from sugarcoat.system.model import FALLBACK_KEYS

__all__ = [
    "MAX_NAME_CHARS",
    "MAX_NAMESPACE_CHARS",
    "MAX_TOPIC_CHARS",
    "RATE_FIELDS",
    "check_limits",
]

#: the longest system or component name (a ROS node name is at most 255 characters)
MAX_NAME_CHARS = 64
#: the longest namespace
MAX_NAMESPACE_CHARS = 64
#: the longest topic name (a full ROS topic name is at most 247 characters)
MAX_TOPIC_CHARS = 128
#: config fields that are rates, and their maximum (Hz)
RATE_FIELDS = {
    "loop_rate": MAX_LOOP_RATE_HZ,
    "heartbeat_rate": MAX_HEARTBEAT_RATE_HZ,
    "fallback_rate": MAX_FALLBACK_RATE_HZ,
}
_STAGE = "schema"


def _m(value: Any) -> dict[str, Any]:
    return value if isinstance(value, dict) else {}


def _items(value: Any, path: PathT) -> list[tuple[Any, PathT]]:
    if isinstance(value, list):
        return [(v, path + (i,)) for i, v in enumerate(value)]
    return [] if value is None else [(value, path)]


class _Limits:
    def __init__(self, rep: Any) -> None:
        self.rep = rep

    def _report(self, path: PathT, exc: LimitError, report_at: PathT | None = None) -> None:
        got = exc.got
        shown = "NaN" if isinstance(got, float) and got != got else short_repr(got, 40)
        if isinstance(got, float) and got in (float("inf"), float("-inf")):
            shown = "infinity" if got > 0 else "-infinity"
        self.rep.error(report_at or path, f"{exc.message}: expected {exc.expected}, got "
                       f"{shown}", exc.hint or "durations and rates are bounded: see SECURITY.md",
                       stage=_STAGE)

    def seconds(self, holder: Any, key: str, path: PathT, what: str, maximum: float,
                positive: bool = False) -> None:
        if not isinstance(holder, dict) or key not in holder:
            return
        value, sub = holder[key], path + (key,)
        if not _number(value) or self.rep.has_errors_under(sub):
            return
        try:
            check_seconds(value, what=what, maximum=maximum, positive=positive)
        except LimitError as exc:
            self._report(sub, exc)

    def rate(self, value: Any, path: PathT, what: str, maximum: float,
             report_at: PathT | None = None) -> None:
        if not _number(value) or self.rep.has_errors_under(report_at or path):
            return
        try:
            check_rate(value, what=what, maximum=maximum)
        except LimitError as exc:
            self._report(path, exc, report_at)

    def name(self, value: Any, path: PathT, what: str, maximum: int, key: bool = False,
             hint: str = "ROS limits the length of node and topic names: use a shorter name"
             ) -> None:
        if isinstance(value, str) and len(value) > maximum and \
                not self.rep.has_errors_under(path):
            self.rep.error(path, f"{what} is {len(value)} characters long; the limit is "
                           f"{maximum}", hint, stage=_STAGE, key=key)

    def config(self, cfg: Any, path: PathT) -> None:
        for key, maximum in RATE_FIELDS.items():
            if isinstance(cfg, dict) and key in cfg:
                self.rate(cfg[key], path + (key,), key, maximum)

    def topic(self, value: Any, path: PathT) -> None:
        if isinstance(value, dict):
            self.name(value.get("name"), path + ("name",), "the topic name", MAX_TOPIC_CHARS)

    def action(self, act: Any, path: PathT) -> None:
        if not isinstance(act, dict):
            return
        name = act.get("action")
        if name == "restart":
            self.seconds(act, "wait_time", path, "restart wait_time", MAX_WAIT_S)
        elif name == "publish_message":
            if "rate" in act:
                self.rate(act["rate"], path + ("rate",), "publish_message rate",
                          MAX_PUBLISH_RATE_HZ)
            self.seconds(act, "duration", path, "publish_message duration", MAX_PERIOD_S,
                         positive=True)
            self.topic(act.get("topic"), path + ("topic",))
        elif name == "set_param" and act.get("name") in RATE_FIELDS:
            # reported where the config stage reports set_param problems (its name)
            self.rate(act.get("value"), path + ("value",), act["name"],
                      RATE_FIELDS[act["name"]], report_at=path + ("name",))
        elif name == "set_params" and isinstance(act.get("params"), dict):
            for key, value in act["params"].items():
                if key in RATE_FIELDS:
                    self.rate(value, path + ("params", key), key, RATE_FIELDS[key],
                              report_at=path + ("params",))
        elif name == "reconfigure" and isinstance(act.get("config"), dict):
            self.config(act["config"], path + ("config",))

    def run(self, data: dict[str, Any]) -> None:
        self.name(data.get("name"), ("name",), "the system name", MAX_NAME_CHARS)
        launch = _m(data.get("launch"))
        self.name(launch.get("namespace"), ("launch", "namespace"), "the namespace",
                  MAX_NAMESPACE_CHARS)
        self.seconds(launch, "activation_timeout", ("launch",), "activation_timeout",
                     MAX_TIMEOUT_S, positive=True)
        restart = _m(launch.get("restart"))
        rpath = ("launch", "restart")
        self.seconds(restart, "backoff", rpath, "restart backoff", MAX_WAIT_S)
        self.seconds(restart, "max_backoff", rpath, "restart max_backoff", MAX_WAIT_S)
        self.seconds(restart, "window", rpath, "restart window", MAX_PERIOD_S, positive=True)
        for name in _m(data.get("hosts")):
            # the control plane and the run lock name a share by its first 64 characters
            # (control.names.ros_token): two longer names could be one host
            self.name(name, ("hosts", name), "the host name", MAX_NAME_CHARS, key=True,
                      hint="a host's share is named by at most 64 characters in the "
                      "control plane (two longer names could be one host): use a shorter "
                      "name")
        for key, topic in _m(data.get("topics")).items():
            self.topic(topic, ("topics", key))
        for name, comp in _m(data.get("components")).items():
            path = ("components", name)
            self.name(name, path, "the component name", MAX_NAME_CHARS, key=True)
            comp = _m(comp)
            self.config(comp.get("config"), path + ("config",))
            for direction in ("inputs", "outputs"):
                for value, sub in _items(comp.get(direction), path + (direction,)):
                    self.topic(value, sub)
            for level in FALLBACK_KEYS:
                fb = _m(_m(comp.get("fallbacks")).get(level))
                for act, sub in _items(fb.get("do"), path + ("fallbacks", level, "do")):
                    self.action(act, sub)
        for name, event in _m(data.get("events")).items():
            path = ("events", name)
            event = _m(event)
            self.seconds(event, "for", path, "the event's 'for'", MAX_WAIT_S)
            self.seconds(event, "keep_event_delay", path, "keep_event_delay", MAX_WAIT_S)
            for act, sub in _items(event.get("do"), path + ("do",)):
                self.action(act, sub)


def _number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def check_limits(data: Any, rep: Any) -> None:
    """Report every duration, rate and name of ``data`` outside its bounds through ``rep``
    (a :class:`sugarcoat.system.validate.Reporter`)."""
    if isinstance(data, dict):
        _Limits(rep).run(data)
