"""Filling the typed model from a validated document.

Only called when validation found no error, so shapes can be trusted. Each node gets the
location of its value. Actions are normalised: ``driver.halt`` and a fallback's bare
``restart`` both become ``ActionSpec(component=..., method=...)``; a map action keeps its
parameters in ``params`` (the ``args`` of a component method, or the system action's keys
other than ``action`` and ``component``).
"""

from __future__ import annotations

from typing import Any

from sugarcoat.protocol.actions import parse_action
from sugarcoat.system.diagnostics import PathT
from sugarcoat.system.load import Document
from sugarcoat.system.model import (
    FALLBACK_KEYS,
    ActionSpec,
    ComponentSpec,
    EventSpec,
    FallbackSpec,
    FallbacksSpec,
    HostSpec,
    LaunchSpec,
    QoSSpec,
    RestartSpec,
    SystemFile,
    TopicSpec,
)

__all__ = ["build_model"]


def _d(value: Any) -> dict[str, Any]:
    return value if isinstance(value, dict) else {}


class _Filler:
    def __init__(self, doc: Document, checker: Any) -> None:
        self.doc = doc
        self.checker = checker
        self.topics: dict[str, TopicSpec] = {}

    def topic(self, data: dict[str, Any], key: str | None, path: PathT) -> TopicSpec:
        qos = data.get("qos")
        return TopicSpec(
            name=data["name"], type=data["type"], key=key, loc=self.doc.loc(path),
            qos=QoSSpec(**_d(qos), loc=self.doc.loc(path + ("qos",))) if qos is not None
            else None)

    def ref(self, value: Any, path: PathT) -> TopicSpec:
        if isinstance(value, str):
            return self.topics[value]
        return self.topic(value, None, path)

    def action(self, value: Any, path: PathT, owner: str | None) -> ActionSpec:
        ref = parse_action(value, owner)
        assert ref is not None  # noqa: S101 - validated before filling
        params = dict(ref.params)
        if ref.action == "publish_message" and "topic" in params:
            params["topic"] = self.ref(params["topic"], path + ("topic",))
        return ActionSpec(action=ref.action, component=ref.component, method=ref.method,
                          params=params, loc=self.doc.loc(path))

    def do(self, value: Any, path: PathT, owner: str | None) -> list[ActionSpec]:
        if isinstance(value, list):
            return [self.action(v, path + (i,), owner) for i, v in enumerate(value)]
        return [self.action(value, path, owner)]

    def fallbacks(self, data: Any, path: PathT, owner: str) -> FallbacksSpec | None:
        if data is None:
            return None
        kw: dict[str, Any] = {}
        for key in FALLBACK_KEYS:
            fb = _d(data).get(key)
            if fb is not None:
                kw[key] = FallbackSpec(do=self.do(fb["do"], path + (key, "do"), owner),
                                       max_retries=fb.get("max_retries"),
                                       loc=self.doc.loc(path + (key,)))
        return FallbacksSpec(**kw, loc=self.doc.loc(path))

    def component(self, name: str, data: dict[str, Any], path: PathT) -> ComponentSpec:
        return ComponentSpec(
            name=name, type=data["type"],
            inputs=[self.ref(v, path + ("inputs", i)) for i, v in
                    enumerate(data.get("inputs") or [])],
            outputs=[self.ref(v, path + ("outputs", i)) for i, v in
                     enumerate(data.get("outputs") or [])],
            config=dict(_d(data.get("config"))), config_file=data.get("config_file"),
            depends_on=list(data.get("depends_on") or []),
            fallbacks=self.fallbacks(data.get("fallbacks"), path + ("fallbacks",), name),
            run=data.get("run", "timed"), host=data.get("host"), node=data.get("node"),
            loc=self.doc.loc(path))

    def event(self, name: str, data: dict[str, Any], path: PathT) -> EventSpec:
        return EventSpec(
            name=name, when=self.checker.conditions[name], source=data["when"],
            do=self.do(data["do"], path + ("do",), None),
            on_change=bool(data.get("on_change", False)),
            handle_once=bool(data.get("handle_once", False)),
            keep_event_delay=float(data.get("keep_event_delay", 0.0)),
            for_=float(data.get("for", 0.0)), loc=self.doc.loc(path))

    def system(self) -> SystemFile:
        data = self.doc.data
        for key, t in _d(data.get("topics")).items():
            self.topics[key] = self.topic(t, key, ("topics", key))
        launch = dict(_d(data.get("launch")))
        restart = launch.pop("restart", None)
        for k in ("activation_timeout",):
            if k in launch:
                launch[k] = float(launch[k])
        rs = {k: (float(v) if k in ("window", "backoff", "max_backoff") else v)
              for k, v in _d(restart).items()}
        return SystemFile(
            version=data["version"], name=data["name"], file=self.doc.file,
            launch=LaunchSpec(**launch, restart=RestartSpec(
                **rs, loc=self.doc.loc(("launch", "restart"))), loc=self.doc.loc(("launch",))),
            topics=dict(self.topics),
            components={n: self.component(n, c, ("components", n))
                        for n, c in data["components"].items()},
            events={n: self.event(n, e, ("events", n))
                    for n, e in _d(data.get("events")).items()},
            hosts={n: HostSpec(name=n, description=_d(h).get("description", ""),
                               main=bool(_d(h).get("main", False)),
                               address=_d(h).get("address"), loc=self.doc.loc(("hosts", n)))
                   for n, h in _d(data.get("hosts")).items()},
            on_host_lost=self.do(data["on_host_lost"], ("on_host_lost",), None)
            if data.get("on_host_lost") is not None else None,
            loc=self.doc.loc(()))


def build_model(doc: Document, checker: Any) -> SystemFile:
    """The :class:`SystemFile` of a document that validated without error.

    Args:
        doc: the parsed document.
        checker: the :class:`~sugarcoat.system.checks.Checker` that validated it (its
            parsed conditions are reused).
    """
    return _Filler(doc, checker).system()
