"""A faster, equivalent form of the system-file schema for in-process validation.

The committed schema (:func:`sugarcoat.system.schema.system_schema`) is plain draft
2020-12 for editors. Validating a file with 1,000 components and 3,000 events through it
spends most of its time resolving ``$ref`` and evaluating ``if`` sub-schemas. This module
rewrites it into the same constraints with two custom keywords of an extended
Draft202012Validator (built once):

- ``x-if-type: [TYPE, THEN, ELSE]`` for ``{"if": {"type": TYPE}, "then": ..., "else": ...}``;
- ``x-dispatch: {key, cases, patterns}`` for an ``allOf`` of
  ``if {properties: {KEY: {const|pattern}}} then ...`` branches (the action table);

and inlines ``$ref`` (the inlined schema is a graph: ``Condition`` refers to itself).
Errors keep the same validators, messages and paths as with the committed schema.
"""

from __future__ import annotations

import functools
import re
from collections.abc import Iterator
from typing import Any

import jsonschema
from jsonschema import validators as js_validators

__all__ = ["fast_schema", "fast_validator"]


def _if_type(validator: Any, value: Any, instance: Any, schema: Any) -> Iterator[Any]:
    type_name, then, otherwise = value
    branch = then if validator.is_type(instance, type_name) else otherwise
    if branch is not None and not _quick_ok(branch, instance):
        yield from validator.descend(instance, branch)


def _dispatch(validator: Any, value: Any, instance: Any, schema: Any) -> Iterator[Any]:
    if not isinstance(instance, dict):
        return
    key = instance.get(value["key"])
    if not isinstance(key, str):
        return
    branch = value["cases"].get(key)
    if branch is None:
        for pattern, sub in value["patterns"]:
            if pattern.search(key):
                branch = sub
                break
    if branch is not None:
        yield from validator.descend(instance, branch)


_PY_TYPES: dict[str, type | tuple[type, ...]] = {"string": str, "object": dict,
                                                  "array": list, "boolean": bool}


@functools.lru_cache(maxsize=256)
def _regex(pattern: str) -> re.Pattern[str]:
    return re.compile(pattern)


def _number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _unique(items: list[Any]) -> bool:
    scalars = [x for x in items if isinstance(x, str)]
    return len(scalars) == len(items) and len(set(scalars)) == len(scalars)


def _is(v: Any, type_name: str) -> bool:
    if type_name == "number":
        return _number(v)
    if type_name == "integer":
        return isinstance(v, int) and not isinstance(v, bool)
    py = _PY_TYPES.get(type_name)
    return py is not None and isinstance(v, py)


def _quick_ok(schema: dict[str, Any], v: Any) -> bool:
    """True only when ``v`` surely satisfies ``schema`` (else: let jsonschema decide).

    A conservative fast path over the keywords this schema uses: any other keyword (or
    any doubt, e.g. ``1.0`` for an integer) answers False, and jsonschema then validates
    that value and reports its errors. Depth is bounded by the document's (the loader
    caps nesting).
    """
    for key, want in schema.items():
        if key == "type":
            if want == "number":
                ok = _number(v)
            elif want == "integer":
                ok = isinstance(v, int) and not isinstance(v, bool)
            else:
                py = _PY_TYPES.get(want) if isinstance(want, str) else None
                ok = py is not None and isinstance(v, py)
        elif key == "const":
            ok = type(v) is type(want) and v == want
        elif key == "uniqueItems":
            ok = isinstance(v, list) and (not want or _unique(v))
        elif key == "enum":
            ok = any(type(v) is type(w) and v == w for w in want)
        elif key == "minimum":
            ok = _number(v) and v >= want
        elif key == "exclusiveMinimum":
            ok = _number(v) and v > want
        elif key == "minLength":
            ok = isinstance(v, str) and len(v) >= want
        elif key == "pattern":
            ok = isinstance(v, str) and _regex(want).search(v) is not None
        elif key == "x-if-type":
            branch = want[1] if _is(v, want[0]) else want[2]
            ok = branch is None or (isinstance(branch, dict) and _quick_ok(branch, v))
        elif key == "properties":
            ok = isinstance(v, dict) and all(
                k not in v or (isinstance(sub, dict) and _quick_ok(sub, v[k]))
                for k, sub in want.items())
        elif key == "additionalProperties":
            props = schema.get("properties", {})
            if want is False:
                ok = isinstance(v, dict) and all(k in props for k in v)
            else:
                ok = isinstance(v, dict) and isinstance(want, dict) and all(
                    _quick_ok(want, x) for k, x in v.items() if k not in props)
        elif key == "required":
            ok = isinstance(v, dict) and all(k in v for k in want)
        elif key == "minProperties":
            ok = isinstance(v, dict) and len(v) >= want
        elif key == "minItems":
            ok = isinstance(v, list) and len(v) >= want
        elif key == "items":
            ok = isinstance(v, list) and isinstance(want, dict) and all(
                _quick_ok(want, x) for x in v)
        elif key == "propertyNames":
            ok = isinstance(v, dict) and isinstance(want, dict) and all(
                _quick_ok(want, k) for k in v)
        elif key == "x-dispatch":
            ok = isinstance(v, dict) and _dispatch_ok(want, v)
        else:
            return False
        if not ok:
            return False
    return True


def _dispatch_ok(value: dict[str, Any], instance: dict[str, Any]) -> bool:
    key = instance.get(value["key"])
    if not isinstance(key, str):
        return True
    branch = value["cases"].get(key)
    if branch is None:
        branch = next((sub for pattern, sub in value["patterns"] if pattern.search(key)), None)
    return branch is None or _quick_ok(branch, instance)


def _properties(validator: Any, properties: Any, instance: Any, schema: Any) -> Iterator[Any]:
    if not isinstance(instance, dict):
        return
    for prop, sub in properties.items():
        if prop in instance:
            value = instance[prop]
            if isinstance(sub, dict) and _quick_ok(sub, value):
                continue
            yield from validator.descend(value, sub, path=prop, schema_path=prop)


def _items(validator: Any, items: Any, instance: Any, schema: Any) -> Iterator[Any]:
    if not isinstance(instance, list) or "prefixItems" in schema:
        yield from _DRAFT_ITEMS(validator, items, instance, schema)
        return
    for index, item in enumerate(instance):
        if isinstance(items, dict) and _quick_ok(items, item):
            continue
        yield from validator.descend(item, items, path=index)


_DRAFT_ITEMS = jsonschema.Draft202012Validator.VALIDATORS["items"]
_FastValidator = js_validators.extend(
    jsonschema.Draft202012Validator,
    {"x-if-type": _if_type, "x-dispatch": _dispatch, "properties": _properties,
     "items": _items})


def _dispatch_of(branches: list[Any]) -> dict[str, Any] | None:
    cases: dict[str, Any] = {}
    patterns: list[tuple[re.Pattern[str], Any]] = []
    key = None
    for b in branches:
        cond = b.get("if") if isinstance(b, dict) else None
        if not isinstance(cond, dict) or set(b) != {"if", "then"}:
            return None
        props = cond.get("properties") or {}
        if len(props) != 1:
            return None
        (k, test), = props.items()
        if key not in (None, k):
            return None
        key = k
        if "const" in test:
            cases[test["const"]] = b["then"]
        elif "pattern" in test:
            patterns.append((re.compile(test["pattern"]), b["then"]))
        else:
            return None
    return {"key": key, "cases": cases, "patterns": patterns}


def fast_schema(schema: dict[str, Any]) -> dict[str, Any]:
    """The rewritten (graph-shaped) schema; see the module docstring."""
    defs = schema.get("$defs", {})
    done: dict[str, dict[str, Any]] = {}

    def conv(node: Any) -> Any:
        if isinstance(node, list):
            return [conv(x) for x in node]
        if not isinstance(node, dict):
            return node
        ref = node.get("$ref")
        if isinstance(ref, str) and ref.startswith("#/$defs/") and len(node) <= 2:
            name = ref.rsplit("/", 1)[1]
            if name not in done:
                done[name] = {}
                done[name].update(conv(defs[name]))
            return done[name]
        out: dict[str, Any] = {}
        for k, v in node.items():
            if k in ("description", "default", "$defs", "$schema", "$id", "title"):
                continue
            if k == "properties":
                out[k] = {name: conv(sub) for name, sub in v.items()}
            else:
                out[k] = v if k in ("const", "enum") else conv(v)
        cond = node.get("if")
        if isinstance(cond, dict) and set(cond) == {"type"} and isinstance(cond["type"], str):
            out.pop("if")
            out["x-if-type"] = [cond["type"], out.pop("then", None), out.pop("else", None)]
        if isinstance(node.get("allOf"), list):
            dispatch = _dispatch_of(out["allOf"])
            if dispatch is not None:
                out.pop("allOf")
                out["x-dispatch"] = dispatch
        return out

    return conv(schema)


@functools.cache
def fast_validator() -> Any:
    """The validator over :func:`fast_schema` of the system schema, built once."""
    from sugarcoat.system.schema import system_schema

    return _FastValidator(fast_schema(system_schema()))
