"""The typed model of a system file (version 1).

The loader fills these attrs classes after validation; every node keeps its source
location (``loc``, excluded from equality so the same system read from YAML and from TOML
gives equal models). The JSON Schema (:func:`sugarcoat.system.schema.system_schema`) is
generated from these classes: each field's metadata carries its description, its key in
the file (``key``), constraints and, for unions, an explicit schema fragment.
"""

from __future__ import annotations

from typing import Any

import attrs

from sugarcoat.protocol.actions import (
    BUILTIN_ACTIONS,
    NAME_PATTERN,
    TARGETED_ACTIONS,
    TOPIC_REF,
    ParamSpec,
)
from sugarcoat.protocol.address import ComponentAddress, parse_address
from sugarcoat.protocol.health import FALLBACK_LEVELS
from sugarcoat.system.conditions import ConditionNode
from sugarcoat.system.tomlpos import Loc

__all__ = [
    "IDENT",
    "TOPIC_NAME",
    "NAMESPACE",
    "NODE_PATH",
    "SUPPORTED_VERSIONS",
    "ParamSpec",
    "BUILTIN_ACTIONS",
    "COMPONENT_BUILTIN_ACTIONS",
    "FALLBACK_KEYS",
    "QoSSpec",
    "TopicSpec",
    "RestartSpec",
    "LaunchSpec",
    "ActionSpec",
    "FallbackSpec",
    "FallbacksSpec",
    "ComponentSpec",
    "EventSpec",
    "HostSpec",
    "SystemFile",
    "ArgSpec",
    "IncludeSpec",
    "ARG_TYPES",
    "field",
]

IDENT = NAME_PATTERN
# ``~`` only as ``~/name`` (ROS refuses ``~name``); no trailing ``/`` (ROS refuses it).
TOPIC_NAME = r"^(~/|/)?[A-Za-z_][A-Za-z0-9_]*(/[A-Za-z_][A-Za-z0-9_]*)*$"
# Unambiguous (no nested quantifiers): linear time on any input, no ReDoS.
NAMESPACE = r"^(/?[A-Za-z_][A-Za-z0-9_]*(/[A-Za-z_][A-Za-z0-9_]*)*|/?)$"
#: a component's ``node``: a node name, optionally under a relative namespace
NODE_PATH = r"^[A-Za-z_][A-Za-z0-9_]*(/[A-Za-z_][A-Za-z0-9_]*)*$"
ACTION_NAME = r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)?$"
SUPPORTED_VERSIONS = (1,)
FALLBACK_KEYS = FALLBACK_LEVELS
COMPONENT_BUILTIN_ACTIONS = TARGETED_ACTIONS
RUN_TYPES = ("timed", "event", "server", "action_server")
ARG_TYPES = ("str", "int", "float", "bool")


def field(doc: str, *, key: str | None = None, schema: dict[str, Any] | None = None,
          internal: bool = False, **kw: Any) -> Any:
    """An attrs field with schema metadata.

    Args:
        doc: the description shown by editors.
        key: the key in the file when it differs from the attribute name.
        schema: extra JSON Schema keywords (constraints, or a full fragment for unions).
        internal: not part of the file format (e.g. the source location).
        **kw: passed on to :func:`attrs.field` (``default``, ``factory``...).
    """
    meta = {"doc": doc, "key": key, "schema": schema or {}, "internal": internal}
    return attrs.field(metadata=meta, **kw)


def _loc() -> Any:
    return field("source location", internal=True, default=None, eq=False, repr=False)


_TOPIC_REF = TOPIC_REF


@attrs.define(kw_only=True)
class QoSSpec:
    """Quality of service of a topic."""

    depth: int = field("queue depth", default=10, schema={"type": "integer", "minimum": 0})
    history: str = field("history policy", default="keep_last",
                         schema={"enum": ["keep_last", "keep_all"]})
    reliability: str = field("reliability policy", default="reliable",
                             schema={"enum": ["reliable", "best_effort"]})
    durability: str = field("durability policy", default="volatile",
                            schema={"enum": ["volatile", "transient_local"]})
    loc: Loc | None = _loc()


@attrs.define(kw_only=True)
class TopicSpec:
    """A topic: its ROS name, message type and QoS."""

    name: str = field("the ROS topic name, e.g. /battery_level",
                      schema={"type": "string", "pattern": TOPIC_NAME})
    type: str = field("a supported type name (Float32, Twist...) or a full ROS interface "
                      "name such as std_msgs/msg/Float32", schema={"type": "string",
                                                                   "minLength": 1})
    qos: QoSSpec | None = field("quality of service", default=None)
    key: str | None = field("the topic key (None for an inline topic)", internal=True,
                            default=None)
    loc: Loc | None = _loc()


@attrs.define(kw_only=True)
class RestartSpec:
    """What happens when a component process dies (processes mode)."""

    policy: str = field("restart policy", default="on-failure",
                        schema={"enum": ["never", "on-failure", "always"]})
    max_restarts: int = field("restarts allowed in `window` seconds before giving up",
                              default=3, schema={"type": "integer", "minimum": 0})
    window: float = field("the window of max_restarts (s)", default=60.0,
                          schema={"type": "number", "exclusiveMinimum": 0})
    backoff: float = field("first delay before a restart (s), doubled each time", default=0.5,
                           schema={"type": "number", "minimum": 0})
    max_backoff: float = field("longest delay before a restart (s)", default=8.0,
                               schema={"type": "number", "minimum": 0})
    loc: Loc | None = _loc()


@attrs.define(kw_only=True)
class LaunchSpec:
    """How the system runs."""

    mode: str = field("run every component in one process (threads) or one process each",
                      default="threads", schema={"enum": ["threads", "processes"]})
    namespace: str = field("ROS namespace of every node", default="",
                           schema={"type": "string",
                                   "pattern": NAMESPACE})
    activation_timeout: float = field("seconds until every component is ACTIVE", default=10.0,
                                      schema={"type": "number", "exclusiveMinimum": 0})
    restart: RestartSpec = field("restart policy of component processes",
                                 factory=RestartSpec)
    transport: str = field("DDS transport of component processes: auto (our profile, large "
                           "shared-memory segments for large-message topics), large, or "
                           "default (the middleware's)", default="auto",
                           schema={"enum": ["auto", "large", "default"]})
    spare: bool = field("processes mode: keep one pre-started process that a restarted "
                        "component takes over (faster recovery; costs the memory of one "
                        "idle process)", default=True, schema={"type": "boolean"})
    intra_process: bool = field("threads mode: components hand each other the message object "
                                "(no serialization) when no subscriber outside the process "
                                "is matched; false: always through DDS", default=True,
                                schema={"type": "boolean"})
    shm_delivery: bool = field("processes mode: messages with byte arrays (Image, "
                               "PointCloud2...) go from component process to component "
                               "process through shared memory when no subscriber outside "
                               "the launcher's processes is matched; false: always through "
                               "DDS", default=True, schema={"type": "boolean"})
    loc: Loc | None = _loc()


@attrs.define(kw_only=True)
class ActionSpec:
    """One action: ``component.method`` (with ``args``) or a system action with parameters.

    Attributes:
        action: the name as written: ``driver.halt``, ``log``, ``restart``...
        component: the component the action acts on (``driver`` of ``driver.halt``, the
            ``component`` parameter, or the owner of a fallback), if any.
        method: the component method for component actions, else ``None``.
        params: every other key (``args`` for a component method).
    """

    action: str = field("the action: component.method, a built-in action or a plugin action",
                        schema={"type": "string", "pattern": ACTION_NAME})
    component: str | None = field("the component acted on", internal=True, default=None)
    method: str | None = field("the component method", internal=True, default=None)
    params: dict[str, Any] = field("the action's parameters", internal=True, factory=dict)
    loc: Loc | None = _loc()

    @property
    def is_component_method(self) -> bool:
        """True for ``component.method`` actions."""
        return self.method is not None


_DO_DOC = "one action or a list of actions, run in order"


@attrs.define(kw_only=True)
class FallbackSpec:
    """Actions to try when a component reports a failure."""

    do: list[ActionSpec] = field(_DO_DOC, schema={"$ref": "#/$defs/Do"})
    max_retries: int | None = field("tries of each action before the next (none: forever)",
                                    default=None,
                                    schema={"type": ["integer", "null"], "minimum": 0})
    loc: Loc | None = _loc()


@attrs.define(kw_only=True)
class FallbacksSpec:
    """A component's fallbacks, by failure level."""

    on_any_fail: FallbackSpec | None = field("on any failure", default=None)
    on_component_fail: FallbackSpec | None = field("when the component fails", default=None)
    on_algorithm_fail: FallbackSpec | None = field("when an algorithm fails", default=None)
    on_system_fail: FallbackSpec | None = field("when the system (an input...) fails",
                                                default=None)
    on_giveup: FallbackSpec | None = field("when every other fallback gave up", default=None)
    loc: Loc | None = _loc()


@attrs.define(kw_only=True)
class ComponentSpec:
    """A component: a BaseComponent class, its topics, configuration and fallbacks."""

    type: str = field("an entry point in group sugarcoat.components or package.module:Class",
                      schema={"type": "string", "minLength": 1})
    inputs: list[TopicSpec] = field("topic keys (or inline topics) the component reads",
                                    factory=list,
                                    schema={"type": "array", "items": _TOPIC_REF})
    outputs: list[TopicSpec] = field("topic keys (or inline topics) the component writes",
                                     factory=list,
                                     schema={"type": "array", "items": _TOPIC_REF})
    config: dict[str, Any] = field("the component's configuration (checked against its "
                                   "config class)", factory=dict, schema={"type": "object"})
    config_file: str | None = field("YAML/TOML/JSON configuration file, relative to the "
                                    "system file; `config` wins", default=None,
                                    schema={"type": "string", "minLength": 1})
    depends_on: list[str] = field("components that must be ACTIVE before this one",
                                  factory=list,
                                  schema={"type": "array", "uniqueItems": True,
                                          "items": {"type": "string", "pattern": IDENT}})
    fallbacks: FallbacksSpec | None = field("failure recovery", default=None)
    run: str = field("run type", default="timed", schema={"enum": list(RUN_TYPES)})
    host: str | None = field("the host (a key of `hosts`) whose launcher runs it; required "
                             "when the file declares hosts", default=None,
                             schema={"type": "string", "pattern": IDENT})
    node: str | None = field("its ROS node, relative to launch.namespace: NAME or "
                             "NAMESPACE/NAME (default: the component's key); an include "
                             "under a namespace sets it (front/battery)", default=None,
                             schema={"type": "string", "pattern": NODE_PATH,
                                     "maxLength": 128})
    name: str = field("the component's key (its ROS node name unless `node` says "
                      "otherwise)", internal=True, default="")
    loc: Loc | None = _loc()

    def address(self, launch_namespace: str = "") -> ComponentAddress:
        """Its node's address under ``launch_namespace`` (``/front/battery``).

        Raises:
            AddressError: ``node`` (or the key) is not a valid ROS name.
        """
        return parse_address(self.node or self.name, base=launch_namespace or None)


@attrs.define(kw_only=True)
class EventSpec:
    """An event: a condition on topic data and the actions it fires."""

    when: ConditionNode = field("a condition: a string in the condition grammar or the "
                                "structured form", schema={"$ref": "#/$defs/Condition"})
    do: list[ActionSpec] = field(_DO_DOC, schema={"$ref": "#/$defs/Do"})
    on_change: bool = field("fire only when the condition goes from false to true",
                            default=False, schema={"type": "boolean"})
    handle_once: bool = field("fire at most once in the system's life", default=False,
                              schema={"type": "boolean"})
    keep_event_delay: float = field("seconds after a firing during which it does not fire",
                                    default=0.0, schema={"type": "number", "minimum": 0})
    for_: float = field("seconds the condition must stay true before firing", key="for",
                        default=0.0, schema={"type": "number", "minimum": 0})
    name: str = field("the event's name", internal=True, default="")
    source: Any = field("the condition as written", internal=True, default=None)
    loc: Loc | None = _loc()


@attrs.define(kw_only=True)
class ArgSpec:
    """An argument of the file: given as NAME:=VALUE or by an including file."""

    type: str = field("the value's type", default="str", schema={"enum": list(ARG_TYPES)})
    default: Any = field("the value when none is given (none: the argument is required); "
                         "may use $(var), $(env), $(dirname)", default=None,
                         schema={"type": ["string", "number", "boolean"]})
    description: str = field("what the argument is for", default="",
                             schema={"type": "string"})
    choices: list[Any] | None = field("the allowed values", default=None,
                                      schema={"type": "array", "minItems": 1,
                                              "items": {"type": ["string", "number",
                                                                 "boolean"]}})
    value: Any = field("the value it had (given or default)", internal=True, default=None)
    loc: Loc | None = _loc()


@attrs.define(kw_only=True)
class HostSpec:
    """A machine that runs a share of the system (``sugar run FILE --host NAME``)."""

    description: str = field("what the machine is (the robot's board, a base station...)",
                             default="", schema={"type": "string"})
    main: bool = field("the host that runs the Monitor and every system event (at most one; "
                       "none: the first host)", default=False, schema={"type": "boolean"})
    address: str | None = field("its address for ROS_STATIC_PEERS (informative: shown by "
                                "--dry-run, used by docs/deployment.md)", default=None,
                                schema={"type": "string", "minLength": 1, "maxLength": 253})
    name: str = field("the host's name", internal=True, default="")
    loc: Loc | None = _loc()


@attrs.define(kw_only=True)
class IncludeSpec:
    """Another system file whose topics, components and events join this one."""

    file: str = field("the system file, relative to this one", schema={"type": "string",
                                                                       "minLength": 1})
    namespace: str | None = field("qualifies its names (lidar → NAMESPACE_lidar) and puts "
                                  "its ROS names under /NAMESPACE/", default=None,
                                  schema={"type": "string", "pattern": IDENT})
    args: dict[str, Any] = field("values of its args", factory=dict,
                                 schema={"type": "object",
                                         "propertyNames": {"pattern": IDENT}})
    loc: Loc | None = _loc()


@attrs.define(kw_only=True)
class SystemFile:
    """A whole system: topics, components, events, and how it runs."""

    version: int = field("format version", schema={"type": "integer",
                                                   "enum": list(SUPPORTED_VERSIONS)})
    name: str = field("the system's name", schema={"type": "string", "pattern": IDENT})
    components: dict[str, ComponentSpec] = field("component name (its ROS node name) to "
                                                 "component", schema={"minProperties": 1})
    launch: LaunchSpec = field("how the system runs", factory=LaunchSpec)
    topics: dict[str, TopicSpec] = field("topic key to topic", factory=dict)
    events: dict[str, EventSpec] = field("event name to event", factory=dict)
    hosts: dict[str, HostSpec] = field("host name to host: the machines the system is split "
                                       "over (none: one machine)", factory=dict)
    on_host_lost: list[ActionSpec] | None = field("actions the main host runs when another "
                                                  "host goes silent", default=None,
                                           schema={"$ref": "#/$defs/Do"})
    args: dict[str, ArgSpec] = field("arguments: name to declaration; used as $(var NAME)",
                                     factory=dict, eq=False)
    include: list[IncludeSpec] = field("system files merged into this one", factory=list,
                                       eq=False)
    file: str = field("the file it was read from", internal=True, default="", eq=False)
    loc: Loc | None = _loc()

    @property
    def main_host(self) -> str | None:
        """The main host: the one marked ``main``, else the first; ``None`` without hosts."""
        for name, host in self.hosts.items():
            if host.main:
                return name
        return next(iter(self.hosts), None)

    def host_of(self, component: str) -> str | None:
        """The host of a component (``None`` without hosts)."""
        comp = self.components.get(component)
        return comp.host if comp is not None else None

    def all_topics(self) -> list[TopicSpec]:
        """Declared topics, then inline ones (deduplicated by ROS name), in file order."""
        seen: dict[str, TopicSpec] = {t.name: t for t in self.topics.values()}
        for comp in self.components.values():
            for t in [*comp.inputs, *comp.outputs]:
                seen.setdefault(t.name, t)
        return list(seen.values())
