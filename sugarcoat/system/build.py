"""From a validated system model to the objects the Python API makes.

:func:`make_plan` resolves what will run — activation waves in ``depends_on`` order, the
processes or threads, and which owner runs each event — without touching ROS (it backs
``sugar run --dry-run``). :func:`build_launcher` turns the same model into
:class:`~sugarcoat.io.Topic` objects, :class:`~sugarcoat.launch.description.ComponentSpec`
descriptions, :class:`~sugarcoat.core.Event` and :class:`~sugarcoat.core.Action` objects
and a configured :class:`~sugarcoat.launch.Launcher`, exactly the calls a Python user
would make, so a system behaves the same written either way.

Event ownership follows the seed: an event whose actions are all methods of one component
is hosted by that component (its EventWatcher watches the topics and calls the methods
in-process, in both modes); every other event runs in the Monitor, which reaches component
methods over ExecuteMethod and lifecycle requests through the Launcher's internal queue.

Only this module of :mod:`sugarcoat.system` imports the runtime (lazily, in
:func:`build_launcher`).
"""

from __future__ import annotations

import json
import re
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import attrs

from sugarcoat.errors import SystemFileError
from sugarcoat.protocol.health import FALLBACK_LEVELS
from sugarcoat.system.conditions import to_text, topics_of
from sugarcoat.system.model import ActionSpec, ComponentSpec, EventSpec, SystemFile, TopicSpec

__all__ = [
    "ComponentPlan",
    "EventPlan",
    "Plan",
    "make_plan",
    "select_components",
    "check_host",
    "build_launcher",
    "BuiltSystem",
]

MONITOR = "monitor"


@attrs.define
class ComponentPlan:
    """One component as it will run."""

    name: str
    type: str
    depends_on: list[str]
    inputs: list[str]
    outputs: list[str]
    hosted_events: list[str]


@attrs.define
class EventPlan:
    """One event and who runs it."""

    name: str
    when: str
    owner: str
    actions: list[str]
    topics: list[str]


@attrs.define
class Plan:
    """What ``sugar run`` will do, resolved without starting ROS."""

    system: str
    mode: str
    namespace: str
    activation_timeout: float
    waves: list[list[str]]
    components: list[ComponentPlan]
    events: list[EventPlan]
    skipped_events: list[str]
    host: str | None = None
    """The host whose share this is (``None``: a file without hosts)."""
    main_host: str | None = None
    """The host that runs the Monitor and the system's events."""
    hosts: dict[str, list[str]] = attrs.field(factory=dict)
    """Every host of the file and its components (file order)."""
    remote_depends_on: dict[str, list[str]] = attrs.field(factory=dict)
    """Component of this share → its dependencies that another host runs (waited for)."""
    runs_system_events: bool = True
    """Whether this share runs the Monitor's events (one share of a split system does)."""

    def to_dict(self) -> dict[str, Any]:
        """A JSON-friendly view."""
        return attrs.asdict(self)


def check_host(model: SystemFile, host: str | None) -> None:
    """Refuse ``--host`` on a file without hosts, or naming a host the file does not declare.

    Raises:
        SystemFileError: with a did-you-mean hint.
    """
    if host is None:
        return
    from sugarcoat.system.diagnostics import did_you_mean

    if not model.hosts:
        raise SystemFileError(f"--host {host}: the system file declares no hosts",
                              got=host, hint="declare 'hosts:' and a 'host:' on each "
                              "component, or run without --host")
    if host not in model.hosts:
        raise SystemFileError(f"--host names unknown host '{host}'", expected=list(model.hosts),
                              got=host, hint=did_you_mean(host, list(model.hosts)) or
                              "hosts of the system file: " + ", ".join(model.hosts))


def select_components(model: SystemFile, only: Iterable[str] | None,
                      host: str | None = None) -> list[str]:
    """The components to start, in file order: ``only`` (default: all; with ``host``: that
    host's) and everything they depend on that runs on the same host.

    A dependency on another host is never started here: the share waits for it (see
    :attr:`Plan.remote_depends_on`).

    Raises:
        SystemFileError: a name in ``only`` is not a component, or ``host`` is unknown.
    """
    check_host(model, host)
    names = list(model.components)
    local = [n for n in names if model.hosts == {} or host is None or
             model.components[n].host == host]
    wanted = local
    if only:
        wanted = [n.strip() for n in only if n.strip()]
        unknown = [n for n in wanted if n not in model.components]
        if unknown:
            raise SystemFileError(
                f"--only names unknown components: {', '.join(unknown)}",
                expected=names, got=unknown, hint="use component names of the system file",
            )
        if host is not None:
            elsewhere = [n for n in wanted if n not in local]
            if elsewhere:
                raise SystemFileError(
                    f"--only names components of another host: {', '.join(elsewhere)}",
                    got=elsewhere, hint=f"host '{host}' runs: {', '.join(local)}")
    if model.hosts and host is not None:
        # dependencies are dragged along only on their own host
        keep: set[str] = set()
        todo = list(wanted)
        while todo:
            n = todo.pop()
            if n in keep:
                continue
            keep.add(n)
            todo.extend(d for d in model.components[n].depends_on
                        if model.components[d].host == model.components[n].host)
        return [n for n in names if n in keep]
    if not only:
        return names
    keep = _graph(model, names).closure(wanted)
    return [n for n in names if n in keep]


def _runs_system_events(model: SystemFile, names: list[str], host: str | None,
                        only: Iterable[str] | None) -> bool:
    """Whether this share runs the Monitor's events: the whole system does; a share of a
    split file does on the main host; a ``--only`` part of a file without hosts does when
    it starts the file's first component (so that each event runs once in the system)."""
    if model.hosts and host is not None:
        return host == model.main_host
    if not only:
        return True
    return next(iter(model.components)) in names


def _graph(model: SystemFile, names: list[str]) -> Any:
    from sugarcoat.launch.ordering import DependencyGraph  # pure: no rclpy

    return DependencyGraph(names, {n: model.components[n].depends_on for n in names})


def _waves(model: SystemFile, names: list[str]) -> list[list[str]]:
    """Activation waves: each wave depends only on earlier ones (file order kept)."""
    kept = set(names)
    graph = _graph(model, list(model.components)).subset(kept)
    return graph.levels()


def _action_components(action: ActionSpec) -> set[str]:
    return {action.component} if action.component else set()


def event_owner(event: EventSpec) -> str:
    """The component that hosts ``event``, or ``"monitor"``."""
    owners = {a.component for a in event.do if a.is_component_method}
    if len(owners) == 1 and all(a.is_component_method for a in event.do):
        return str(owners.pop())
    return MONITOR


def _topic_label(t: TopicSpec) -> str:
    return t.key or t.name


def make_plan(model: SystemFile, mode: str | None = None,
              only: Iterable[str] | None = None, host: str | None = None) -> Plan:
    """Resolve the run plan of ``model`` (no ROS).

    Args:
        model: a validated system.
        mode: ``threads`` | ``processes``; default the file's ``launch.mode``.
        only: start only these components (and their dependencies on the same host).
        host: start this host's share of a split system (``None``: every component).
    """
    names = select_components(model, only, host)
    kept = set(names)
    system_events = _runs_system_events(model, names, host, only)
    # with hosts, the main host's Monitor reaches components of every host over DDS
    reachable = set(model.components) if host is not None and system_events else kept
    events: list[EventPlan] = []
    skipped: list[str] = []
    hosted: dict[str, list[str]] = {n: [] for n in names}
    for ev_name, ev in model.events.items():
        touched = set().union(*(_action_components(a) for a in ev.do)) if ev.do else set()
        owner = event_owner(ev)
        if owner == MONITOR and (not system_events or not touched <= reachable):
            skipped.append(ev_name)
            continue
        if owner != MONITOR and owner not in kept:
            skipped.append(ev_name)
            continue
        if owner != MONITOR:
            hosted[owner].append(ev_name)
        events.append(EventPlan(
            name=ev_name, when=to_text(ev.when), owner=owner,
            actions=[a.action for a in ev.do], topics=topics_of(ev.when)))
    components = [
        ComponentPlan(
            name=n, type=model.components[n].type,
            depends_on=[d for d in model.components[n].depends_on if d in kept],
            inputs=[_topic_label(t) for t in model.components[n].inputs],
            outputs=[_topic_label(t) for t in model.components[n].outputs],
            hosted_events=hosted[n])
        for n in names
    ]
    remote = {n: [d for d in model.components[n].depends_on if d not in kept]
              for n in names} if host is not None else {}
    return Plan(
        system=model.name, mode=mode or model.launch.mode, namespace=model.launch.namespace,
        activation_timeout=model.launch.activation_timeout, waves=_waves(model, names),
        components=components, events=events, skipped_events=skipped, host=host,
        main_host=model.main_host,
        hosts={h: [n for n, c in model.components.items() if c.host == h]
               for h in model.hosts},
        remote_depends_on={n: d for n, d in remote.items() if d},
        runs_system_events=system_events)


# --------------------------------------------------------------------------- runtime


@attrs.define
class BuiltSystem:
    """The runtime objects of a system, ready for :meth:`Launcher.start`."""

    plan: Plan
    launcher: Any
    topics: dict[str, Any]
    events: dict[str, Any]
    components: list[Any] = attrs.field(factory=list)
    """The launch ComponentSpecs (hosted events in ``.events``), as given to the Launcher."""


def _qos_dict(t: TopicSpec) -> dict[str, Any] | None:
    if t.qos is None:
        return None
    return {k: getattr(t.qos, k) for k in ("depth", "history", "reliability", "durability")}


def _resolved(name: str, launch_namespace: str | None) -> str:
    """A relative topic name made absolute under ``launch_namespace`` (None: kept)."""
    if launch_namespace is None or name.startswith(("/", "~")) or "{" in name:
        return name
    ns = launch_namespace.strip("/")
    return f"/{ns}/{name}" if ns else f"/{name}"


def _make_topic(t: TopicSpec, launch_namespace: str | None = None) -> Any:
    """The runtime Topic; with ``launch_namespace``, a relative name is made absolute (the
    nodes of included components live in sub-namespaces: they must resolve it the same)."""
    from sugarcoat.io.topic import Topic

    data: dict[str, Any] = {"name": _resolved(t.name, launch_namespace), "msg_type": t.type}
    qos = _qos_dict(t)
    if qos is not None:
        data["qos_profile"] = qos
    return Topic.from_dict(data)


def _params_for_runtime(params: Mapping[str, Any]) -> dict[str, Any]:
    """Parameters of a system action with TopicSpecs turned into inline topic maps."""
    out: dict[str, Any] = {}
    for k, v in params.items():
        if isinstance(v, TopicSpec):
            out[k] = v.key if v.key else {"name": v.name, "type": v.type}
        else:
            out[k] = v
    return out


_LIVE_KEY = re.compile(r"\$\{([A-Za-z_][A-Za-z0-9_]*)(?=[.\[}])")


def _alias_live(value: Any, topics: Mapping[str, Any]) -> Any:
    """``${key.field}`` → ``${/topic/name.field}`` (a fallback resolves live values against
    its component's input topics by name; the file's topic keys are not known there)."""
    if isinstance(value, str):
        return _LIVE_KEY.sub(lambda m: "${" + topics[m.group(1)].name if m.group(1) in topics
                             else m.group(0), value)
    if isinstance(value, dict):
        return {k: _alias_live(v, topics) for k, v in value.items()}
    if isinstance(value, list):
        return [_alias_live(v, topics) for v in value]
    return value


def _fallbacks_dict(comp: ComponentSpec, topics: Mapping[str, Any],
                    nodes: Mapping[str, str] | None = None) -> dict[str, Any] | None:
    """The component's fallbacks in the data form of ``ComponentFallbacks.from_dict``
    (``nodes``: ``{key: fqn}`` of the components with a ``node``)."""
    if comp.fallbacks is None:
        return None
    nodes = nodes or {}
    out: dict[str, Any] = {}
    for level in FALLBACK_LEVELS:
        fb = getattr(comp.fallbacks, level)
        if fb is None:
            continue
        items: list[Any] = []
        for a in fb.do:
            if a.is_component_method and a.component == comp.name:
                items.append({"method": a.method, "kwargs": _alias_live(dict(a.params), topics)}
                             if a.params else a.method)
            elif a.is_component_method:  # another component's action: over ExecuteMethod
                items.append({"action": "call_component_action",
                              "component": nodes.get(str(a.component), a.component),
                              "method": a.method, "kwargs": _alias_live(dict(a.params), topics)})
            else:
                params = _alias_live(_params_for_runtime(a.params), topics)
                topic = params.get("topic")
                if isinstance(topic, str) and topic in topics:
                    params["topic"] = topics[topic].to_dict()
                if a.component and a.component != comp.name:
                    # from a component's own process: its node's fqn when it has a `node`
                    # (a relative name would resolve in the calling node's namespace)
                    params["component"] = nodes.get(a.component, a.component)
                items.append({"action": a.action, **params})
        out[level] = {"do": items, "max_retries": fb.max_retries}
    return out


def _monitor_action(a: ActionSpec, topics: Mapping[str, Any]) -> Any:
    from sugarcoat import actions

    if a.is_component_method:
        return actions.call_component_action(a.component, str(a.method), dict(a.params))
    params = _params_for_runtime(a.params)
    if a.component:
        params["component"] = a.component
    return actions.build_action(a.action, params, topics=topics)


def _launcher_giveup(comp: ComponentSpec, topics: Mapping[str, Any]) -> Any:
    """The ``on_giveup`` system actions the Launcher runs itself when a component process
    has spent its restart budget (the process is gone: its own methods cannot run)."""
    giveup = comp.fallbacks.on_giveup if comp.fallbacks is not None else None
    acts = [_monitor_action(a, topics) for a in giveup.do
            if not (a.is_component_method and a.component == comp.name)] \
        if giveup is not None else []
    if not acts:
        return None
    from sugarcoat.core.fallbacks import ComponentFallbacks, Fallback

    return ComponentFallbacks(on_giveup=Fallback(acts))


def _config_file(model: SystemFile, comp: ComponentSpec) -> str | None:
    if not comp.config_file:
        return None
    base = Path(model.file).resolve().parent if model.file else Path.cwd()
    return str((base / comp.config_file).resolve())


def _trace_to(path: str) -> None:
    """Every firing of this process (Monitor, hosted events) and of the component processes
    it starts (through the environment) is appended to ``path`` as JSON lines."""
    import os

    from sugarcoat.core.trace import TRACE_FILE_ENV, TraceRecorder, TraceSink

    path = os.path.abspath(path)
    os.environ[TRACE_FILE_ENV] = path
    shared = TraceRecorder.shared()
    if shared.sink is None or getattr(shared.sink, "path", None) != path:
        shared.sink = TraceSink(path)


def build_launcher(model: SystemFile, *, mode: str | None = None,
                   only: Iterable[str] | None = None, trace_file: str | None = None,
                   launcher_kwargs: Mapping[str, Any] | None = None,
                   host: str | None = None) -> BuiltSystem:
    """Build the Launcher of ``model`` (imports rclpy and the runtime).

    Args:
        model: a validated system.
        mode: ``threads`` | ``processes``; default the file's ``launch.mode``.
        only: start only these components (and their dependencies).
        trace_file: JSON-lines file of event firings.
        host: build this host's share (its launcher's host part is the host's name).
        launcher_kwargs: extra keyword arguments of :class:`Launcher` (tests, tuning).
    """
    from sugarcoat.core.event import Event
    from sugarcoat.launch.description import ComponentSpec as LaunchComponent
    from sugarcoat.launch.launcher import Launcher
    from sugarcoat.launch.policy import RestartPolicy
    from sugarcoat.system.conditions import to_condition

    plan = make_plan(model, mode, only, host=host)
    # components in sub-namespaces (includes): relative topic names become absolute, so
    # that every node (and the Monitor) resolves them to the same topic
    absolute = model.launch.namespace if any(
        c.node and "/" in c.node for c in model.components.values()) else None
    topics = {key: _make_topic(t, absolute) for key, t in model.topics.items()}
    inline = {t.name: t for c in model.components.values() for t in (*c.inputs, *c.outputs)
              if t.key is None}
    cond_topics = dict(topics)

    events: dict[str, Any] = {}
    for ep in plan.events:
        spec = model.events[ep.name]
        events[ep.name] = Event(
            to_condition(spec.when, cond_topics), on_change=spec.on_change,
            handle_once=spec.handle_once, keep_event_delay=spec.keep_event_delay,
            for_duration=spec.for_, name=ep.name)

    restart = model.launch.restart
    kwargs: dict[str, Any] = {
        "namespace": model.launch.namespace,
        "activation_timeout": model.launch.activation_timeout,
        "restart_policy": RestartPolicy(
            policy=restart.policy, max_restarts=restart.max_restarts, window=restart.window,
            backoff=restart.backoff, max_backoff=restart.max_backoff),
        "name": model.name,
        "transport": model.launch.transport,
        "spare": model.launch.spare,
        "intra_process": model.launch.intra_process,
        "shm_delivery": model.launch.shm_delivery,
    }
    if host is not None:
        from sugarcoat.launch.hosts import HostShare

        kwargs["host"] = host
        kwargs["share"] = HostShare(
            host=host, main_host=str(plan.main_host), hosts=plan.hosts,
            remote_depends_on=plan.remote_depends_on,
            on_host_lost=[_monitor_action(a, topics) for a in model.on_host_lost or []]
            if plan.runs_system_events else [])
    if trace_file:
        _trace_to(trace_file)
    kwargs.update(launcher_kwargs or {})
    launcher = Launcher(**kwargs)

    hosted: dict[str, list[dict[str, Any]]] = {c.name: [] for c in plan.components}
    for ep in plan.events:
        if ep.owner == MONITOR:
            acts = [_monitor_action(a, topics) for a in model.events[ep.name].do]
            launcher.on(events[ep.name], acts)
        else:
            own = [{"method": a.method, "kwargs": dict(a.params)}
                   for a in model.events[ep.name].do]
            text = json.dumps([a["kwargs"] for a in own], default=str)
            hosted[ep.owner].append({
                "event": events[ep.name].to_dict(),
                "actions": own,
                # ${key.field} live values name topic keys, as in the Monitor's actions
                "topic_aliases": {k: t.name for k, t in topics.items()
                                  if "${" + k in text},
            })

    nodes = {key: c.address(model.launch.namespace).fqn
             for key, c in model.components.items() if c.node}
    components = []
    for cp in plan.components:
        comp = model.components[cp.name]
        addr = comp.address(model.launch.namespace)
        desc = LaunchComponent(
            name=cp.name,
            node_name=addr.name if addr.name != cp.name else None,
            component_type=comp.type,
            config=dict(comp.config),
            inputs=[(topics[t.key] if t.key else _make_topic(inline[t.name], absolute))
                    .to_dict() for t in comp.inputs],
            outputs=[(topics[t.key] if t.key else _make_topic(inline[t.name], absolute))
                     .to_dict() for t in comp.outputs],
            fallbacks=_fallbacks_dict(comp, topics, nodes),
            namespace="" if addr.namespace == "/" else addr.namespace,
            config_file=_config_file(model, comp),
            kwargs={"run_type": comp.run} if comp.run != "timed" else {},
        )
        if hosted[cp.name]:
            desc.events = hosted[cp.name]
        desc.fallbacks_obj = _launcher_giveup(comp, topics)
        components.append(desc)
    local = {c.name for c in plan.components}
    launcher.remote_addresses = {  # another host's components, addressed by the Monitor
        key: comp.address(model.launch.namespace).fqn
        for key, comp in model.components.items() if key not in local}
    launcher.add_pkg(
        components,
        multiprocessing=plan.mode == "processes",
        depends_on={c.name: c.depends_on for c in plan.components if c.depends_on},
    )
    return BuiltSystem(plan=plan, launcher=launcher, topics=topics, events=events,
                       components=components)
