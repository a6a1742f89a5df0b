"""The Sugarcoat exception family.

Every error raised by the library is a :class:`SugarcoatError`. Each carries, where known,
the ``path`` of the offending value (``components.driver.config.speed``), what was
``expected``, what it ``got`` and a ``hint``. Only the CLI and the ROS service boundaries
turn errors into output; library code raises.
"""

from __future__ import annotations

from typing import Any

__all__ = [
    "SugarcoatError",
    "ConfigError",
    "ConfigIssue",
    "TypeRegistryError",
    "TopicError",
    "ConditionError",
    "EventError",
    "ActionError",
    "ComponentError",
    "LifecycleError",
    "FallbackError",
    "SystemFileError",
    "LaunchError",
    "ActivationTimeoutError",
    "DependencyCycleError",
    "ControlError",
    "NoSuchSystemError",
    "MAX_REPR_CHARS",
    "short_repr",
]

#: the longest repr of a value quoted in an error (longer ones are cut, with their size)
MAX_REPR_CHARS = 80


def short_repr(value: Any, limit: int = MAX_REPR_CHARS) -> str:
    """``repr(value)`` cut to ``limit`` characters, with a marker and the full size.

    Never fails: an int past Python's 4300-digit repr limit is described, not shown.
    """
    try:
        text = repr(value)
    except ValueError:  # int too large to convert to a string
        if isinstance(value, int):
            return f"<an integer of about {int(value.bit_length() * 0.30103) + 1} digits>"
        return f"<a {type(value).__name__}>"
    if len(text) <= limit:
        return text
    return f"{text[:limit]}...<cut, {len(text)} chars>"


class SugarcoatError(Exception):
    """Root of every Sugarcoat error.

    Args:
        message: what is wrong, in one sentence.
        path: dotted path of the offending value, e.g. ``components.driver.config.speed``.
        expected: what was expected there (a type, a set of values, a range).
        got: what was found instead.
        hint: how to fix it, where one helps.
    """

    def __init__(
        self,
        message: str,
        *,
        path: str | None = None,
        expected: Any = None,
        got: Any = None,
        hint: str | None = None,
    ) -> None:
        super().__init__(message)
        self.message = message
        self.path = path
        self.expected = expected
        self.got = got
        self.hint = hint

    def __str__(self) -> str:
        parts = [self.message]
        if self.path:
            parts.append(f"@ {self.path}")
        text = " ".join(parts)
        if self.expected is not None or self.got is not None:
            text += (f" (expected {_short_str(self.expected)}, "
                     f"got {short_repr(self.got)})")
        if self.hint:
            text += f"; hint: {self.hint}"
        return text

    def to_dict(self) -> dict[str, Any]:
        """A JSON-friendly view of the error."""
        return {
            "type": type(self).__name__,
            "message": self.message,
            "path": self.path,
            "expected": None if self.expected is None else _short_str(self.expected),
            "got": None if self.got is None else short_repr(self.got),
            "hint": self.hint,
        }


def _short_str(value: Any) -> str:
    text = value if isinstance(value, str) else short_repr(value, 10 * MAX_REPR_CHARS)
    if len(text) > 10 * MAX_REPR_CHARS:
        return f"{text[:10 * MAX_REPR_CHARS]}...<cut, {len(text)} chars>"
    return text


class ConfigIssue(SugarcoatError):
    """One problem found while structuring a configuration (a key path and what is wrong)."""


class ConfigError(SugarcoatError):
    """A configuration could not be built: unknown keys, wrong types, failed validators.

    ``issues`` lists every problem found, each a :class:`ConfigIssue` with its own path
    (relative to the configuration root, e.g. ``speed`` or ``limits.max``).
    """

    def __init__(self, message: str, *, issues: list[ConfigIssue] | None = None, **kw: Any):
        super().__init__(message, **kw)
        self.issues: list[ConfigIssue] = list(issues or [])

    def __str__(self) -> str:
        if not self.issues:
            return super().__str__()
        return super().__str__() + "".join(f"\n  - {i}" for i in self.issues)


class TypeRegistryError(SugarcoatError):
    """A message type name does not resolve to a supported type, or a registration clashes."""


class TopicError(SugarcoatError):
    """A topic is malformed (bad name, bad QoS) or used with the wrong type."""


class ConditionError(SugarcoatError):
    """A condition is malformed: bad field path, reference value of the wrong type, bad op."""


class EventError(SugarcoatError):
    """An event is malformed or cannot be (de)serialised."""


class ActionError(SugarcoatError):
    """An action is malformed, refers to an unknown method, or failed when run."""


class ComponentError(SugarcoatError):
    """A component was built or used wrongly (bad inputs/outputs, unknown action...)."""


class LifecycleError(ComponentError):
    """A lifecycle requirement was not met (e.g. an ``active=True`` action while inactive)."""


class FallbackError(SugarcoatError):
    """A fallback is malformed."""


class SystemFileError(SugarcoatError):
    """A system file is invalid. ``diagnostics`` holds every problem found."""

    def __init__(self, message: str, *, diagnostics: list[Any] | None = None, **kw: Any):
        super().__init__(message, **kw)
        self.diagnostics: list[Any] = list(diagnostics or [])


class LaunchError(SugarcoatError):
    """The system could not be brought up, or failed while running."""


class ActivationTimeoutError(LaunchError):
    """A component did not reach ACTIVE within the activation timeout."""

    def __init__(self, message: str, *, component: str, state: str, **kw: Any):
        super().__init__(message, **kw)
        self.component = component
        self.state = state


class DependencyCycleError(LaunchError):
    """``depends_on`` forms a cycle."""

    def __init__(self, message: str, *, cycle: list[str], **kw: Any):
        super().__init__(message, **kw)
        self.cycle = cycle


class ControlError(SugarcoatError):
    """A control-plane request was refused, failed or could not be made."""


class NoSuchSystemError(ControlError):
    """No running system of that name answered on this ROS domain within the timeout."""
