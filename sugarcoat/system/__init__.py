"""The declarative layer: system files (YAML/TOML) → validated, typed model.

Importing this package never imports rclpy; names are resolved lazily (PEP 562).
``sugarcoat.system.build`` (model → running objects) is not exported here, as it imports
ROS. Validation may import component classes (and so rclpy, since components subclass
LifecycleNode) but never calls ``rclpy.init`` nor creates a node. Both are checked in
fresh subprocesses by ``tests/system/test_isolation.py``: one imports every module of
this package and the offline CLI verbs, validates a file with injected classes and asserts
``"rclpy" not in sys.modules``; the other replaces ``rclpy.init`` and ``Node.__init__``
by functions that abort, then validates and graphs every example with the real demo
components.

Main entry points::

    from sugarcoat.system import validate_file, load_system, to_dot
    result = validate_file("robot.yaml")      # ValidationResult(model, diagnostics)
    system = load_system("robot.yaml")        # SystemFile, or SystemFileError(diagnostics=...)
"""

from __future__ import annotations

from sugarcoat._lazy import lazy_exports

_EXPORTS: dict[str, str] = {
    "Diagnostic": "sugarcoat.system.diagnostics",
    "render_text": "sugarcoat.system.diagnostics",
    "render_json": "sugarcoat.system.diagnostics",
    "Document": "sugarcoat.system.load",
    "UnreadableFileError": "sugarcoat.system.load",
    "load_document": "sugarcoat.system.load",
    "parse_text": "sugarcoat.system.load",
    "SystemFile": "sugarcoat.system.model",
    "LaunchSpec": "sugarcoat.system.model",
    "RestartSpec": "sugarcoat.system.model",
    "TopicSpec": "sugarcoat.system.model",
    "QoSSpec": "sugarcoat.system.model",
    "ComponentSpec": "sugarcoat.system.model",
    "FallbackSpec": "sugarcoat.system.model",
    "FallbacksSpec": "sugarcoat.system.model",
    "EventSpec": "sugarcoat.system.model",
    "ActionSpec": "sugarcoat.system.model",
    "system_schema": "sugarcoat.system.schema",
    "parse_condition": "sugarcoat.system.conditions",
    "parse_when": "sugarcoat.system.conditions",
    "to_condition": "sugarcoat.system.conditions",
    "Registry": "sugarcoat.system.registry",
    "default_registry": "sugarcoat.system.registry",
    "ValidationResult": "sugarcoat.system.validate",
    "validate_file": "sugarcoat.system.validate",
    "validate_text": "sugarcoat.system.validate",
    "load_system": "sugarcoat.system.validate",
    "to_dot": "sugarcoat.system.graph",
    "to_mermaid": "sugarcoat.system.graph",
    "render_graph": "sugarcoat.system.graph",
}

__all__ = sorted(_EXPORTS)


__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, globals())
