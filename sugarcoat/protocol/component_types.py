"""Component types: how a ``type:`` of the system file names a class, and its config class.

A type is either ``package.module:Class`` (imported as written, nothing evaluated) or the
name of an entry point of :data:`COMPONENT_GROUP`. An entry point name offered by two
distributions is refused (which one would run is an accident of install order): the
error names both and suggests the import path. Pure: importlib and importlib.metadata,
no rclpy (importing the class may import it, of course).

Example:
    >>> find_type("pkg.mod:Cls")
    'pkg.mod:Cls'
    >>> load_type("collections:OrderedDict", "od").__name__
    'OrderedDict'
"""

from __future__ import annotations

import functools
import importlib
import importlib.metadata as md
import types
import typing
from collections.abc import Callable
from typing import Any

from sugarcoat.errors import ComponentError

__all__ = [
    "ACTION_GROUP",
    "COMPONENT_GROUP",
    "annotated_config",
    "entry_points_of",
    "find_type",
    "load_type",
    "one_provider",
    "optional_args",
]

COMPONENT_GROUP = "sugarcoat.components"
"""The entry point group of component types."""

ACTION_GROUP = "sugarcoat.actions"
"""The entry point group of third-party system actions."""


@functools.cache
def entry_points_of(group: str) -> dict[str, list[tuple[str, str]]]:
    """Entry points of a group: name → ``[(distribution, "module:attr"), ...]`` (deduplicated)."""
    out: dict[str, list[tuple[str, str]]] = {}
    for ep in md.entry_points(group=group):
        dist = ep.dist.name if ep.dist is not None else "?"
        item = (dist, ep.value)
        if item not in out.setdefault(ep.name, []):
            out[ep.name].append(item)
    return out


def one_provider(group: str, name: str) -> str | None:
    """The ``module:attr`` of entry point ``name`` of ``group`` (None: there is none).

    Raises:
        ComponentError: several distributions offer ``name``.
    """
    providers = entry_points_of(group).get(name)
    if not providers:
        return None
    if len(providers) > 1:
        dists = sorted({d for d, _ in providers})
        raise ComponentError(
            f"'{name}' is offered by several distributions: {', '.join(dists)}",
            hint=f"uninstall one, or use an import path (package.module:Class) "
                 f"instead of '{name}'", got=name)
    return providers[0][1]


def find_type(type_name: str, entry_points: bool = True) -> str | None:
    """The import target (``module:attr``) a component type names; None when unknown.

    Raises:
        ComponentError: an entry point name offered by several distributions.
    """
    if ":" in type_name:
        return type_name
    return one_provider(COMPONENT_GROUP, type_name) if entry_points else None


def load_type(target: str, type_name: str) -> type:
    """Import ``module:attr`` (for the type written ``type_name``) and check it is a class.

    Raises:
        ComponentError: the module cannot be imported (or raised while importing), has no
            such attribute, or the attribute is not a class.
    """
    module_name, _, attr = target.partition(":")
    try:
        obj: Any = importlib.import_module(module_name)
    except ImportError as exc:
        raise ComponentError(f"cannot import module '{module_name}' for '{type_name}': {exc}",
                             got=type_name,
                             hint="install the package or put its directory on PYTHONPATH"
                             ) from exc
    except Exception as exc:  # noqa: BLE001 - a broken plugin must not crash validation
        raise ComponentError(f"importing '{module_name}' failed: {type(exc).__name__}: {exc}",
                             got=type_name) from exc
    for part in attr.split(".") if attr else []:
        if not hasattr(obj, part):
            raise ComponentError(f"module '{module_name}' has no attribute '{attr}'",
                                 got=type_name)
        obj = getattr(obj, part)
    if not isinstance(obj, type):
        raise ComponentError(f"'{type_name}' is not a class", got=type_name)
    return obj


def optional_args(tp: Any) -> tuple[Any, ...]:
    """The classes of an annotation: ``X | Y | None`` → ``(X, Y)``; another → ``(tp,)``."""
    if typing.get_origin(tp) in (typing.Union, types.UnionType):
        return tuple(a for a in typing.get_args(tp) if a is not type(None))
    return (tp,)


def annotated_config(cls: type, accept: Callable[[type], bool]) -> type | None:
    """The config class ``cls`` declares: the annotation of ``__init__``'s ``config``
    parameter, from the nearest class of the MRO that annotates it with a class ``accept``
    takes (``X | None`` unwrapped); None when no class does.

    Args:
        cls: the component class.
        accept: which annotations are config classes (e.g. a BaseComponentConfig subclass).
    """
    for klass in cls.__mro__:
        init = vars(klass).get("__init__")
        if init is None:
            continue
        try:
            hint = typing.get_type_hints(init).get("config")
        except Exception:  # noqa: BLE001, S112 - unresolvable annotations: look further up
            continue
        for c in optional_args(hint):
            if isinstance(c, type) and accept(c):
                return c
    return None
