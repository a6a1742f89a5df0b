"""Small helpers upstream recipes use on components (a mixin of BaseComponent).

* :meth:`ComponentHelpers.got_all_inputs` / :meth:`~ComponentHelpers.get_missing_inputs`:
  whether every input (or the ones named) has received a message;
* :meth:`~ComponentHelpers.add_execute_once` / :meth:`~ComponentHelpers.add_execute_in_loop`:
  callables run before the next step / before every step of the run type (timed: at
  ``loop_rate``; event: on each input message); an exception is reported like one of
  ``_execution_step`` (component failure) and never stops the loop;
* :meth:`~ComponentHelpers.safe_restart`: a context manager that deactivates an active
  component for the duration of the block and activates it again afterwards.
"""

from __future__ import annotations

import contextlib
import threading
from collections.abc import Callable, Iterable, Iterator
from typing import Any

from sugarcoat.errors import ComponentError

__all__ = ["ComponentHelpers"]


class ComponentHelpers:
    """Mixin: input checks, extra step callables, safe_restart."""

    def _init_helpers(self: Any) -> None:
        self._once: list[Callable[[], Any]] = []
        self._in_loop: list[Callable[[], Any]] = []
        self._helpers_lock = threading.Lock()

    def get_missing_inputs(self: Any, inputs_to_check: Iterable[str] | None = None,
                           inputs_to_exclude: Iterable[str] | None = None) -> list[str]:
        """Names of the inputs (all, or ``inputs_to_check``, minus ``inputs_to_exclude``)
        that have not received a message yet."""
        names = [t.name for t in self.inputs] if inputs_to_check is None else \
            list(inputs_to_check)
        excluded = set(inputs_to_exclude or ())
        known = {t.name for t in self.inputs}
        unknown = [n for n in names if n not in known]
        if unknown:
            raise ComponentError(f"{self.get_name()} has no input named {unknown[0]!r}",
                                 path=f"{self.get_name()}.inputs", expected=sorted(known),
                                 got=unknown[0])
        return [n for n in names if n not in excluded
                and not getattr(self.callbacks.get(n), "got_msg", False)]

    def got_all_inputs(self: Any, inputs_to_check: Iterable[str] | None = None,
                       inputs_to_exclude: Iterable[str] | None = None) -> bool:
        """True when every input checked has received a message (upstream's helper)."""
        return not self.get_missing_inputs(inputs_to_check, inputs_to_exclude)

    def add_execute_once(self: Any, method: Callable[[], Any]) -> None:
        """Run ``method()`` once, before the next step."""
        if not callable(method):
            raise ComponentError("add_execute_once needs a callable", got=method)
        with self._helpers_lock:
            self._once.append(method)

    def add_execute_in_loop(self: Any, method: Callable[[], Any]) -> None:
        """Run ``method()`` before every step."""
        if not callable(method):
            raise ComponentError("add_execute_in_loop needs a callable", got=method)
        with self._helpers_lock:
            self._in_loop.append(method)

    def _run_step_helpers(self: Any) -> None:
        with self._helpers_lock:
            once, self._once = self._once, []
            loop = list(self._in_loop)
        for fn in once + loop:
            try:
                fn()
            except Exception as exc:  # noqa: BLE001 - reported like a step's exception
                self._report_exception(getattr(fn, "__name__", "execute helper"), exc)

    @contextlib.contextmanager
    def safe_restart(self: Any) -> Iterator[None]:
        """Deactivate (if active) for the block, then activate again (even on error)."""
        was_active = self.lifecycle_state == "active"
        if was_active and not self.stop():
            raise ComponentError(f"{self.get_name()}: cannot deactivate for safe_restart",
                                 path=self.get_name(), got=self.lifecycle_state)
        try:
            yield
        finally:
            if was_active:
                self.start()


class TopicProcessors:
    """Mixin: upstream's ``add_publisher_preprocessor`` / ``add_callback_postprocessor``.

    A preprocessor ``fn(data) -> data`` runs before an output's data is converted and
    published; a postprocessor ``fn(output) -> output`` runs on an input's decoded output
    (``callbacks[name].get_output()``). Registered by topic name, kept across
    configure/cleanup (applied to the publishers and callbacks each configure makes). In
    processes mode the callable must be a module-level function, of an importable module or
    of the script being run (described as ``module:function``, see
    :mod:`sugarcoat.launch.processor_description`).
    """

    def _init_processors(self: Any) -> None:
        self._processors: dict[str, dict[str, list[Callable[[Any], Any]]]] = {
            "pre": {}, "post": {}}
        self._applied: set[tuple[int, int]] = set()  # (id(publisher|callback), id(fn))

    def _add_processor(self: Any, kind: str, topic_name: str, fn: Callable[[Any], Any]) -> None:
        topics = self.outputs if kind == "pre" else self.inputs
        names = [t.name for t in topics]
        if topic_name not in names:
            raise ComponentError(
                f"{self.get_name()} has no {'output' if kind == 'pre' else 'input'} "
                f"{topic_name!r}", path=f"{self.get_name()}.{topic_name}", expected=names,
                got=topic_name)
        if not callable(fn):
            raise ComponentError("a topic processor must be callable", got=fn)
        self._processors[kind].setdefault(topic_name, []).append(fn)
        self._apply_processor(kind, topic_name, fn)

    def add_publisher_preprocessor(self: Any, topic_name: str,
                                   fn: Callable[[Any], Any]) -> None:
        """Transform data published on output ``topic_name`` with ``fn`` first."""
        self._add_processor("pre", topic_name, fn)

    def add_callback_postprocessor(self: Any, topic_name: str,
                                   fn: Callable[[Any], Any]) -> None:
        """Transform the decoded output of input ``topic_name`` with ``fn``."""
        self._add_processor("post", topic_name, fn)

    def _apply_processor(self: Any, kind: str, topic_name: str, fn: Callable[[Any], Any]) -> None:
        target = (self.publishers_dict if kind == "pre" else self.callbacks).get(topic_name)
        if target is None or (id(target), id(fn)) in self._applied:
            return
        self._applied.add((id(target), id(fn)))
        if kind == "pre":
            target.add_preprocessor(fn)
        else:
            target.add_postprocessor(fn)

    def _apply_processors(self: Any) -> None:
        """After the wiring made new publishers/callbacks (configure)."""
        for kind, by_topic in self._processors.items():
            for topic_name, fns in by_topic.items():
                for fn in fns:
                    self._apply_processor(kind, topic_name, fn)

    def processors(self: Any) -> dict[str, dict[str, list[Callable[[Any], Any]]]]:
        """``{"pre"|"post": {topic name: [callables]}}`` (a copy; see
        :mod:`sugarcoat.launch.processor_description` for processes mode)."""
        return {kind: {t: list(fns) for t, fns in by_topic.items()}
                for kind, by_topic in self._processors.items()}
