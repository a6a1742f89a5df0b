"""A component's whole description as JSON: what a component process is started from.

The launcher describes each component (class import path, name, namespace, config dict,
inputs/outputs as Topic dicts, fallbacks, extra constructor kwargs) and passes the JSON to
``python -m sugarcoat.launch.executable`` (``--description JSON`` or ``@file``). Nothing is
pickled or evaluated: the class is resolved by import path or by its entry point name in the
``sugarcoat.components`` group, and every value is plain JSON.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any

from sugarcoat.errors import ComponentError, LaunchError
from sugarcoat.protocol.address import ComponentAddress
from sugarcoat.protocol.component_types import COMPONENT_GROUP, find_type, load_type

__all__ = ["ComponentSpec", "resolve_class", "describe_component", "ENTRY_POINT_GROUP"]

ENTRY_POINT_GROUP = COMPONENT_GROUP


@dataclass
class ComponentSpec:
    """Everything needed to build one component in a fresh process.

    Args:
        name: the ROS node name.
        component_type: ``package.module:ClassName`` or an entry point name (``demo.flaky``).
        config: the configuration as a dict (structured by the class's config class).
        inputs: input topics as ``Topic.to_dict()`` dicts.
        outputs: output topics as dicts.
        fallbacks: the fallbacks as a dict (``ComponentFallbacks.to_dict()``), if any.
        namespace: ROS namespace.
        config_file: a configuration file the component loads (its section).
        kwargs: further JSON-able constructor keyword arguments.
        fallbacks_obj: the live fallbacks object, launcher side only (never serialised):
            its ``on_giveup`` system actions run in the launcher when the process gives up.
        events: the events the component hosts (all their actions are its own), each
            ``{"event": Event.to_dict(), "actions": [{"method": name, "kwargs": {}}],
            "topic_aliases": {key: topic_name}}`` (aliases for ``${key.field}``);
            attached with ``add_event_actions`` when built (watched while ACTIVE).
        import_from: where a described live component's class comes from
            (``{"script": path | None, "sys_path": [...]}``, see
            :mod:`sugarcoat.launch.class_import`); None for an installed class.
        processors: topic processors by name (:mod:`sugarcoat.launch.processor_description`).
        rclpy_log_level: level of ROS's own loggers in the component's process
            (:mod:`sugarcoat.launch.log_levels`); None: ROS's default.
        node_name: its ROS node name when it is not ``name`` (an included
            ``front_battery`` is node ``battery`` in namespace ``/front``).
    """

    name: str
    component_type: str
    config: dict[str, Any] = field(default_factory=dict)
    inputs: list[dict[str, Any]] = field(default_factory=list)
    outputs: list[dict[str, Any]] = field(default_factory=list)
    fallbacks: dict[str, Any] | None = None
    namespace: str = ""
    config_file: str | None = None
    kwargs: dict[str, Any] = field(default_factory=dict)
    fallbacks_obj: Any = field(default=None, repr=False, compare=False)
    events: list[dict[str, Any]] = field(default_factory=list)
    import_from: dict[str, Any] | None = None
    processors: dict[str, dict[str, list[str]]] | None = None
    rclpy_log_level: str | None = None
    node_name: str | None = None

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-able dict (without ``fallbacks_obj``; ``events`` only when any)."""
        data = {
            "name": self.name,
            "component_type": self.component_type,
            "config": self.config,
            "inputs": self.inputs,
            "outputs": self.outputs,
            "fallbacks": self.fallbacks,
            "namespace": self.namespace,
            "config_file": self.config_file,
            "kwargs": self.kwargs,
        }
        if self.events:
            data["events"] = self.events
        if self.import_from:
            data["import_from"] = self.import_from
        if self.processors:
            data["processors"] = self.processors
        if self.rclpy_log_level:
            data["rclpy_log_level"] = self.rclpy_log_level
        if self.node_name:
            data["node_name"] = self.node_name
        return data

    def to_json(self) -> str:
        """JSON text; raises LaunchError naming the component if something isn't JSON-able."""
        try:
            return json.dumps(self.to_dict())
        except (TypeError, ValueError) as exc:
            raise LaunchError(
                f"component {self.name!r} cannot be described as JSON: {exc}",
                path=f"components.{self.name}",
                hint="configs, topics and kwargs of a process component must be plain data",
            ) from exc

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> ComponentSpec:
        """Inverse of :meth:`to_dict`; unknown keys are an error."""
        if not isinstance(data, dict):
            raise LaunchError("a component description must be a JSON object", got=data)
        known = {
            "name", "component_type", "config", "inputs", "outputs", "fallbacks",
            "namespace", "config_file", "kwargs", "events", "import_from", "processors",
            "rclpy_log_level",
            "node_name",
        }
        extra = set(data) - known
        if extra:
            raise LaunchError(
                f"unknown keys in component description: {sorted(extra)}",
                expected=sorted(known),
                got=sorted(extra),
            )
        if "name" not in data or "component_type" not in data:
            raise LaunchError("a component description needs 'name' and 'component_type'")
        if data.get("rclpy_log_level") is not None:
            from sugarcoat.launch.log_levels import check_rclpy_level

            check_rclpy_level(data["rclpy_log_level"], path="description.rclpy_log_level")
        return cls(**data)

    @classmethod
    def from_json(cls, text: str) -> ComponentSpec:
        """Parse JSON text (never evaluated)."""
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise LaunchError(f"component description is not valid JSON: {exc}") from exc
        return cls.from_dict(data)

    @property
    def address(self) -> ComponentAddress:
        """Its node's address (``node_name`` or ``name`` in ``namespace``).

        Raises:
            AddressError: not a valid ROS name.
        """
        return ComponentAddress.make(self.node_name or self.name, self.namespace)

    @property
    def fqn(self) -> str:
        """Fully qualified node name, e.g. ``/ns/driver``."""
        return self.address.fqn

    def resolve(self) -> type:
        """The component class (imported; a script of ``import_from`` is loaded as a
        module, see :mod:`sugarcoat.launch.class_import`)."""
        path = f"components.{self.name}.type"
        if self.import_from:
            from sugarcoat.launch.class_import import load_class

            cls = load_class(self.component_type, self.import_from, path=path)
            if cls is not None:
                return cls
        return resolve_class(self.component_type, path=path)

    def build(self, **extra: Any) -> Any:
        """Construct the component in this process (rclpy must already be initialised).

        A ``BaseComponent`` subclass gets typed topics, config and fallbacks; any other
        class (e.g. a raw ``LifecycleNode`` subclass) gets ``component_name`` plus the
        plain values.
        """
        cls = self.resolve()
        kwargs: dict[str, Any] = dict(self.kwargs)
        kwargs.update(extra)
        if self.namespace:
            kwargs["namespace"] = self.namespace
        if _is_base_component(cls):
            from sugarcoat.io.topic import Topic

            if self.inputs:
                kwargs["inputs"] = [Topic.from_dict(t) for t in self.inputs]
            if self.outputs:
                kwargs["outputs"] = [Topic.from_dict(t) for t in self.outputs]
            if self.config:
                kwargs["config"] = dict(self.config)  # structured (and checked) by the class
            if self.config_file:
                kwargs["config_file"] = self.config_file
            if self.fallbacks:
                import sugarcoat.actions  # noqa: F401 - registers the system-action builder

                kwargs["fallbacks"] = dict(self.fallbacks)  # ComponentFallbacks.from_dict
        else:
            for key in ("inputs", "outputs", "config"):
                value = getattr(self, key)
                if value:
                    kwargs[key] = value
        node = cls(component_name=self.node_name or self.name, **kwargs)
        if self.processors:
            try:
                self._attach_processors(node)
            except Exception:
                node.destroy_node()
                raise
        if self.events:
            try:
                self._attach_events(node)
            except Exception:
                node.destroy_node()
                raise
        return node

    def _attach_processors(self, node: Any) -> None:
        """Topic pre/post-processors by ``module:function`` (module-level functions; a
        ``__main__`` one from the launcher's script, see ``class_import``)."""
        from sugarcoat.launch.class_import import load_object

        adders = {"pre": "add_publisher_preprocessor", "post": "add_callback_postprocessor"}
        for kind, by_topic in (self.processors or {}).items():
            if kind not in adders or not isinstance(by_topic, dict):
                raise LaunchError(f"unknown processor kind {kind!r}", expected=sorted(adders),
                                  path=f"components.{self.name}.processors", got=kind)
            for topic_name, refs in by_topic.items():
                for ref in refs:
                    obj = load_object(
                        str(ref), self.import_from or {}, what="processor",
                        path=f"components.{self.name}.processors.{kind}.{topic_name}")
                    getattr(node, adders[kind])(topic_name, obj)

    def _attach_events(self, node: Any) -> None:
        """Hand the hosted events to the component (its own actions, by name)."""
        from sugarcoat.core.action import Action
        from sugarcoat.core.event import Event

        if not hasattr(node, "add_event_actions"):
            raise LaunchError(f"component {self.name!r} cannot host events",
                              path=f"components.{self.name}", got=type(node).__name__)
        registered = node.get_actions() if hasattr(node, "get_actions") else {}
        for i, item in enumerate(self.events):
            event = Event.from_dict(item["event"])
            actions = []
            for a in item["actions"]:
                method = a["method"]
                if method not in registered:
                    raise LaunchError(f"component {self.name!r} has no action {method!r}",
                                      path=f"components.{self.name}.events[{i}]",
                                      expected=sorted(registered), got=method)
                actions.append(Action(getattr(node, method), kwargs=dict(a.get("kwargs") or {}),
                                      topic_aliases=item.get("topic_aliases") or None))
            node.add_event_actions(event, actions)


def _is_base_component(cls: type) -> bool:
    """True for a BaseComponent subclass (``build`` runs where rclpy is initialised)."""
    from sugarcoat.core.component import BaseComponent

    return isinstance(cls, type) and issubclass(cls, BaseComponent)


def resolve_class(spec: str, path: str | None = None) -> type:
    """Resolve ``package.module:Class`` or an entry point name to a class (no eval), by
    the rules of :mod:`sugarcoat.protocol.component_types` (an entry point name offered
    by several distributions is refused).

    Raises:
        LaunchError: unknown, ambiguous, not importable or not a class.
    """
    try:
        target = find_type(spec)
        if target is None:
            raise LaunchError(
                f"unknown component type {spec!r}",
                path=path,
                expected=f"an entry point of {ENTRY_POINT_GROUP!r} or 'package.module:Class'",
                got=spec,
            )
        return load_type(target, spec)
    except ComponentError as exc:
        raise LaunchError(exc.message, path=path, got=spec, hint=exc.hint,
                          expected=exc.expected or "an importable 'package.module:Class'",
                          ) from exc


def _topic_dicts(component: Any, attrs: tuple[str, ...]) -> list[dict[str, Any]]:
    for attr in attrs:
        topics = getattr(component, attr, None)
        if topics:
            return [t.to_dict() if hasattr(t, "to_dict") else dict(t) for t in topics]
    return []


def describe_component(component: Any) -> ComponentSpec:
    """Describe a live component object so that it can be rebuilt in another process.

    Reads its class, name, namespace, ``config.asdict()``, input/output topics and
    fallbacks.
    """
    if isinstance(component, ComponentSpec):
        return component
    cls = type(component)
    name = component.get_name() if hasattr(component, "get_name") else component.name
    namespace = component.get_namespace() if hasattr(component, "get_namespace") else ""
    namespace = "" if namespace == "/" else namespace
    config = getattr(component, "config", None)
    config_dict: dict[str, Any] = {}
    if config is not None:
        config_dict = config.asdict() if hasattr(config, "asdict") else dict(config)
    fallbacks = getattr(component, "fallbacks", None)
    from sugarcoat.launch.fallback_description import describe_fallbacks

    fb_dict = describe_fallbacks(fallbacks, name)  # each level alone; refuses, never drops
    from sugarcoat.launch.class_import import class_origin

    component_type, import_from = class_origin(cls)
    from sugarcoat.launch.processor_description import describe_processors

    processors, script = describe_processors(component, name)
    if script is not None:  # a processor of the script being run: the child imports it
        import_from = {**import_from, "script": script}
    return ComponentSpec(
        name=name,
        processors=processors,
        component_type=component_type,
        import_from=import_from,
        config=config_dict,
        inputs=_topic_dicts(component, ("in_topics", "inputs", "_inputs")),
        outputs=_topic_dicts(component, ("out_topics", "outputs", "_outputs")),
        fallbacks=fb_dict,
        namespace=namespace,
        config_file=getattr(component, "config_file", None),
        fallbacks_obj=fallbacks,
    )
