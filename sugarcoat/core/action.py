"""Actions: what events and fallbacks run.

An :class:`Action` wraps a callable — a bound ``@component_action`` method, an inline
function, or a *system action* from :mod:`sugarcoat.actions` — with its arguments. Calling
it (``action(msgs)``) resolves *live values* first:

* an argument that is a ``topic.msg.<path>`` (:class:`~sugarcoat.core.msg_field.MsgField`)
  becomes that field's value in ``msgs[topic.name]``, with its type;
* a string that is exactly ``"${topic.field.path}"`` likewise; ``topic`` is a topic
  name (``/battery``), the name without its leading slash, its last segment, or a key of
  the action's ``topic_aliases`` (system-file topic keys);
* ``${...}`` inside a longer string is interpolated as text (left as written when the
  value is not available, e.g. when a fallback runs the action with no message); a float32
  prints short (``0.44254804``), and ``${topic.field:.2f}`` applies a format spec (the
  mini-language of :data:`sugarcoat.core.formatting.FORMAT_SPEC`; a whole-string
  ``"${x:.2f}"`` is text too).

Live values are searched in dicts, lists and tuples. A system action needs an
:class:`ActionContext` (``bind``), which the Monitor or the owning component's
EventWatcher provides: it carries the node that owns publishers and clients, the internal
event queue to the Launcher, and the ROS helpers (every call with a timeout). The
context lives in :mod:`sugarcoat.core.action_context`; ``ActionContext``,
``CURRENT_EVENT`` and ``import_interface`` are re-exported here.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping, Sequence
from typing import Any

from sugarcoat.core.action_context import CURRENT_EVENT, ActionContext, import_interface
from sugarcoat.core.condition import get_path_value
from sugarcoat.core.formatting import FORMAT_SPEC, format_value, split_format_spec
from sugarcoat.core.msg_field import MsgField
from sugarcoat.errors import ActionError, ConditionError
from sugarcoat.protocol.field_path import split_ref

__all__ = [
    "CURRENT_EVENT",
    "Action",
    "ActionContext",
    "import_interface",
    "LiveValue",
    "find_live_fields",
    "is_system_action",
    "build_from_spec",
    "register_spec_builder",
    "system_action",
]

SYSTEM_ATTR = "__sugarcoat_system_action__"
FACTORY_ATTR = "__sugarcoat_system_impl__"

_EXACT = re.compile(r"^\$\{\s*([^{}]+?)\s*\}$")
_INLINE = re.compile(r"\$\{\s*([^{}]+?)\s*\}")
_MISSING = object()


def system_action(name: str) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """Mark ``impl(ctx, *args, **kwargs)`` as the implementation of system action ``name``."""

    def mark(fn: Callable[..., Any]) -> Callable[..., Any]:
        setattr(fn, SYSTEM_ATTR, name)
        return fn

    return mark


SpecBuilder = Callable[[str, Mapping[str, Any]], "Action"]
"""``builder(name, params) -> Action``: a system action from its data form."""

_spec_builder: list[SpecBuilder] = []


def register_spec_builder(builder: SpecBuilder) -> None:
    """Install what turns an action spec into an Action.

    The system actions live a layer above the core (:mod:`sugarcoat.actions`), which
    registers its ``build_action`` here when imported; the core's data forms (a fallback's
    ``{"action": "log", ...}``) build through it without importing that layer.
    """
    _spec_builder[:] = [builder]


def build_from_spec(name: str, params: Mapping[str, Any] | None = None) -> Action:
    """The Action of system action ``name`` with ``params`` (through the registered builder).

    Raises:
        ActionError: no builder registered (``sugarcoat.actions`` not imported), or the
            builder's own errors (unknown action, bad parameters).
    """
    if not _spec_builder:
        raise ActionError(f"system action {name!r} needs sugarcoat.actions", path=name,
                          hint="import sugarcoat.actions (its actions register themselves)")
    return _spec_builder[0](name, dict(params or {}))


def is_system_action(fn: Any) -> bool:
    """True for a system-action implementation or factory."""
    return getattr(fn, SYSTEM_ATTR, None) is not None or getattr(fn, FACTORY_ATTR, None) is not None


class LiveValue:
    """A ``${ref}`` placeholder: a topic reference and a field path."""

    __slots__ = ("ref", "topic_key", "path")

    def __init__(self, ref: str) -> None:
        self.ref = ref
        try:
            self.topic_key, self.path = split_ref(ref)
        except ConditionError as err:
            raise ActionError(f"malformed live value '${{{ref}}}'", got=ref) from err

    def resolve(self, msgs: Mapping[str, Any] | None, aliases: Mapping[str, str]) -> Any:
        """The value, or ``_MISSING`` when the message or field is not there."""
        if not msgs:
            return _MISSING
        msg = _find_msg(self.topic_key, msgs, aliases)
        if msg is _MISSING:
            return _MISSING
        return get_path_value(msg, self.path, _MISSING) if self.path else msg

    def __repr__(self) -> str:
        return f"LiveValue('${{{self.ref}}}')"


def _find_msg(key: str, msgs: Mapping[str, Any], aliases: Mapping[str, str]) -> Any:
    name = aliases.get(key, key)
    if name in msgs:
        return msgs[name]
    if "/" + name in msgs:
        return msgs["/" + name]
    hits = [m for n, m in msgs.items() if n.rsplit("/", 1)[-1] == name]
    return hits[0] if len(hits) == 1 else _MISSING


def _compile(value: Any) -> tuple[Any, bool]:
    """Turn ``${...}`` strings into LiveValue / templates; report whether any is live."""
    if isinstance(value, MsgField):
        return value, True
    if isinstance(value, str):
        m = _EXACT.match(value)
        if m and split_format_spec(m.group(1))[1] is None:
            return LiveValue(m.group(1)), True
        if _INLINE.search(value):
            return _Template(value), True
        return value, False
    if isinstance(value, Mapping):
        out, live = {}, False
        for k, v in value.items():
            out[k], lv = _compile(v)
            live = live or lv
        return (out if live else value), live
    if isinstance(value, list | tuple):
        items = [_compile(v) for v in value]
        if not any(lv for _, lv in items):
            return value, False
        seq = [v for v, _ in items]
        return (tuple(seq) if isinstance(value, tuple) else seq), True
    return value, False


class _Template:
    """A string with ``${...}`` inside: interpolated as text."""

    __slots__ = ("text", "parts")

    def __init__(self, text: str) -> None:
        self.text = text
        self.parts: dict[str, tuple[LiveValue, str | None]] = {}
        for m in _INLINE.finditer(text):
            ref, spec = split_format_spec(m.group(1))
            if spec is not None and not FORMAT_SPEC.match(spec):
                raise ActionError(f"bad format spec '{spec}' in live value '${{{m.group(1)}}}'",
                                  got=spec, hint="e.g. ${topic.field:.2f}")
            self.parts[m.group(1)] = (LiveValue(ref), spec)

    def render(self, msgs: Mapping[str, Any] | None, aliases: Mapping[str, str]) -> str:
        def sub(m: re.Match[str]) -> str:
            live, spec = self.parts[m.group(1)]
            value = live.resolve(msgs, aliases)
            return m.group(0) if value is _MISSING else format_value(value, spec)

        return _INLINE.sub(sub, self.text)


def _resolve(value: Any, msgs: Mapping[str, Any] | None, aliases: Mapping[str, str],
             where: str) -> Any:
    if isinstance(value, MsgField):
        msg = (msgs or {}).get(getattr(value.topic, "name", None), _MISSING)
        got = _MISSING if msg is _MISSING else value.get_value(msg, _MISSING)
        if got is _MISSING:
            raise ActionError(f"live value {value!r} is not available", path=where,
                              hint="a live value reads the message that fired the event")
        return got
    if isinstance(value, LiveValue):
        got = value.resolve(msgs, aliases)
        if got is _MISSING:
            raise ActionError(f"live value '${{{value.ref}}}' is not available", path=where,
                              hint="a live value reads the message that fired the event")
        return got
    if isinstance(value, _Template):
        return value.render(msgs, aliases)
    if isinstance(value, dict):
        return {k: _resolve(v, msgs, aliases, where) for k, v in value.items()}
    if isinstance(value, list):
        return [_resolve(v, msgs, aliases, where) for v in value]
    if isinstance(value, tuple):
        return tuple(_resolve(v, msgs, aliases, where) for v in value)
    return value


def find_live_fields(value: Any) -> list[MsgField]:
    """Every MsgField live value inside ``value`` (dicts, lists, tuples)."""
    if isinstance(value, MsgField):
        return [value]
    if isinstance(value, Mapping):
        return [f for v in value.values() for f in find_live_fields(v)]
    if isinstance(value, list | tuple):
        return [f for v in value for f in find_live_fields(v)]
    return []


class Action:
    """A callable with its arguments, run when an event fires or a fallback ticks.

    Args:
        method: a bound ``@component_action`` method, any callable, or a system action
            (implementation or factory from :mod:`sugarcoat.actions`).
        args: positional arguments (may hold live values).
        kwargs: keyword arguments (may hold live values).
        name: a display name; derived from the method when omitted.
        topic_aliases: ``{key: topic_name}`` for ``${key.path}`` live values.

    Raises:
        ActionError: ``method`` is not callable or a live value is malformed.
    """

    def __init__(
        self,
        method: Callable[..., Any],
        args: Sequence[Any] = (),
        kwargs: Mapping[str, Any] | None = None,
        name: str | None = None,
        topic_aliases: Mapping[str, str] | None = None,
    ) -> None:
        if not callable(method):
            raise ActionError("an action needs a callable", expected="callable", got=method)
        impl = getattr(method, FACTORY_ATTR, None)
        if impl is not None:  # Action(actions.log, kwargs=...) is actions.log(...)
            method = impl
        if not isinstance(args, list | tuple):
            args = (args,)
        self.method = method
        self.args: tuple[Any, ...] = tuple(args)
        self.kwargs: dict[str, Any] = dict(kwargs or {})
        self.topic_aliases: dict[str, str] = dict(topic_aliases or {})
        self.system_name: str | None = getattr(method, SYSTEM_ATTR, None)
        self.context: Any = None
        #: the data form (``{"action": name, **params}``) when built from a spec
        self.spec: dict[str, Any] | None = None
        self._args, live_a = _compile(self.args)
        self._kwargs, live_k = _compile(self.kwargs)
        self._live = live_a or live_k
        self.name = name or self._default_name()

    def _default_name(self) -> str:
        if self.system_name:
            return self.system_name
        owner = self.component_name
        fname = getattr(self.method, "__name__", None) or type(self.method).__name__
        return f"{owner}.{fname}" if owner else fname

    # ------------------------------------------------------------------ inspection
    @property
    def is_system_action(self) -> bool:
        """True when this runs a system action (needs an :class:`ActionContext`)."""
        return self.system_name is not None

    @property
    def component(self) -> Any:
        """The node a bound component method belongs to, else None."""
        owner = getattr(self.method, "__self__", None)
        return owner if owner is not None and callable(getattr(owner, "get_name", None)) \
            else None

    @property
    def component_name(self) -> str | None:
        """The name of :attr:`component` (the owner that runs this action), else None."""
        owner = self.component
        if owner is None:
            return None
        try:
            return str(owner.get_name())
        except Exception:
            return None

    @property
    def has_live_values(self) -> bool:
        """True when an argument is filled from the triggering message."""
        return self._live

    def live_fields(self) -> list[MsgField]:
        """The ``topic.msg.<path>`` live values among the arguments."""
        return find_live_fields(self.args) + find_live_fields(self.kwargs)

    def bind(self, context: Any) -> Action:
        """Attach the :class:`ActionContext` (system actions).

        Calls the implementation's ``prepare(context, *args, **kwargs)`` hook if it has one
        (e.g. ``publish_message`` creates its publisher early, so discovery is done by the
        time the event fires).
        """
        self.context = context
        prepare = getattr(self.method, "prepare", None)
        if self.is_system_action and callable(prepare):
            prepare(context, *self.args, **self.kwargs)
        return self

    def resolved_arguments(self, msgs: Mapping[str, Any] | None = None
                           ) -> tuple[tuple[Any, ...], dict[str, Any]]:
        """``(args, kwargs)`` with live values replaced from ``msgs``."""
        if not self._live:
            return self.args, self.kwargs
        return (_resolve(self._args, msgs, self.topic_aliases, self.name),
                _resolve(self._kwargs, msgs, self.topic_aliases, self.name))

    # --------------------------------------------------------------------- running
    def __call__(self, msgs: Mapping[str, Any] | None = None) -> Any:
        """Run the action.

        Args:
            msgs: ``{topic_name: msg}`` of the firing (live values); None for fallbacks.

        Returns:
            What the method returned.

        Raises:
            ActionError: a live value is missing or a system action is not bound.
            Exception: whatever the method raises (the dispatcher logs it).
        """
        if msgs is None and self._live:  # a fallback: the latest messages of the owner
            msgs = self._latest_msgs()
        args, kwargs = self.resolved_arguments(msgs)
        if self.system_name is not None:
            if self.context is None:
                raise ActionError(
                    f"system action '{self.system_name}' is not bound to a node",
                    path=self.name,
                    hint="system actions run in the Monitor or an EventWatcher (bind())",
                )
            return self.method(self.context, *args, **kwargs)
        return self.method(*args, **kwargs)

    def _latest_msgs(self) -> Mapping[str, Any] | None:
        """``{topic: latest msg}`` of the component that runs this action (its inputs):
        live values of an action run outside an event (a fallback) read them."""
        owner = self.component or getattr(self.context, "node", None)
        latest = getattr(owner, "latest_msgs", None)
        return latest() if callable(latest) else None

    def __repr__(self) -> str:
        return f"Action({self.name!r}, args={self.args!r}, kwargs={self.kwargs!r})"

