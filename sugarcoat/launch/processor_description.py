"""Topic processors of a component, described for its component process.

``add_publisher_preprocessor`` / ``add_callback_postprocessor`` take Python callables. A
component process rebuilds them by name: ``{"pre"|"post": {topic: ["module:qualname"]}}``
in the description. A function of the script being run (``__main__``) is found in that
script, imported as a module in the component process exactly like a component class
(:mod:`sugarcoat.launch.class_import`); the script's path travels in the description's
``import_from``. Anything else (a lambda, a nested function, a bound method, a callable
object) is refused by name — at ``add_pkg(..., multiprocessing=True)`` when the processor
is already set, else when the launcher starts — never dropped.
"""

from __future__ import annotations

from typing import Any

from sugarcoat.errors import LaunchError

__all__ = ["describe_processors"]

_KINDS = {"pre": "publisher preprocessor", "post": "callback postprocessor"}


def describe_processors(component: Any, name: str
                        ) -> tuple[dict[str, dict[str, list[str]]] | None, str | None]:
    """``(description or None, script path or None)`` of ``component``'s processors.

    Raises:
        LaunchError: a processor another process cannot import; the message names the
            component, the topic and the processor, and says what to do.
    """
    from sugarcoat.launch.class_import import function_origin

    getter = getattr(component, "processors", None)
    table = getter() if callable(getter) else None
    out: dict[str, dict[str, list[str]]] = {}
    script: str | None = None
    for kind, by_topic in (table or {}).items():
        for topic_name, fns in by_topic.items():
            for i, fn in enumerate(fns):
                path = f"components.{name}.processors.{kind}.{topic_name}[{i}]"
                ref, fn_script = function_origin(
                    fn, f"{_KINDS.get(kind, kind)} of {name}.{topic_name}", path)
                if fn_script is not None:
                    if script is not None and script != fn_script:  # pragma: no cover
                        raise LaunchError("processors from two scripts", path=path,
                                          got=fn_script, expected=script)
                    script = fn_script
                out.setdefault(kind, {}).setdefault(topic_name, []).append(ref)
    return out or None, script
