"""The dashboard's view of the ROS domain: systems, their state and firings, live.

A :class:`Hub` owns one :class:`~sugarcoat.control.client.ControlClient` (discovery, state,
history, commands) and one :class:`~sugarcoat.ui.sampler.TopicSampler` (topic values, in
their own node and threads); on the sampler's node, a :class:`~sugarcoat.ui.live.LiveParams`
(the components' live ROS parameters) and a :class:`~sugarcoat.ui.live.LogTail` (their
/rosout lines). A watcher thread finds systems, follows their firings (the recent ones come
from the control plane's history at once) and pushes every change to the listeners
(:meth:`listen`): ``{"type": "state" | "firing" | "topics" | "params" | "logs", ...}``
(``logs``: the new lines of a system, at most every :data:`STATE_PERIOD` s).
"""

from __future__ import annotations

import threading
import time
from collections import deque
from collections.abc import Callable
from typing import Any

from sugarcoat.control.names import HISTORY
from sugarcoat.errors import NoSuchSystemError

__all__ = ["Hub"]

#: seconds between two looks for new systems
DISCOVERY_PERIOD = 1.0
#: seconds between two looks at the states (changes are pushed at most this often)
STATE_PERIOD = 0.1

Listener = Callable[[dict[str, Any]], Any]


def _live_key(hosts: dict[str, Any]) -> Any:
    return tuple(sorted(
        (h, st.get("phase"), st.get("pid"), tuple(
            (c["name"], c["lifecycle_state"], c["health"], c["health_message"],
             c["restarts"], c["pid"], c["phase"]) for c in st.get("components", [])))
        for h, st in hosts.items()))


def _firing_key(f: dict[str, Any]) -> Any:
    return (f.get("host"), f.get("event"), f.get("owner"), f.get("time"))


class Hub:
    """Systems of the domain (or only ``systems``), their state, firings and topics.

    Args:
        systems: serve only these system names (``sugar run --ui``); None: every one.
        sample_rate: topic samples per second per topic.
        log_lines: log lines kept per component (at most
            :data:`~sugarcoat.limits.MAX_LOG_LINES`).
    """

    def __init__(self, systems: list[str] | None = None, sample_rate: float = 4.0,
                 log_lines: int = 100) -> None:
        from sugarcoat.control.client import ControlClient
        from sugarcoat.ui.live import LiveParams, LogTail
        from sugarcoat.ui.sampler import TopicSampler

        self.only = set(systems) if systems else None
        self.client = ControlClient()
        self.sampler = TopicSampler(sample_rate, on_sample=self._on_topics)
        self.logs = LogTail(self.sampler.node, log_lines)
        self.params = LiveParams(self.sampler.node, on_change=self._on_params)
        self._lock = threading.Lock()
        self._states: dict[str, dict[str, Any]] = {}
        self._keys: dict[str, Any] = {}
        self._firings: dict[str, deque[dict[str, Any]]] = {}
        self._seen: dict[str, set[Any]] = {}
        self._files: dict[str, str] = {}
        self._listeners: set[Listener] = set()
        self._running = True
        self._ready = threading.Event()
        self._threads = [threading.Thread(target=self._discover_loop, daemon=True,
                                          name="sugar-ui-discover"),
                         threading.Thread(target=self._state_loop, daemon=True,
                                          name="sugar-ui-state")]
        for t in self._threads:
            t.start()

    # --- listeners ----------------------------------------------------------------------
    def listen(self, fn: Listener) -> Callable[[], None]:
        """Call ``fn(update)`` on every change (from a hub thread); returns the undo."""
        with self._lock:
            self._listeners.add(fn)
        return lambda: self._unlisten(fn)

    def _unlisten(self, fn: Listener) -> None:
        with self._lock:
            self._listeners.discard(fn)

    def _push(self, update: dict[str, Any]) -> None:
        with self._lock:
            listeners = list(self._listeners)
        for fn in listeners:
            try:
                fn(update)
            except Exception:  # noqa: BLE001 - a listener going away must not stop us
                self._unlisten(fn)

    # --- watching -----------------------------------------------------------------------
    def _discover_loop(self) -> None:
        while self._running:
            try:
                found = self.client.systems(timeout=DISCOVERY_PERIOD)
            except Exception:  # noqa: BLE001 - the context is going away
                if not self._running:
                    return
                found = {}
            for name in sorted(found):
                if self.only is not None and name not in self.only:
                    continue
                if name not in self._firings:
                    self._adopt(name)
            self._ready.set()

    def _adopt(self, system: str) -> None:
        with self._lock:
            self._firings[system] = deque(maxlen=HISTORY)
            self._seen[system] = set()
        self.client.follow_events(system, lambda f, s=system: self._on_firing(s, f, True))
        try:
            for f in self.client.history(system, last=HISTORY, timeout=5.0):
                self._on_firing(system, f, False)
        except Exception:  # noqa: BLE001 - history is best effort; live firings still come
            pass

    def _on_firing(self, system: str, firing: dict[str, Any], live: bool) -> None:
        key = _firing_key(firing)
        with self._lock:
            seen = self._seen.setdefault(system, set())
            if key in seen:
                return
            seen.add(key)
            if len(seen) > 4 * HISTORY:
                seen.clear()
                seen.update(_firing_key(f) for f in self._firings[system])
            self._firings[system].append(firing)
        if live:
            self._push({"type": "firing", "system": system, "firing": firing})

    def _state_loop(self) -> None:
        while self._running:
            for system in list(self._firings):
                try:
                    hosts = self.client.state(system, timeout=0.05)
                except NoSuchSystemError:
                    hosts = {}
                except Exception:  # noqa: BLE001 - the context is going away
                    return
                self._on_state(system, hosts)
            for system, lines in self.logs.take().items():
                self._push({"type": "logs", "system": system, "lines": lines})
            time.sleep(STATE_PERIOD)

    def _on_state(self, system: str, hosts: dict[str, Any]) -> None:
        hosts = {h: {k: v for k, v in st.items() if k != "received"}
                 for h, st in hosts.items()}
        key = _live_key(hosts)
        with self._lock:
            changed = self._keys.get(system) != key
            self._keys[system] = key
            self._states[system] = hosts
        for st in hosts.values():
            path = st.get("file") or ""
            if path and self._files.get(system) != path:
                self._files[system] = path
                self._follow_topics(system, path)
        self._watch_components(system, hosts)
        if changed:
            self._push({"type": "state", "system": system, "hosts": hosts})

    def _follow_topics(self, system: str, path: str) -> None:
        from sugarcoat.ui.model import describe_system

        for t in describe_system(path)["topics"]:
            try:
                self.sampler.follow(system, t["name"], t["type"])
            except Exception:  # noqa: BLE001 - an unknown type: that topic is not shown
                continue

    def _watch_components(self, system: str, hosts: dict[str, Any]) -> None:
        """Follow the parameters and log lines of every component the state names."""
        from sugarcoat.ui.model import describe_system

        comps = describe_system(self._files[system])["components"] \
            if self._files.get(system) else {}
        rows: dict[str, dict[str, Any]] = {}
        for host, st in hosts.items():  # a component another host runs: its host's row
            for c in st.get("components", []):
                if c["name"] not in rows or c.get("host") == host:
                    rows[c["name"]] = c
        for name, c in rows.items():
            fqn = c.get("node") or f"/{name}"
            fields = [f["name"] for f in comps.get(name, {}).get("config", [])]
            self.params.watch(system, name, fqn, fields, int(c.get("pid") or 0))
            self.logs.watch(system, name, fqn)

    def _on_params(self, system: str, component: str, view: dict[str, Any]) -> None:
        self._push({"type": "params", "system": system, "component": component, **view})

    def _on_topics(self, views: list[dict[str, Any]]) -> None:
        self._push({"type": "topics", "topics": views})

    # --- reading ------------------------------------------------------------------------
    def wait_ready(self, timeout: float) -> bool:
        """Block until the first discovery round ended."""
        return self._ready.wait(timeout)

    def wait_system(self, system: str, timeout: float) -> bool:
        """Block until ``system`` has a state here (or ``timeout``)."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            with self._lock:
                if self._states.get(system):
                    return True
            time.sleep(0.05)
        return False

    def systems(self) -> list[str]:
        """The names of the systems served (running or seen)."""
        with self._lock:
            return sorted(s for s, h in self._states.items() if h)

    def state(self) -> dict[str, dict[str, Any]]:
        """``{system: {host: state}}`` of every system served."""
        with self._lock:
            return {s: dict(h) for s, h in self._states.items() if h}

    def firings(self, system: str, last: int = HISTORY) -> list[dict[str, Any]]:
        """The recent firings of ``system`` (oldest first)."""
        with self._lock:
            got = list(self._firings.get(system, ()))
        return got[-last:] if last > 0 else got

    def file_of(self, system: str) -> str:
        """The system file its launcher reports ("" when none)."""
        return self._files.get(system, "")

    def known(self, system: str) -> bool:
        """Whether ``system`` is served."""
        with self._lock:
            return system in self._firings

    def command(self, system: str, verb: str, target: str = "", args: Any = None) -> Any:
        """Run a control verb (blocks: a restart waits for ACTIVE). Raises ControlError."""
        return self.client.command(system, verb, target, args, timeout=5.0)

    def close(self) -> None:
        """Stop the threads, the sampler and the client."""
        self._running = False
        for t in self._threads:
            t.join(timeout=3.0)
        self.params.close()
        self.logs.close()
        self.sampler.close()
        self.client.close()
