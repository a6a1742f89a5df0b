"""The client of the control plane: find running systems, read them, command them.

Example:
    >>> with ControlClient() as client:                        # doctest: +SKIP
    ...     states = client.state("battery_patrol", timeout=5.0)  # {host: state dict}
    ...     client.command("battery_patrol", "restart", "driver", timeout=5.0)

Discovery is by the latched state topics (``/_sugar/<system>/state``): a system is found
as soon as DDS matched its launcher (up to ~3.5 s here), and a missing one raises
:class:`~sugarcoat.errors.NoSuchSystemError` when the timeout runs out — never later.
Every blocking call takes a timeout. The client owns its rclpy context and one node,
spun in a background thread; use it as a context manager (or call :meth:`close`).
"""

from __future__ import annotations

import json
import os
import threading
import time
from collections.abc import Callable
from typing import Any

from sugarcoat.control.names import (
    HISTORY,
    MAX_PAYLOAD,
    PREFIX,
    events_topic,
    service_name,
    state_topic,
    system_of_state_topic,
)
from sugarcoat.control.own_node import OwnNode
from sugarcoat.control.records import firing_to_dict, state_to_dict
from sugarcoat.errors import ControlError, NoSuchSystemError

__all__ = ["ControlClient", "REPLY_TIMEOUT", "STALE_AFTER"]

#: seconds a command's reply may take beyond discovery (a restart waits for ACTIVE)
REPLY_TIMEOUT = 35.0
_POLL = 0.05
#: how long a command waits for a host that names its target (see ``_host_of``)
ROUTE_GRACE = 3.0
#: after the first system appeared, ``systems()`` waits this long for more
_SETTLE = 0.6
#: a launcher whose state was not heard of for this long is gone (it publishes every 1 s)
STALE_AFTER = 3.5


def _alive(state: dict[str, Any], now: float) -> bool:
    return state["phase"] != "stopping" and now - state["received"] < STALE_AFTER


def _public(hosts: dict[str, dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """Copies without the client's bookkeeping."""
    return {h: {k: v for k, v in st.items() if k != "received"} for h, st in hosts.items()}


class ControlClient:
    """A connection to the ROS domain's control planes (its own context and node)."""

    def __init__(self) -> None:
        self._own = OwnNode(f"_sugar_cli_{os.getpid()}", "sugar-client")
        self.node = self._own.node
        self._running = True
        self._states: dict[str, dict[str, dict[str, Any]]] = {}
        self._subs: dict[str, Any] = {}
        self._cond = threading.Condition()

    def close(self) -> None:
        """Stop spinning, destroy the node, shut the context down."""
        if not self._running:
            return
        self._running = False
        self._own.close()

    def __enter__(self) -> ControlClient:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # --- discovery ----------------------------------------------------------------------
    def _follow_state(self, system: str) -> None:
        if system in self._subs:
            return
        from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
        from sugarcoat_interfaces.msg import SystemState

        qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self._subs[system] = self.node.create_subscription(
            SystemState, state_topic(system), self._on_state, qos)

    def _on_state(self, msg: Any) -> None:
        data = state_to_dict(msg)
        data["received"] = time.monotonic()
        with self._cond:
            hosts = self._states.setdefault(msg.system, {})
            old = hosts.get(msg.host)
            if old is None or old["seq"] <= data["seq"] or old["pid"] != data["pid"]:
                hosts[msg.host] = data
            self._cond.notify_all()

    def _publishers(self, system: str) -> int:
        try:
            return self.node.count_publishers(state_topic(system))
        except Exception:  # noqa: BLE001 - context going away
            return 0

    def _heard(self, system: str) -> dict[str, dict[str, Any]]:
        """The live host states of ``system`` received so far (the caller holds
        ``_cond``)."""
        now = time.monotonic()
        return {h: s for h, s in self._states.get(system, {}).items() if _alive(s, now)}

    def state(self, system: str, timeout: float = 5.0) -> dict[str, dict[str, Any]]:
        """``{host: state}`` of ``system`` (every host part that answered).

        Raises:
            NoSuchSystemError: no launcher of ``system`` answered within ``timeout``.
        """
        self._follow_state(system)
        deadline = time.monotonic() + timeout
        with self._cond:
            while True:
                hosts = self._heard(system)
                if hosts and len(hosts) >= self._publishers(system):
                    return _public(hosts)
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    if hosts:
                        return _public(hosts)
                    raise NoSuchSystemError(
                        f"no running system {system!r} on this ROS domain "
                        f"(ROS_DOMAIN_ID={os.environ.get('ROS_DOMAIN_ID', '0')}) "
                        f"within {timeout:g} s",
                        hint="sugar ls lists the running systems")
                self._cond.wait(min(remaining, _POLL))

    def systems(self, timeout: float = 5.0) -> dict[str, dict[str, dict[str, Any]]]:
        """Every running system of the domain: ``{system: {host: state}}``.

        Returns once every state topic seen has answered and no new one appeared for a
        moment, or when ``timeout`` runs out (an empty dict: none runs).
        """
        deadline = time.monotonic() + timeout
        last_new: float | None = None
        while True:
            now = time.monotonic()
            for name, _types in self.node.get_topic_names_and_types():
                system = system_of_state_topic(name) if name.startswith(PREFIX) else None
                if system is not None and system not in self._subs:
                    self._follow_state(system)
                    last_new = now
            with self._cond:
                live = {s: {h: st for h, st in hosts.items() if _alive(st, now)}
                        for s, hosts in self._states.items()}
                live = {s: _public(h) for s, h in live.items() if h}
                complete = all(s in live for s in self._subs)
            if self._subs and complete and last_new is not None and now - last_new > _SETTLE:
                return live
            if now >= deadline:
                return live
            time.sleep(_POLL)

    @staticmethod
    def _owner(states: dict[str, dict[str, Any]], verb: str, target: str) -> str | None:
        """The host whose state names ``target`` (an event for ``trigger``, else the
        component before the first dot); ``None``: no host received so far names it."""
        if verb == "trigger":
            return next((h for h in sorted(states) if target in states[h]["events"]), None)
        component = target.split(".", 1)[0]
        return next((h for h in sorted(states)
                     if any(c["name"] == component for c in states[h]["components"])), None)

    def _host_of(self, system: str, verb: str, target: str, deadline: float) -> str:
        """The host to send ``verb`` on ``target`` to.

        The hosts' states arrive as discovery matches their publishers, one by one: a
        target no state names yet may belong to a host not heard yet, so it is waited for
        (up to :data:`ROUTE_GRACE` s, within ``deadline``) before the first host is asked
        (whose answer then names the mistake, with its did-you-mean).
        """
        states = self.state(system, max(0.1, deadline - time.monotonic()))
        owner = self._owner(states, verb, target)
        grace = min(deadline, time.monotonic() + ROUTE_GRACE)
        while owner is None and time.monotonic() < grace:
            with self._cond:
                self._cond.wait(_POLL)
                heard = self._heard(system)
            if heard:
                states = _public(heard)
                owner = self._owner(states, verb, target)
        return owner if owner is not None else sorted(states)[0]

    # --- commands -----------------------------------------------------------------------
    def command(self, system: str, verb: str, target: str = "", args: Any = None,
                timeout: float = 5.0, reply_timeout: float = REPLY_TIMEOUT) -> Any:
        """Run ``verb`` on ``target`` of ``system``; returns the decoded result.

        The service is found within ``timeout``; its answer may take ``reply_timeout``
        more (a restart waits for the component to be ACTIVE again).

        Raises:
            NoSuchSystemError: the system (or its service) was not found in time.
            ControlError: the system refused or the command failed (the reason).
        """
        from sugarcoat_interfaces.srv import ControlCommand

        deadline = time.monotonic() + timeout
        if verb == "shutdown":
            hosts = sorted(self.state(system, timeout))
        else:
            hosts = [self._host_of(system, verb, target, deadline)]
        payload = "" if args is None else json.dumps(args)
        if len(payload) > MAX_PAYLOAD:
            raise ControlError(f"arguments larger than {MAX_PAYLOAD} bytes")
        result: Any = None
        for host in hosts:
            req = ControlCommand.Request()
            req.target = target
            req.args_json = payload
            res = self._call(ControlCommand, service_name(system, host, verb), req,
                             max(0.1, deadline - time.monotonic()), reply_timeout)
            if not res.success:
                raise ControlError(res.error_msg or f"{verb} refused")
            try:
                result = json.loads(res.result_json) if res.result_json else None
            except ValueError:
                result = res.result_json
        return result

    def _call(self, srv_type: Any, name: str, req: Any, timeout: float,
              reply_timeout: float) -> Any:
        cli = self.node.create_client(srv_type, name)
        try:
            if not cli.wait_for_service(timeout_sec=timeout):
                raise NoSuchSystemError(f"the control service {name} did not answer within "
                                        f"{timeout:g} s")
            fut = cli.call_async(req)
            done = threading.Event()
            fut.add_done_callback(lambda _f: done.set())
            if not done.wait(reply_timeout):
                raise ControlError(f"no answer from {name} within {reply_timeout:g} s")
            res = fut.result()
            if res is None:
                raise ControlError(f"{name} failed: {fut.exception()}")
            return res
        finally:
            self.node.destroy_client(cli)

    def history(self, system: str, last: int = 0, event: str = "",
                timeout: float = 5.0) -> list[dict[str, Any]]:
        """The kept firings of ``system`` (every host), oldest first."""
        from sugarcoat_interfaces.srv import GetFirings

        deadline = time.monotonic() + timeout
        states = self.state(system, timeout)
        out: list[dict[str, Any]] = []
        for host in sorted(states):
            req = GetFirings.Request()
            req.last = max(0, min(int(last), HISTORY))
            req.event = event
            res = self._call(GetFirings, service_name(system, host, "history"), req,
                             max(0.1, deadline - time.monotonic()), REPLY_TIMEOUT)
            out.extend(firing_to_dict(m) for m in res.firings)
        out.sort(key=lambda d: d.get("time") or 0.0)
        return out[-last:] if last > 0 else out

    # --- streams ------------------------------------------------------------------------
    def follow_events(self, system: str, fn: Callable[[dict[str, Any]], Any]) -> Any:
        """Call ``fn(firing)`` for every new firing of ``system``; returns the subscription
        (volatile: only firings published from now on)."""
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from sugarcoat_interfaces.msg import EventFiring

        qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
        return self.node.create_subscription(
            EventFiring, events_topic(system), lambda m: fn(firing_to_dict(m)), qos)

    def follow_logs(self, fn: Callable[[dict[str, Any]], Any]) -> Any:
        """Call ``fn(line)`` for every /rosout line (``name``, ``level``, ``msg``,
        ``time``); the recent lines ROS keeps come first. Returns the subscription."""
        from rcl_interfaces.msg import Log
        from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

        qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)

        def on_log(m: Any) -> None:
            fn({"name": m.name, "level": int(m.level), "msg": m.msg,
                "time": m.stamp.sec + m.stamp.nanosec * 1e-9})

        return self.node.create_subscription(Log, "/rosout", on_log, qos)

    def wait_matched(self, sub: Any, timeout: float) -> bool:
        """Block until ``sub`` has a publisher (or ``timeout``); True when it has."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.node.count_publishers(sub.topic_name) > 0:
                return True
            time.sleep(_POLL)
        return False

    def wait_publishers(self, topic: str, nodes: set[str], timeout: float) -> bool:
        """Block until a node of ``nodes`` publishes on ``topic`` (or ``timeout``)."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            try:
                infos = self.node.get_publishers_info_by_topic(topic)
            except Exception:  # noqa: BLE001 - context going away
                return False
            if any(i.node_name in nodes for i in infos):
                return True
            time.sleep(_POLL)
        return False
