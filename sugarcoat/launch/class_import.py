"""Finding a component class in a component process: the same class as the launcher's.

A recipe run as ``python my_recipe.py`` may define its component classes in the script
itself (``__main__``) or import them from a module only the launcher's ``sys.path`` knows.
The launcher describes where the class comes from (:func:`class_origin`):

* ``component_type`` ``module:Qualname`` (``__main__`` run with ``-m pkg.mod`` becomes
  ``pkg.mod``; a script becomes ``__main__`` plus the script's path);
* ``import_from`` ``{"script": path or None, "sys_path": [...]}``: the launcher's
  ``sys.path`` without the current directory (``""``, ``"."`` or the cwd itself never
  reach a child: a ``json.py`` in the cwd must not run inside every component) and without
  entries that do not exist.

The child (:func:`load_class`) extends its ``sys.path`` with those entries (plus the
script's directory unless it is the cwd) and imports the script *as a module* named
``__sugarcoat_script_<stem>__``: its ``if __name__ == "__main__":`` block does not run,
components it builds at module level get no node
(:func:`sugarcoat.core.node_init.deferring_nodes`) and a ``Launcher.bringup()`` at module
level stops the import there (:class:`ScriptImportStop`): the classes defined above it are
used. Nothing is evaluated but the user's own script, which the user runs anyway.
"""

from __future__ import annotations

import contextlib
import importlib
import importlib.util
import inspect
import os
import re
import sys
import threading
from collections.abc import Iterator
from pathlib import Path
from types import ModuleType
from typing import Any

from sugarcoat.errors import LaunchError

__all__ = ["class_origin", "function_origin", "load_class", "load_object",
           "importing_script", "ScriptImportStop", "child_sys_path"]

_HINT = ("define the component class at module level in the script or in an importable "
         "module (installed, or on PYTHONPATH)")
_FN_HINT = ("define it as a function at module level in the script or in an importable "
            "module (installed, or on PYTHONPATH), or run the package in threads mode")
_state = threading.local()
_scripts: dict[str, ModuleType] = {}
_scripts_lock = threading.Lock()


class ScriptImportStop(BaseException):
    """Raised by ``Launcher.start()`` while a component process imports the user's script:
    the script's own launcher must not run there (BaseException: the script's
    ``except Exception`` does not swallow it)."""


def importing_script() -> bool:
    """True while this thread imports a user's script for a component process."""
    return bool(getattr(_state, "active", False))


def _is_cwd(entry: str, cwd: str) -> bool:
    if entry in ("", "."):
        return True
    try:
        return os.path.realpath(entry) == cwd
    except (OSError, ValueError):
        return False


def child_sys_path(entries: list[str] | None = None) -> list[str]:
    """``entries`` (default: this process's ``sys.path``) without the current directory
    and without entries that do not exist."""
    cwd = os.path.realpath(os.getcwd())
    out: list[str] = []
    for entry in sys.path if entries is None else entries:
        if isinstance(entry, str) and not _is_cwd(entry, cwd) and os.path.exists(entry) \
                and entry not in out:
            out.append(entry)
    return out


def class_origin(cls: type) -> tuple[str, dict[str, Any]]:
    """``(component_type, import_from)`` describing where a child finds ``cls``.

    Raises:
        LaunchError: the class cannot be imported by another process (defined in a
            function, or in an interactive session), naming it and what to do.
    """
    qualname = cls.__qualname__
    module_name = cls.__module__
    if "<locals>" in qualname:
        raise LaunchError(
            f"component class {qualname!r} is defined inside a function: a component "
            "process cannot import it", path=f"{module_name}:{qualname}",
            expected="a class defined at module level", got=qualname, hint=_HINT,
        )
    module_name, script = _main_origin(module_name, qualname, "component class",
                                       f"__main__:{qualname}", _HINT)
    return f"{module_name}:{qualname}", {"script": script, "sys_path": child_sys_path()}


def _main_origin(module_name: str, qualname: str, what: str, path: str,
                 hint: str) -> tuple[str, str | None]:
    """``(module name, script or None)``: where another process finds ``__main__``'s
    ``qualname`` (``python -m pkg.mod``: that module; a script: its real path)."""
    if module_name != "__main__":
        return module_name, None
    main = sys.modules.get("__main__")
    main_spec = getattr(main, "__spec__", None)
    if main_spec is not None and getattr(main_spec, "name", None) not in (None, "__main__"):
        return main_spec.name, None  # python -m pkg.module
    if getattr(main, "__file__", None):
        return module_name, os.path.realpath(main.__file__)  # type: ignore[union-attr]
    raise LaunchError(
        f"{what} {qualname!r} is defined in an interactive session: a component process "
        "cannot import it", path=path, expected="one defined in a file", got=qualname,
        hint=hint,
    )


def function_origin(fn: Any, what: str, path: str) -> tuple[str, str | None]:
    """``(module:qualname, script or None)`` of a function another process can import.

    A function of the script being run (``__main__``) is found in that script (imported
    as a module, like a component class).

    Raises:
        LaunchError: ``fn`` is no module-level function (a lambda, a nested function, a
            bound method, a callable object) or comes from an interactive session; the
            message names ``what`` and says what to do.
    """
    module_name = getattr(fn, "__module__", None)
    qualname = getattr(fn, "__qualname__", None)
    if not (inspect.isfunction(fn) or inspect.isbuiltin(fn)) or inspect.ismethod(fn) \
            or not module_name or not qualname or "<" in qualname:
        raise LaunchError(
            f"{what} {fn!r} cannot run in a component process: it is not a module-level "
            "function", path=path, expected="a function defined at module level",
            got=repr(fn)[:80], hint=_FN_HINT,
        )
    module_name, script = _main_origin(module_name, qualname, what, path, _FN_HINT)
    return f"{module_name}:{qualname}", script


def _extend_sys_path(import_from: dict[str, Any]) -> None:
    cwd = os.path.realpath(os.getcwd())
    wanted = [str(p) for p in import_from.get("sys_path") or [] if isinstance(p, str)]
    script = import_from.get("script")
    if isinstance(script, str):
        wanted.insert(0, str(Path(script).parent))
    for entry in wanted:
        if entry not in sys.path and not _is_cwd(entry, cwd):
            sys.path.append(entry)


@contextlib.contextmanager
def _child_import() -> Iterator[None]:
    """Importing user code for a component process: no nodes, no nested bring-up."""
    from sugarcoat.core.node_init import deferring_nodes

    _state.active = True
    try:
        with deferring_nodes():
            yield
    finally:
        _state.active = False


def _module_name(script: str) -> str:
    return "__sugarcoat_script_" + re.sub(r"\W", "_", Path(script).stem) + "__"


def _load_script(script: str, qualname: str, spec_text: str, path: str | None,
                 what: str = "component class") -> ModuleType:
    real = os.path.realpath(script)
    with _scripts_lock:
        if real in _scripts:
            return _scripts[real]
        name = _module_name(real)
        loader_spec = importlib.util.spec_from_file_location(name, real)
        if loader_spec is None or loader_spec.loader is None or not os.path.isfile(real):
            raise LaunchError(
                f"cannot import {what} {qualname!r}: script {real} is not readable",
                path=path, expected="the launcher's script file", got=spec_text, hint=_HINT,
            )
        module = importlib.util.module_from_spec(loader_spec)
        sys.modules[name] = module  # attrs / typing resolve annotations through it
        try:
            with _child_import():
                loader_spec.loader.exec_module(module)
        except ScriptImportStop:
            pass  # the script's own bring-up: everything above it is defined
        except BaseException as exc:  # noqa: BLE001 - SystemExit too: the script's code
            if not hasattr(module, qualname.split(".")[0]):
                sys.modules.pop(name, None)
                raise LaunchError(
                    f"cannot import {what} {qualname!r}: running script {real} as "
                    f"a module raised {type(exc).__name__}: {exc}",
                    path=path, expected=f"a script that defines {qualname}", got=spec_text,
                    hint="guard the script's top-level code with "
                    "`if __name__ == \"__main__\":`, or " + _HINT,
                ) from exc
        _scripts[real] = module
        return module


def load_object(spec_text: str, import_from: dict[str, Any] | None, path: str | None = None,
                what: str = "component class") -> Any:
    """The object named by ``module:Qualname`` with its ``import_from``: a ``__main__``
    name is looked up in the launcher's script (imported as a module), any other module is
    imported with the launcher's ``sys.path`` entries added.

    Raises:
        LaunchError: not found; the message names ``what`` and says what to do.
    """
    if not isinstance(import_from, dict):
        raise LaunchError("import_from must be an object", path=path, got=import_from)
    module_name, _, qualname = spec_text.partition(":")
    _extend_sys_path(import_from)
    script = import_from.get("script") if module_name == "__main__" else None
    try:
        if isinstance(script, str):
            obj: Any = _load_script(script, qualname, spec_text, path, what)
        else:
            with _child_import():
                obj = importlib.import_module(module_name)
        for part in qualname.split("."):
            obj = getattr(obj, part)
    except ScriptImportStop as exc:
        raise LaunchError(
            f"cannot import {what} {qualname!r}: importing module {module_name!r} "
            "starts a Launcher", path=path, expected="a module without a bring-up at import",
            got=spec_text, hint="guard it with `if __name__ == \"__main__\":`",
        ) from exc
    except (ImportError, AttributeError) as exc:
        where = f"script {script}" if isinstance(script, str) else f"module {module_name!r}"
        raise LaunchError(
            f"cannot import {what} {qualname!r} from {where}: {exc}",
            path=path, expected=f"{qualname} defined at module level", got=spec_text,
            hint=_HINT if what == "component class" else _FN_HINT,
        ) from exc
    return obj


def load_class(spec_text: str, import_from: dict[str, Any] | None,
               path: str | None = None) -> type | None:
    """The class named by ``module:Qualname`` with its ``import_from`` (None: no origin
    given, the caller resolves ``spec_text`` as before).

    Raises:
        LaunchError: not found; the message names the class and says what to do.
    """
    if not import_from:
        return None
    obj = load_object(spec_text, import_from, path)
    if not isinstance(obj, type):
        raise LaunchError(f"{spec_text!r} is not a class", path=path, got=spec_text)
    return obj
