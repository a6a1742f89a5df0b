"""Names and bounds of the control plane (pure: no rclpy).

Every launcher serves its system under ``/_sugar/<system>/`` (see docs/control-plane.md):

=======================================  =====================================================
``/_sugar/<system>/state``               ``SystemState``, transient-local (latched), one
                                         sample per launcher (host part); on every change
                                         and at least once a second
``/_sugar/<system>/events``              ``EventFiring``, every firing of the system
``/_sugar/<system>/<host>/<verb>``       ``ControlCommand`` services, verb in :data:`VERBS`
``/_sugar/<system>/<host>/history``      ``GetFirings``: the last :data:`HISTORY` firings
``<component>/_sugar_firings``           ``EventFiring`` from a component process (processes
                                         mode) to its launcher: the events it hosts
``<component>/_sugar_trigger``           ``ControlCommand`` in a component process: fire one
                                         of its hosted events by hand (``trigger``)
=======================================  =====================================================

The leading underscore hides the names from ``ros2 topic list`` (as ROS hides its own).
"""

from __future__ import annotations

import difflib
import re
import socket
from collections.abc import Iterable

__all__ = [
    "PREFIX",
    "VERBS",
    "HISTORY",
    "MAX_PAYLOAD",
    "MAX_RECORD",
    "MAX_TARGET",
    "MAX_MESSAGE",
    "HOSTED_FIRINGS",
    "HOSTED_TRIGGER",
    "ros_token",
    "default_host",
    "state_topic",
    "events_topic",
    "service_name",
    "hosted_firings_topic",
    "system_of_state_topic",
    "did_you_mean",
]

PREFIX = "/_sugar"
#: the command services of every launcher
VERBS = ("start", "stop", "restart", "call", "set", "trigger", "shutdown")
#: firings a launcher keeps for late clients
HISTORY = 200
#: bytes of a request's ``args_json`` or a reply's ``result_json``
MAX_PAYLOAD = 64 * 1024
#: bytes of one firing's ``record_json`` (larger values are replaced by a marker)
MAX_RECORD = 16 * 1024
#: characters of a request's ``target``
MAX_TARGET = 256
#: characters of a health message in the state
MAX_MESSAGE = 512
#: the topic (relative to the component's node) its hosted firings are published on
HOSTED_FIRINGS = "_sugar_firings"
#: the service (relative to the component's node) that fires one of its hosted events
HOSTED_TRIGGER = "_sugar_trigger"

_TOKEN_BAD = re.compile(r"[^A-Za-z0-9_]")
_STATE = re.compile(r"^/_sugar/([A-Za-z_][A-Za-z0-9_]*)/state$")


def ros_token(text: str, fallback: str = "x") -> str:
    """``text`` as one ROS name token (letters, digits, ``_``; no leading digit)."""
    token = _TOKEN_BAD.sub("_", text)[:64] or fallback
    return token if not token[0].isdigit() else f"h{token}"


def default_host() -> str:
    """The host name of this machine, as a ROS name token."""
    return ros_token(socket.gethostname().split(".")[0], "localhost")


def state_topic(system: str) -> str:
    """``/_sugar/<system>/state``."""
    return f"{PREFIX}/{system}/state"


def events_topic(system: str) -> str:
    """``/_sugar/<system>/events``."""
    return f"{PREFIX}/{system}/events"


def service_name(system: str, host: str, verb: str) -> str:
    """``/_sugar/<system>/<host>/<verb>`` (verb: one of :data:`VERBS` or ``history``)."""
    return f"{PREFIX}/{system}/{host}/{verb}"


def hosted_firings_topic(component: str) -> str:
    """``<component>/_sugar_firings`` (relative: the component's namespace applies)."""
    return f"{component}/{HOSTED_FIRINGS}"


def system_of_state_topic(topic: str) -> str | None:
    """The system name of a ``/_sugar/<system>/state`` topic, else None."""
    m = _STATE.match(topic)
    return m.group(1) if m else None


def did_you_mean(word: str, candidates: Iterable[str]) -> str:
    """`` (did you mean 'x'?)`` or, with no close match, ``; known: a, b`` (or empty)."""
    pool = sorted(set(candidates))
    close = difflib.get_close_matches(word, pool, n=1, cutoff=0.6)
    if close:
        return f" (did you mean '{close[0]}'?)"
    if not pool:
        return ""
    shown = ", ".join(pool[:20]) + (", ..." if len(pool) > 20 else "")
    return f"; known: {shown}"
