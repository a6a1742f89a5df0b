"""The JSON Schema of system files, generated from :mod:`sugarcoat.system.model`.

``python -m sugarcoat.system.schema [OUT]`` writes it (default:
``schemas/system.schema.json`` of the source tree); a test fails when the committed file
is stale. Every object is closed (``additionalProperties: false``) except the parameter map
of a third-party action, which the schema cannot know.
"""

from __future__ import annotations

import json
import sys
import types
import typing
from pathlib import Path
from typing import Any

import attrs

from sugarcoat.system import model
from sugarcoat.system.conditions import COMPARE_OPS, SET_OPS

__all__ = ["SCHEMA_ID", "DEFAULT_SCHEMA_PATH", "system_schema", "schema_text", "main",
           "write_schema"]

SCHEMA_ID = "https://sugarcoat.dev/schemas/system.schema.json"
DEFAULT_SCHEMA_PATH = Path(__file__).resolve().parents[2] / "schemas" / "system.schema.json"
_SCALARS: dict[Any, dict[str, Any]] = {
    int: {"type": "integer"},
    float: {"type": "number"},
    str: {"type": "string"},
    bool: {"type": "boolean"},
    Any: {},
}


class _Gen:
    def __init__(self) -> None:
        self.defs: dict[str, Any] = {}

    def ref(self, cls: type) -> dict[str, Any]:
        name = cls.__name__
        if name not in self.defs:
            self.defs[name] = {}
            self.defs[name] = self.object_schema(cls)
        return {"$ref": f"#/$defs/{name}"}

    def type_schema(self, tp: Any) -> dict[str, Any]:
        origin = typing.get_origin(tp)
        args = typing.get_args(tp)
        if origin in (typing.Union, types.UnionType):
            rest = [a for a in args if a is not type(None)]
            return self.type_schema(rest[0]) if len(rest) == 1 else {}
        if origin is list:
            return {"type": "array", "items": self.type_schema(args[0])}
        if origin is dict:
            value = self.type_schema(args[1])
            if attrs.has(args[1]):
                return {"type": "object", "propertyNames": {"pattern": model.IDENT},
                        "additionalProperties": value}
            return {"type": "object"}
        if attrs.has(tp):
            return self.ref(tp)
        return dict(_SCALARS.get(tp, {}))

    def object_schema(self, cls: type) -> dict[str, Any]:
        hints = typing.get_type_hints(cls, vars(model))
        props: dict[str, Any] = {}
        required: list[str] = []
        for a in attrs.fields(cls):
            meta = a.metadata
            if meta.get("internal"):
                continue
            key = meta.get("key") or a.name
            extra = dict(meta.get("schema") or {})
            if "$ref" in extra or "if" in extra:
                prop = extra
            else:
                prop = {**self.type_schema(hints[a.name]), **extra}
            prop = {"description": meta["doc"], **prop}
            if a.default is attrs.NOTHING:
                required.append(key)
            elif not isinstance(a.default, attrs.Factory) and a.default is not None:
                prop["default"] = a.default
            elif isinstance(a.default, attrs.Factory) and a.default.factory in (list, dict):
                prop["default"] = a.default.factory()
            props[key] = prop
        out: dict[str, Any] = {
            "type": "object",
            "description": (cls.__doc__ or "").strip().splitlines()[0],
            "properties": props,
            "additionalProperties": False,
        }
        if required:
            out["required"] = required
        return out


def _action_schema() -> dict[str, Any]:
    branches: list[dict[str, Any]] = []
    known: dict[str, Any] = {}
    for name, (doc, params) in sorted(model.BUILTIN_ACTIONS.items()):
        props: dict[str, Any] = {"action": {"const": name, "description": doc}}
        for p in params:
            props[p.name] = {"description": p.doc, **p.schema}
            known.setdefault(p.name, {"description": p.doc})
        then: dict[str, Any] = {"properties": props, "additionalProperties": False}
        req = [p.name for p in params if p.required]
        if req:
            then["required"] = req
        branches.append({"if": {"properties": {"action": {"const": name}},
                                "required": ["action"]}, "then": then})
    branches.append({
        "if": {"properties": {"action": {"type": "string", "pattern": r"\."}},
               "required": ["action"]},
        "then": {"properties": {
            "action": {"description": "component.method"},
            "args": {"type": "object", "description": "keyword arguments of the method"}},
            "additionalProperties": False},
    })
    return {
        "description": "an action: 'component.method' (or, in a fallback, one of the "
                       "component's own actions), or a map with 'action' and its parameters",
        "if": {"type": "string"},
        "then": {"pattern": model.ACTION_NAME},
        "else": {
            "type": "object",
            "required": ["action"],
            "properties": {
                "action": {"type": "string", "pattern": model.ACTION_NAME,
                           "description": "component.method, a built-in action ("
                           + ", ".join(sorted(model.BUILTIN_ACTIONS))
                           + ") or an action of the sugarcoat.actions entry point group"},
                "args": {"description": "keyword arguments of a component method"},
                **known,
            },
            "allOf": branches,
        },
    }


def _condition_schema() -> dict[str, Any]:
    cond = {"$ref": "#/$defs/Condition"}
    return {
        "description": "a condition: 'battery.data < 20 and not alerts', or the structured "
                       "form {all}, {any}, {not}, {field, op, value}, {topic}",
        "if": {"type": "string"},
        "then": {"minLength": 1},
        "else": {
            "type": "object",
            "minProperties": 1,
            "additionalProperties": False,
            "properties": {
                "all": {"type": "array", "minItems": 1, "items": cond,
                        "description": "every condition holds"},
                "any": {"type": "array", "minItems": 1, "items": cond,
                        "description": "at least one condition holds"},
                "not": {**cond, "description": "the condition does not hold"},
                "field": {"type": "string", "description": "a field path: topic.field..."},
                "op": {"enum": list(COMPARE_OPS + SET_OPS), "description": "the operator"},
                "value": {"description": "the literal compared with the field"},
                "topic": {"type": "string", "pattern": model.IDENT,
                          "description": "a topic key: true while a fresh message arrived"},
            },
        },
    }


def system_schema() -> dict[str, Any]:
    """The JSON Schema (draft 2020-12) of system files, generated from the model."""
    gen = _Gen()
    root = gen.object_schema(model.SystemFile)
    gen.defs["Action"] = _action_schema()
    gen.defs["Do"] = {
        "description": "one action or a list of actions, run in order",
        "if": {"type": "array"},
        "then": {"minItems": 1, "items": {"$ref": "#/$defs/Action"}},
        "else": {"$ref": "#/$defs/Action"},
    }
    gen.defs["Condition"] = _condition_schema()
    gen.ref(model.TopicSpec)
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": SCHEMA_ID,
        "title": "Sugarcoat system file",
        **root,
        "$defs": dict(sorted(gen.defs.items())),
    }


def schema_text() -> str:
    """The schema as committed: indented JSON with a final newline."""
    return json.dumps(system_schema(), indent=2) + "\n"


def write_schema(text: str, default: Path, argv: list[str] | None = None) -> int:
    """A schema module's ``main``: write ``text`` to ``argv[0]`` (else ``default``).

    Args:
        text: the schema as committed (see :func:`schema_text`).
        default: where it goes without an argument.
        argv: the arguments (None: ``sys.argv[1:]``).
    """
    args = sys.argv[1:] if argv is None else argv
    out = Path(args[0]) if args else default
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text, encoding="utf-8")
    print(f"wrote {out}")
    return 0


def main(argv: list[str] | None = None) -> int:
    """Write the schema to ``argv[0]`` (default :data:`DEFAULT_SCHEMA_PATH`)."""
    return write_schema(schema_text(), DEFAULT_SCHEMA_PATH, argv)


if __name__ == "__main__":
    raise SystemExit(main())
